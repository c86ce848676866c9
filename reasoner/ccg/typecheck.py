"""Incremental type checking of chart meanings.

Each chart item carries a :class:`TypeInfo`: the principal type of its meaning and the types of
the constants and free variables in it. Combining two items unifies their infos the way the
combinator builds the term (application, composition, substitution, raising), so every
derivation's meaning is type checked without re-inferring the whole term; a constant used at
two types anywhere in a derivation is a clash. Lexical infos come from
``reasoner.logic.infer_types`` at load time. Types are ``reasoner.logic`` types and the
unification is ``reasoner.logic.types.unify_types`` (the project's one type unifier); the type
variables of infos are process-unique (``?k<n>``).
"""
from __future__ import annotations

import itertools

from ..logic.types import FunctionType, TypeVar, resolve_type, unify_types

__all__ = ["TypeInfo", "combine", "consistent", "from_result", "raised"]

_ids = itertools.count()


def _fresh() -> TypeVar:
    return TypeVar(f"?k{next(_ids)}")


class TypeInfo:
    """A meaning's type and its free names' types (immutable). ``open``: the names whose types
    have type variables, each with the names of those variables (a combination refines only the
    names whose variables its substitution binds); ``vnames``: the names of all the variables
    in the info (``vars``: those variables). Infos over disjoint material have disjoint
    variables, so combining them needs no renaming; overlapping ones (an entry used twice) are
    renamed apart."""

    __slots__ = ("names", "open", "type", "vnames")

    def __init__(self, type_, names: dict, vnames: frozenset | None = None, open_=None):
        if open_ is None:
            open_ = {}
            for k, v in names.items():
                got: set = set()
                _variables(v, got)
                if got:
                    open_[k] = frozenset(got)
        if vnames is None:
            got = set()
            _variables(type_, got)
            got.update(*open_.values())
            vnames = frozenset(got)
        object.__setattr__(self, "type", type_)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "vnames", vnames)
        object.__setattr__(self, "open", open_)

    @property
    def vars(self) -> frozenset:
        """The type variables of the info (its type's and its names')."""
        out: set = set()
        stack = [self.type, *self.names.values()]
        while stack:
            x = stack.pop()
            if type(x) is TypeVar:
                out.add(x)
            elif type(x) is FunctionType:
                stack.append(x.arg)
                stack.append(x.res)
        return frozenset(out)

    def __setattr__(self, k, v):
        raise AttributeError("TypeInfo is immutable")

    def __repr__(self):
        return f"TypeInfo({self.type})"

    def __reduce__(self):
        return (_unpickled, (self.type, self.names, self.vars))


def _unpickled(type_, names: dict, vars_: frozenset) -> TypeInfo:
    """A pickled info with its type variables renamed to fresh ones of this process (variables
    are process-unique counters: another process's numbers would meet this one's)."""
    m: dict = {}
    for v in sorted(vars_, key=lambda v: v.name):
        _rename(v, m)
    return TypeInfo(_rename(type_, m), {k: _rename(v, m) for k, v in names.items()})


def from_result(term_type, constants: dict, free_variables: dict) -> TypeInfo:
    """The info of a lexical meaning from its (unified) type and ``infer_types`` names."""
    m: dict = {}   # the result's type variables renamed to fresh info variables
    names = {("c", k): _rename(v, m) for k, v in constants.items()}
    names.update({("v", k): _rename(v, m) for k, v in free_variables.items()})
    t = _rename(term_type, m)
    return TypeInfo(t, names)


_GROUND: dict = {}   # a cache: type → whether it has no type variable


def _ground(t) -> bool:
    tt = type(t)
    if tt is TypeVar:
        return False
    if tt is not FunctionType:
        return True
    g = _GROUND.get(t)
    if g is None:
        g = _GROUND[t] = _ground(t.arg) and _ground(t.res)
    return g


def _rename(t, m: dict):
    """``t`` with each variable renamed to a fresh one (``m``: old variable → new)."""
    if _ground(t):
        return t
    if type(t) is TypeVar:
        v = m.get(t)
        if v is None:
            v = m[t] = _fresh()
        return v
    return FunctionType(_rename(t.arg, m), _rename(t.res, m))


def _refined(t, s: dict):
    """``t`` under the substitution ``s`` (variable name → type), ``t`` itself when ``s``
    binds none of its variables."""
    tt = type(t)
    if tt is TypeVar:
        b = s.get(t.name)
        return t if b is None else _refined(b, s)
    if tt is FunctionType:
        a, r = _refined(t.arg, s), _refined(t.res, s)
        return t if a is t.arg and r is t.res else FunctionType(a, r)
    return t


def _resolve(t, s: dict):
    """``t`` under ``s`` (``t`` when nothing in it is bound)."""
    try:
        return _refined(t, s)
    except RecursionError:      # a very deep type: the iterative resolver
        return resolve_type(t, s)


def _variables(t, out: set) -> None:
    """Add the names of the type variables of ``t`` to ``out``."""
    stack = [t]
    while stack:
        x = stack.pop()
        tx = type(x)
        if tx is TypeVar:
            out.add(x.name)
        elif tx is FunctionType:
            stack.append(x.arg)
            stack.append(x.res)


def combine(op: str, left: TypeInfo, right: TypeInfo) -> TypeInfo | None:
    """The info of a binary combination (``op`` as in :mod:`.combinators`), or None on a clash.

    The names of both sides are merged (a name on both sides: its types unified; ground types
    must be equal); a name is resolved under the substitution only when the substitution binds
    one of its variables (``TypeInfo.open``), so a combination costs the names it touches, not
    every name of the span."""
    s: dict = {}
    lt, rt = left.type, right.type
    mr = None
    if left.vnames and right.vnames and not left.vnames.isdisjoint(right.vnames):
        mr = {}                     # (an entry used on both sides: rename the right apart)
        rt = _rename(rt, mr)
    names = dict(left.names)
    lopen, ropen = left.open, right.open
    opened = dict(lopen)
    for k, v in right.names.items():
        vvars = ropen.get(k)
        if vvars is not None and mr is not None:
            v = _rename(v, mr)
            got: set = set()
            _variables(v, got)
            vvars = frozenset(got)
        old = names.get(k)
        if old is None:
            names[k] = v
            if vvars is not None:
                opened[k] = vvars
            continue
        if old is v:
            continue
        if vvars is None and k not in lopen:    # both ground
            if old == v:
                continue
            return None
        if not unify_types(old, v, s):
            return None
    f, g = (lt, rt) if op.endswith("<") else (rt, lt)
    if op.startswith("app"):
        res = _fresh()
        ok = unify_types(f, FunctionType(g, res), s)
    else:
        a, b, c = _fresh(), _fresh(), _fresh()
        if op.startswith("comp"):      # λz.f(g(z))
            ok = unify_types(g, FunctionType(a, b), s) and unify_types(f, FunctionType(b, c), s)
        else:                          # λz.f(z)(g(z))
            ok = (unify_types(g, FunctionType(a, b), s)
                  and unify_types(f, FunctionType(a, FunctionType(b, c)), s))
        res = FunctionType(a, c)
    if not ok:
        return None
    res = _resolve(res, s)
    vars_: set = set()
    _variables(res, vars_)
    if s and opened:
        touched = [k for k, vs in opened.items() if not vs.isdisjoint(s)]
        for k in touched:
            v = names[k] = _resolve(names[k], s)
            got = set()
            _variables(v, got)
            if got:
                opened[k] = frozenset(got)
            else:
                del opened[k]
    if opened:
        vars_.update(*opened.values())
    return TypeInfo(res, names, frozenset(vars_), opened)


def raised(info: TypeInfo) -> TypeInfo:
    """The info of ``λF.F(a)``: ``<<type(a),r>,r>``."""
    r = _fresh()
    return TypeInfo(FunctionType(FunctionType(info.type, r), r), info.names,
                    info.vnames | {r.name}, info.open)


# ------------------------------------------------------------------ a lexicon-wide typing

def _category_type(cat, atom_types: dict, atoms: dict):
    """The type of ``cat`` with one type per atom name (its declared type, else one variable
    per name, kept in ``atoms``); None for a category with a variable."""
    if cat.is_atom:
        t = atom_types.get(cat.name)
        if t is None:
            t = atoms.get(cat.name)
            if t is None:
                t = atoms[cat.name] = _fresh()
        return t
    if cat.is_var:
        return None
    a = _category_type(cat.arg, atom_types, atoms)
    r = _category_type(cat.result, atom_types, atoms)
    return None if a is None or r is None else FunctionType(a, r)


def consistent(entries, unary, atom_types: dict) -> bool:
    """Whether one typing fits every entry and unary rule at once: each atomic category one
    type (its declared one, else a variable shared by the whole lexicon), each constant and
    free variable one type, every meaning the type of its category.

    Then no combination of meanings the category rules allow can fail :func:`combine`: a
    derivation's constraints (each use of an entry a copy of its info, names unified across
    uses, each combination's function type) are all met by that one typing, since by
    induction every item's meaning has the type of its category under it and every name its
    one type. The exact chart skips the per-combination check for such a lexicon (the same
    items, none rejected: ``tests/ccg/test_chart_typecheck.py`` compares the two). False for
    a category variable (a polymorphic category), an unchecked meaning or a unary rule whose
    source has a variable."""
    s: dict = {}
    atoms: dict = {}
    names: dict = {}

    def fits(info, cat_type) -> bool:
        if info is None or cat_type is None or not unify_types(info.type, cat_type, s):
            return False
        for k, v in info.names.items():
            old = names.get(k)
            if old is None:
                names[k] = v
            elif not unify_types(old, v, s):
                return False
        return True

    for e in entries:
        if e.semantics is None:
            continue
        if not fits(e.type_info, _category_type(e.category, atom_types, atoms)):
            return False
    for u in unary:
        if u.source.has_var or u.target.has_var:
            return False
        src = _category_type(u.source, atom_types, atoms)
        tgt = _category_type(u.target, atom_types, atoms)
        if u.semantics is None:
            if not unify_types(src, tgt, s):
                return False
        elif not fits(u.type_info, FunctionType(src, tgt)):
            return False
    return True
