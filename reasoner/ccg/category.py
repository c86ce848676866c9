"""CCG categories: immutable values, parsed from text (``category.lark``), printed canonically.

A category is an :class:`Atom` (``NP``, ``S[dcl]``), a category variable :class:`CatVar`
(NLTK's ``var``, used by coordination), or a :class:`Functor` ``result/arg`` or
``result\\arg``. A slash may carry NLTK-style modes: ``,`` forbids composition, ``.``
forbids crossed (permuting) combination, ``_`` is a variable mode.

Unification follows NLTK's rule, so that imported NLTK lexicons parse the same: an argument
pattern ``X[f]`` accepts ``X`` with at least the features ``f``; variables bind to whatever
they meet (an unbound variable on the *other* side binds only to a complex category), except
a category they occur in (the occurs check; the chart renames entries apart, so NLTK's lexicons
never meet it). The variable mode ``_`` is one variable too, as in NLTK (``Direction.can_unify``
and ``substitute``): a ``_`` slash meeting a slash of other modes binds it to them (the bindings
carry it under :data:`MODE`), and :func:`substitute` writes the first mode bound in place of
every ``_`` of the category it is given (see :func:`unify`).
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Transformer, UnexpectedInput
from lark.exceptions import UnexpectedEOF, UnexpectedToken

from ..errors import ParseError

__all__ = ["Category", "Atom", "CatVar", "Functor", "parse_category", "unify", "substitute",
           "semantic_type", "innermost", "arity", "MODE", "atoms", "is_action_category"]


_set = object.__setattr__


class Category:
    """Base of the three category kinds; values are immutable and hashable. ``has_var``: a
    category variable occurs in it; ``has_vmode``: a slash of the variable mode ``_`` does;
    ``plain``: neither a variable, a feature nor the variable mode does (two plain categories
    unify exactly when they are equal)."""

    __slots__ = ("_hash", "has_var", "has_vmode", "plain")

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __delattr__(self, name):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __hash__(self):
        return self._hash

    def __repr__(self):
        return f"Category({str(self)!r})"

    def __lt__(self, other):  # a stable order for sorted output
        return str(self) < str(other)

    is_atom = is_var = is_functor = False


class Atom(Category):
    """A primitive category ``name[features]``; features are a sorted tuple of strings."""

    __slots__ = ("name", "features")
    is_atom = True

    def __init__(self, name: str, features: tuple[str, ...] | list[str] = ()):
        feats = tuple(features)
        _set(self, "name", name)
        _set(self, "features", feats)
        _set(self, "has_var", False)
        _set(self, "has_vmode", False)
        _set(self, "plain", not feats)
        _set(self, "_hash", hash(("A", name, feats)))

    def __eq__(self, other):
        return self is other or (type(other) is Atom and self._hash == other._hash
                                 and self.name == other.name and self.features == other.features)

    __hash__ = Category.__hash__

    def __str__(self):
        return f"{self.name}[{','.join(self.features)}]" if self.features else self.name

    def __reduce__(self):
        return (Atom, (self.name, self.features))


class CatVar(Category):
    """A category variable; printed ``var`` (a lexical category has at most one)."""

    __slots__ = ("ident",)
    is_var = True

    def __init__(self, ident: int | str = 0):
        _set(self, "ident", ident)
        _set(self, "has_var", True)
        _set(self, "has_vmode", False)
        _set(self, "plain", False)
        _set(self, "_hash", hash(("V", ident)))

    def __eq__(self, other):
        return self is other or (isinstance(other, CatVar) and self.ident == other.ident)

    __hash__ = Category.__hash__

    def __str__(self):
        return "var"

    def __reduce__(self):
        return (CatVar, (self.ident,))


class Functor(Category):
    """``result/arg`` (``slash == '/'``, argument on the right) or ``result\\arg``."""

    __slots__ = ("result", "slash", "arg", "modes")
    is_functor = True

    def __init__(self, result: Category, slash: str, arg: Category, modes: str = ""):
        if slash not in ("/", "\\"):
            raise ValueError(f"slash must be '/' or '\\\\', not {slash!r}")
        _set(self, "result", result)
        _set(self, "slash", slash)
        _set(self, "arg", arg)
        _set(self, "modes", modes)
        _set(self, "has_var", result.has_var or arg.has_var)
        _set(self, "has_vmode", modes == "_" or result.has_vmode or arg.has_vmode)
        _set(self, "plain", result.plain and arg.plain and modes != "_")
        _set(self, "_hash", hash(("F", result._hash, slash, arg._hash, modes)))

    @property
    def forward(self) -> bool:
        return self.slash == "/"

    @property
    def can_compose(self) -> bool:
        return "," not in self.modes

    @property
    def can_cross(self) -> bool:
        return "." not in self.modes

    def __eq__(self, other):
        return self is other or (type(other) is Functor and self._hash == other._hash
                                 and self.slash == other.slash and self.modes == other.modes
                                 and (self.arg is other.arg or self.arg == other.arg)
                                 and (self.result is other.result or self.result == other.result))

    __hash__ = Category.__hash__

    def __str__(self):
        res = f"({self.result})" if self.result.is_functor else str(self.result)
        arg = f"({self.arg})" if self.arg.is_functor else str(self.arg)
        return f"{res}{self.slash}{self.modes}{arg}"

    def __reduce__(self):
        return (Functor, (self.result, self.slash, self.arg, self.modes))


# ---------------------------------------------------------------------------- parsing

class _ToCategory(Transformer):
    def atom(self, items):
        name = str(items[0])
        if len(items) > 1:
            feats = tuple(f.strip() for f in str(items[1])[1:-1].split(",") if f.strip())
            return Atom(name, feats)
        if name == "var":
            return CatVar(0)
        return Atom(name)

    def functor(self, items):
        res, slash, arg = items
        s = str(slash)
        return Functor(res, s[0], arg, s[1:])


@lru_cache(maxsize=1)
def category_parser() -> Lark:
    """The LALR parser of ``category.lark`` (built once)."""
    return Lark.open(str(Path(__file__).with_name("category.lark")), parser="lalr",
                     maybe_placeholders=False)


def parse_category(text: str, *, source: str | None = None, line: int = 1, column: int = 1,
                   full_text: str | None = None) -> Category:
    """Parse ``(AP\\NP)/NP``; errors carry the position, shifted by ``line``/``column``."""
    try:
        tree = category_parser().parse(text)
    except UnexpectedInput as exc:
        ln = (exc.line if exc.line and exc.line > 0 else 1)
        col = (exc.column if exc.column and exc.column > 0 else len(text) + 1)
        at_end = isinstance(exc, UnexpectedEOF) or (
            isinstance(exc, UnexpectedToken) and exc.token.type == "$END")
        if at_end:
            ln, col = 1, len(text.rstrip()) + 1
        abs_line = line + ln - 1
        abs_col = (column + col - 1) if ln == 1 else col
        what = "unexpected end of category" if at_end else "unexpected character"
        raise ParseError(f"malformed category {text.strip()!r}: {what}", source=source, line=abs_line,
                         column=abs_col, text=full_text if full_text is not None else text) from None
    return _ToCategory().transform(tree) if not isinstance(tree, Category) else tree


# ---------------------------------------------------------------------------- unification

def _resolve(cat: Category, subs: dict) -> Category:
    """``cat`` with a bound variable followed to what it is bound to. The walk is bounded by
    ``len(subs)`` steps: a longer chain goes round a cycle of variables (:func:`unify` never
    makes one and refuses one given; :func:`substitute` may be given one), whose members are
    all the same unbound variable, so the variable reached then stands for it."""
    steps = len(subs)
    while cat.is_var and cat.ident in subs and steps:
        cat = subs[cat.ident]
        steps -= 1
    return cat


#: The key of the variable mode's binding in :func:`unify`'s bindings: the modes the first
#: ``_`` slash met were bound to (``""``, ``","``, ...; ``"_"`` when it met another ``_``).
MODE = ("mode", "_")


def unify(pattern: Category, target: Category, subs: dict | None = None) -> dict | None:
    """Match ``pattern`` (a function's argument) against ``target``; return the variable
    bindings (a new dict) or ``None``. Features: the pattern's must all be on the target.
    A variable is never bound to a category it occurs in (the occurs check: ``var`` against
    ``NP/var`` fails), so the bindings are never cyclic and :func:`substitute` ends. Given
    bindings ``subs`` must be acyclic too: when a variable is met, a cyclic set (which would make
    unification go round it for ever) is a ``ValueError`` naming a variable that occurs in what
    it is bound to.

    The variable mode ``_`` is NLTK's: a ``_`` slash against one of modes ``m`` binds the mode
    variable to ``m`` (a concrete slash against a ``_`` one binds it to the concrete modes); the
    first binding made, in the order of NLTK's recursion (a functor's result, then its slash,
    then its argument), is the one kept, under :data:`MODE`, and where the result and slash of
    a functor bound it, the ``_`` slashes of both arguments are read as that binding before
    they are unified (so ``S/_(NP/_NP)`` does not unify with ``S/,(NP/.NP)``)."""
    if pattern.plain and target.plain:
        if pattern is target or pattern == target:
            return {} if subs is None else subs
        return None
    if not (pattern.has_var or target.has_var or pattern.has_vmode or target.has_vmode):
        return ({} if subs is None else subs) if _match_ground(pattern, target) else None
    if subs:
        for ident, cat in subs.items():
            if ident != MODE and occurs_in(ident, cat, subs):
                raise ValueError(f"cyclic bindings: variable {ident!r} occurs in what it is bound to ({cat})")
        out = dict(subs)
    else:
        out = {}
    return out if _unify(pattern, target, out) else None


@lru_cache(maxsize=65536)
def _match_ground(p: Category, t: Category) -> bool:
    if p is t or p == t:
        return True
    if p.is_atom:
        return t.is_atom and p.name == t.name and all(f in t.features for f in p.features)
    if p.is_functor and t.is_functor:     # (no '_' slash here: unify's other path has them)
        return (p.slash == t.slash and p.modes == t.modes
                and _match_ground(p.result, t.result) and _match_ground(p.arg, t.arg))
    return False


def _read_modes(cat: Category, mode) -> Category:
    """``cat`` with its own ``_`` slashes read as ``mode`` (none when ``mode`` is None)."""
    if mode is None or not cat.has_vmode:
        return cat
    return _subst(cat, {}, mode)


def _unify(p: Category, t: Category, subs: dict) -> bool:
    """Unify ``p`` with ``t``, extending ``subs`` (and binding the variable mode as NLTK does, see
    :func:`unify`); False on a clash or a failed occurs check (the bindings made before it stay).
    Iterative, in the order of a recursive descent, so a deep category cannot overflow: a pair's
    task, then, after its result's, its slash's task, which reads both arguments' ``_`` slashes
    as the mode this functor's result and slash bound (``po``/``to``: the reading each side's
    categories are under; a bound variable's category is read as bound)."""
    binds: list = []
    stack: list = [(True, p, t, None, None, 0)]
    while stack:
        pair, p, t, po, to, mark = stack.pop()
        if pair:
            if p.is_var:
                q = _resolve(p, subs)
                if q is not p:
                    p, po = q, None
            if t.is_var:
                q = _resolve(t, subs)
                if q is not t:
                    t, to = q, None
            if p.is_var:
                if t.is_var:
                    if t.ident != p.ident:
                        subs[p.ident] = t
                elif t.has_var and occurs_in(p.ident, t, subs):
                    return False
                else:
                    subs[p.ident] = _read_modes(t, to)
            elif p.is_atom:
                if not (t.is_atom and p.name == t.name and all(f in t.features for f in p.features)):
                    return False
            elif t.is_var:   # p is a functor
                if p.has_var and occurs_in(t.ident, p, subs):
                    return False
                subs[t.ident] = _read_modes(p, po)
            elif not t.is_functor or p.slash != t.slash:
                return False
            else:
                stack.append((False, p, t, po, to, len(binds)))     # its slash, after its result
                stack.append((True, p.result, t.result, po, to, 0))
            continue
        pm = po if po is not None and p.modes == "_" else p.modes
        tm = to if to is not None and t.modes == "_" else t.modes
        if tm == "_":
            binds.append(pm)
        elif pm == "_":
            binds.append(tm)
        elif pm != tm:
            return False
        bound = binds[mark] if len(binds) > mark else None
        if bound is not None and bound != "_":
            po = to = bound
        stack.append((True, p.arg, t.arg, po, to, 0))
    if binds and MODE not in subs:
        subs[MODE] = binds[0]
    return True


def occurs_in(ident, cat: Category, subs: dict) -> bool:
    """Whether the variable ``ident`` occurs in ``cat`` under the bindings ``subs`` (the occurs
    check). Iterative, and each binding is looked into once, so it ends on any ``subs``."""
    stack = [cat]
    seen: set = set()
    while stack:
        c = stack.pop()
        if not c.has_var:
            continue
        if c.is_var:
            if c.ident == ident:
                return True
            if c.ident in subs and c.ident not in seen:
                seen.add(c.ident)
                stack.append(subs[c.ident])
            continue
        stack.append(c.arg)
        stack.append(c.result)
    return False


def substitute(cat: Category, subs: dict) -> Category:
    """``cat`` with its bound variables replaced (recursively) and, where the bindings bound the
    variable mode (:data:`MODE`) to modes other than ``_``, its own ``_`` slashes given those
    modes (a variable's category is put in as bound, as NLTK's ``CCGVar.substitute`` does)."""
    if not subs:
        return cat
    mode = subs.get(MODE)
    if mode == "_" or not cat.has_vmode:
        mode = None
    if mode is None and not cat.has_var:
        return cat
    return _subst(cat, subs, mode)


def _subst(cat: Category, subs: dict, mode) -> Category:
    if cat.is_var:
        cat = _resolve(cat, subs)
        return _subst(cat, subs, None) if cat.has_var and not cat.is_var else cat
    if cat.is_functor and (cat.has_var or (mode is not None and cat.has_vmode)):
        modes = mode if mode is not None and cat.modes == "_" else cat.modes
        return Functor(_subst(cat.result, subs, mode), cat.slash, _subst(cat.arg, subs, mode), modes)
    return cat


def rename_vars(cat: Category, ident) -> Category:
    """``cat`` with every variable renamed to ``ident`` (lexical entries own their variable)."""
    if not cat.has_var:
        return cat
    if cat.is_var:
        return CatVar(ident)
    return Functor(rename_vars(cat.result, ident), cat.slash, rename_vars(cat.arg, ident), cat.modes)


# ---------------------------------------------------------------------------- structure

def innermost(cat: Category) -> Category:
    """The functor reached by following results while they are functors ((N\\N)/(S/NP) → N\\N)."""
    while cat.is_functor and cat.result.is_functor:
        cat = cat.result
    return cat


def arity(cat: Category) -> int:
    """How many arguments ``cat`` takes before reaching a non-functor result."""
    n = 0
    while cat.is_functor:
        n += 1
        cat = cat.result
    return n


def atoms(cat: Category) -> set[str]:
    """The atom names used in ``cat``."""
    if cat.is_atom:
        return {cat.name}
    if cat.is_functor:
        return atoms(cat.result) | atoms(cat.arg)
    return set()


#: The atoms of action categories: the result ``AP`` and the arguments ``NP``, ``N``.
ACTION_RESULT, ACTION_ARGUMENTS = "AP", ("NP", "N")


def is_action_category(category) -> bool:
    """True for categories of actions: ``AP`` after taking noun phrases (``(AP\\NP)/NP``,
    ``AP\\NP``): the entries the planner's domain compiles to actions (SPEC §5)."""
    cat, args = category, 0
    while hasattr(cat, "result") and hasattr(cat, "arg"):
        if getattr(cat.arg, "name", None) not in ACTION_ARGUMENTS:
            return False
        cat, args = cat.result, args + 1
    return args > 0 and getattr(cat, "name", None) == ACTION_RESULT


def semantic_type(cat: Category, atom_types: dict, fresh):
    """The semantic type a category implies: an atom's declared type (a fresh type variable when
    undeclared), a variable's own type variable, ``X|Y`` → ``<type(Y), type(X)>``.
    ``fresh(key)`` makes a type variable; ``atom_types`` maps atom names to types."""
    from . import semantics as sem
    if cat.is_atom:
        t = atom_types.get(cat.name)
        return t if t is not None else fresh(None)
    if cat.is_var:
        return fresh(("var", cat.ident))
    return sem.function_type(semantic_type(cat.arg, atom_types, fresh),
                             semantic_type(cat.result, atom_types, fresh))
