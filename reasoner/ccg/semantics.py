"""The CCG side of the λ-calculus: building, normalising, keying and typing meanings.

Every use of :mod:`reasoner.logic` by the parser goes through here: the combinators' semantic
operations (application, composition, substitution, type raising), β-normalisation, the
α-equivalence key used to merge derivations, and type checking (a lexical term against its
category's type, with ``reasoner.logic``'s type unifier).
"""
from __future__ import annotations

import itertools

from .. import logic
from ..logic import types as _types
from ..logic import infer as _infer
from ..errors import LexiconError, LogicTypeError, MirrorError, ParseError
from ..logic import App, Const, Lam, Term, Var
from ..logic.terms import SHARED_MIN_SIZE

__all__ = ["parse_term", "combine", "type_raise", "apply_unary", "key", "normalize",
           "check_type", "function_type", "fresh_type", "unify_types", "type_str"]


def parse_term(text: str, *, source=None, line=1, column=1, full_text=None, scope="wide") -> Term:
    """Parse a λ-term written inside a lexicon file; errors are placed in that file.

    ``.ccg`` files read binder bodies with wide scope (``\\y.\\x.cut(x,y) -> divided(y)`` is one
    λ-term, as the thesis writes meanings); NLTK-notation lexicons pass ``scope="nltk"``."""
    try:
        return logic.parse(text, scope=scope)
    except ParseError as exc:
        ln = exc.line or 1
        col = exc.column or 1
        raise ParseError(f"malformed semantics: {exc.message}", source=source,
                         line=line + ln - 1, column=(column + col - 1) if ln == 1 else col,
                         text=full_text if full_text is not None else text) from None


def normalize(term: Term) -> Term:
    """β-normal form, with nested implications exported: ``a -> (b -> c)`` becomes
    ``(a & b) -> c`` (an equivalence), so a quantified action reads
    ``all y.((tomato(y) & cut(knife,y)) -> divided(y))``."""
    return export_implications(logic.normalize(term))


def export_implications(term: Term) -> Term:
    """Rewrite every ``a -> (b -> c)`` as ``(a & b) -> c``, bottom-up. Iterative (a 10,000-deep
    chain of implications is fine); a shared subterm of ``SHARED_MIN_SIZE`` nodes or more is
    visited once and stays shared, so the work is linear in the distinct nodes."""
    if not _has_nested_imp(term):
        return term
    return _export(term)


def _has_nested_imp(term: Term) -> bool:
    stack = [term]
    seen: set = set()
    while stack:
        t = stack.pop()
        if type(t) is logic.Imp and type(t.right) is logic.Imp:
            return True
        if t._size >= SHARED_MIN_SIZE:
            if id(t) in seen:
                continue
            seen.add(id(t))
        stack.extend(t.children())
    return False


def _export(term: Term) -> Term:
    out: list[Term] = []
    memo: dict[int, Term] = {}
    stack: list = [(term, False)]
    pop, push = stack.pop, stack.append
    while stack:
        t, done = pop()
        kids = t.children()
        if not done:
            if not kids:
                out.append(t)
            elif t._size >= SHARED_MIN_SIZE and id(t) in memo:
                out.append(memo[id(t)])
            else:
                push((t, True))
                for k in reversed(kids):
                    push((k, False))
            continue
        new = out[-len(kids):]
        del out[-len(kids):]
        tt = type(t)
        if tt is logic.Imp:
            left, right = new
            while type(right) is logic.Imp:
                left, right = logic.And(left, right.left), right.right
            result = logic.Imp(left, right)
        elif all(a is b for a, b in zip(new, kids)):
            result = t
        elif isinstance(t, logic.Binder):
            result = tt(t.var, new[0])
        elif tt is logic.Not:
            result = logic.Not(new[0])
        else:   # App and the binary connectives
            result = tt(new[0], new[1])
        if t._size >= SHARED_MIN_SIZE:
            memo[id(t)] = result
        out.append(result)
    return out[0]


class AlphaKey:
    """``reasoner.logic.alpha_key`` with its hash computed once (keys of chart items)."""

    __slots__ = ("key", "_hash")

    def __init__(self, key: tuple):
        self.key = key
        self._hash = hash(key)

    def __hash__(self):
        return self._hash

    def __eq__(self, other):
        return self is other or (isinstance(other, AlphaKey) and self._hash == other._hash
                                 and self.key == other.key)

    def __repr__(self):
        return f"AlphaKey({self._hash})"


def key(term: Term | None):
    """Hashable key equal exactly for α-equivalent terms (``None`` for no semantics)."""
    return None if term is None else AlphaKey(logic.alpha_key(term))


def _fresh(avoid: set[str], base: str = "z") -> Var:
    return Var(logic.fresh_name(base, avoid))


def _names(*terms: Term) -> set[str]:
    out: set[str] = set()
    for t in terms:
        out |= logic.names(t)
    return out


def beta_apply(f: Term, a: Term, cache: dict | None = None) -> Term:
    """The β-normal form of ``f(a)`` for normal ``f`` and ``a`` (hereditary substitution:
    a redex created by substituting a λ is reduced on the spot). ``cache`` holds free-name
    sets of subterms (one dict per parse)."""
    if type(f) is not Lam:
        return App(f, a)
    if cache is None:
        cache = {}
    try:
        return _hsub(f.body, f.var.name, a, _free(a, cache), cache)
    except RecursionError:  # very deep terms: the iterative normaliser
        return logic.normalize(App(f, a))


def _free(t: Term, cache: dict) -> frozenset:
    """Free names of ``t``, cached per subterm object for the duration of one parse (keyed by
    identity; the cache holds the term, so the id stays its own)."""
    hit = cache.get(id(t))
    if hit is not None and hit[0] is t:
        return hit[1]
    tt = type(t)
    if tt is Var:
        got = frozenset((t.name,))
    elif tt is Const:
        got = frozenset()
    elif tt is App:
        got = _free(t.fn, cache) | _free(t.arg, cache)
    elif tt is logic.Not:
        got = _free(t.body, cache)
    elif issubclass(tt, logic.Binder):
        got = _free(t.body, cache) - {t.var.name}
    else:
        got = _free(t.left, cache) | _free(t.right, cache)
    cache[id(t)] = (t, got)
    return got


def _hsub(t: Term, x: str, v: Term, vfree: frozenset, cache: dict) -> Term:
    """``t[x := v]`` in normal form, for normal ``t`` and ``v``; capture-avoiding. Subterms in
    which ``x`` is not free are shared, not copied."""
    if x not in _free(t, cache):
        return t
    tt = type(t)
    if tt is Var:
        return v
    if tt is App:
        fn = _hsub(t.fn, x, v, vfree, cache)
        arg = _hsub(t.arg, x, v, vfree, cache)
        if type(fn) is Lam and fn is not t.fn:      # a redex made by the substitution
            return _hsub(fn.body, fn.var.name, arg, _free(arg, cache), cache)
        return App(fn, arg)
    if tt is logic.Not:
        return logic.Not(_hsub(t.body, x, v, vfree, cache))
    if issubclass(tt, logic.Binder):
        y = t.var.name
        body, var = t.body, t.var
        if y in vfree:                               # rename the binder out of the way
            new = logic.fresh_name(y, set(vfree) | logic.names(body) | {x})
            var = Var(new)
            body = _hsub(body, y, var, frozenset((new,)), cache)
        return tt(var, _hsub(body, x, v, vfree, cache))
    return tt(_hsub(t.left, x, v, vfree, cache), _hsub(t.right, x, v, vfree, cache))


def combine(op: str, left: Term, right: Term, avoid=None, cache: dict | None = None) -> Term:
    """The β-normal meaning of a binary combination (``op`` from :mod:`.combinators`) of two
    normal meanings; ``avoid``: names free in them (computed when not given); ``cache``: see
    :func:`beta_apply`."""
    if cache is None:
        cache = {}
    if op == "app<":
        return beta_apply(left, right, cache)
    if op == "app>":
        return beta_apply(right, left, cache)
    f, g = (left, right) if op.endswith("<") else (right, left)
    z = _fresh(set(avoid) if avoid is not None else _names(f, g))
    if op.startswith("comp"):        # λz.f(g(z))
        return Lam(z, beta_apply(f, beta_apply(g, z, cache), cache))
    if op.startswith("sub"):         # λz.f(z)(g(z))
        return Lam(z, beta_apply(beta_apply(f, z, cache), beta_apply(g, z, cache), cache))
    raise ValueError(f"unknown semantic operation {op!r}")


def type_raise(term: Term, avoid=None) -> Term:
    """λF.F(a)."""
    f = _fresh(set(avoid) if avoid is not None else _names(term), "F")
    return Lam(f, App(f, term))


def free_names(term: Term) -> frozenset:
    return frozenset(logic.free_names(term))


def apply_unary(fn: Term | None, term: Term) -> Term:
    """A unary rule's meaning applied to ``term`` (identity when the rule has none)."""
    return term if fn is None else normalize(App(fn, term))


# ------------------------------------------------------------------------------- types

def function_type(arg, result):
    return _types.FunctionType(arg, result)


_counter = itertools.count()


def fresh_type():
    """A type variable never used before (names are process-unique)."""
    return _types.TypeVar(f"c{next(_counter)}")


def unify_types(a, b, subst: dict) -> bool:
    """Unify two types, extending ``subst`` (variable name → type): ``reasoner.logic``'s
    unifier."""
    return _types.unify_types(a, b, subst)


def resolve(t, subst):
    """``t`` with ``subst`` applied throughout."""
    return _types.resolve_type(t, subst)


def type_str(t) -> str:
    return str(t)


def infer(term: Term):
    """The term's type (``reasoner.logic.infer_types``); raises ``LogicTypeError``."""
    return _infer.infer_types(term).type


def well_typed(term: Term) -> bool:
    """True when the term has a consistent typing (constants inferred)."""
    try:
        _infer.infer_types(term)
    except MirrorError:
        return False
    return True


def check_type(term: Term, category_type, where: str, **loc):
    """Check a lexical term against the type its category implies. Returns the unified type
    and the term's :class:`~.typecheck.TypeInfo`; a clash raises ``LexiconError`` naming both
    types."""
    from .typecheck import from_result
    hint = ""
    if isinstance(term, logic.Binary) and isinstance(term.left, Lam):
        hint = ("; note that in NLTK notation a λ binds only the next primary: write "
                "\\y.\\x.(… -> …) to put an implication under the λ")
    try:
        result = _infer.infer_types(term)
    except LogicTypeError as exc:
        raise LexiconError(f"{where}: ill-typed semantics: {exc.message}{hint}", **loc) from None
    term_type = result.type
    subst: dict = {}
    if not unify_types(category_type, term_type, subst):
        raise LexiconError(f"{where}: the semantics has type {type_str(term_type)} but the "
                           f"category implies {type_str(resolve(category_type, subst))}{hint}",
                           **loc)
    unified = resolve(category_type, subst)
    info = from_result(unified, {k: resolve(v, subst) for k, v in result.constants.items()},
                       {k: resolve(v, subst) for k, v in result.free_variables.items()})
    return unified, info


def parse_type(text: str):
    """A type from text (``<e,t>``, ``e -> t``)."""
    return _types.parse_type(text)
