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

__all__ = ["TypeInfo", "from_result", "combine", "raised"]

_ids = itertools.count()


def _fresh() -> TypeVar:
    return TypeVar(f"?k{next(_ids)}")


class TypeInfo:
    """A meaning's type, its free names' types, and (a superset of) the type variables in them
    (immutable). Infos over disjoint material have disjoint variables, so combining them needs
    no renaming; overlapping ones (an entry used twice) are renamed apart."""

    __slots__ = ("type", "names", "vars")

    def __init__(self, type_, names: dict, vars_: frozenset = frozenset()):
        object.__setattr__(self, "type", type_)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "vars", vars_)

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
    return TypeInfo(_rename(type_, m), {k: _rename(v, m) for k, v in names.items()},
                    frozenset(_rename(v, m) for v in vars_))


def from_result(term_type, constants: dict, free_variables: dict) -> TypeInfo:
    """The info of a lexical meaning from its (unified) type and ``infer_types`` names."""
    m: dict = {}   # the result's type variables renamed to fresh info variables
    names = {("c", k): _rename(v, m) for k, v in constants.items()}
    names.update({("v", k): _rename(v, m) for k, v in free_variables.items()})
    t = _rename(term_type, m)
    return TypeInfo(t, names, frozenset(m.values()))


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


def _resolve(t, s: dict):
    return t if _ground(t) else resolve_type(t, s)


def _merge(left: TypeInfo, right: TypeInfo, s: dict):
    """The infos' types (the right one renamed apart when their variables overlap) and their
    names with the shared ones unified; returns (ltype, rtype, names, vars)."""
    lt, rt = left.type, right.type
    rename = bool(left.vars & right.vars)
    vars_ = left.vars | right.vars
    mr: dict = {}
    if rename:
        rt = _rename(rt, mr)
    names = dict(left.names)
    for k, v in right.names.items():
        if rename:
            v = _rename(v, mr)
        old = names.get(k)
        if old is not None and old == v:
            continue
        if old is not None:
            if not unify_types(old, v, s):
                return None
        else:
            names[k] = v
    if mr:
        vars_ = vars_ | frozenset(mr.values())
    return lt, rt, names, vars_


def combine(op: str, left: TypeInfo, right: TypeInfo) -> TypeInfo | None:
    """The info of a binary combination (``op`` as in :mod:`.combinators`), or None on a clash."""
    s: dict = {}
    merged = _merge(left, right, s)
    if merged is None:
        return None
    lt, rt, names, vars_ = merged
    f, g = (lt, rt) if op.endswith("<") else (rt, lt)
    if op.startswith("app"):
        res = _fresh()
        new = (res,)
        ok = unify_types(f, FunctionType(g, res), s)
    else:
        a, b, c = _fresh(), _fresh(), _fresh()
        new = (a, b, c)
        if op.startswith("comp"):      # λz.f(g(z))
            ok = unify_types(g, FunctionType(a, b), s) and unify_types(f, FunctionType(b, c), s)
        else:                          # λz.f(z)(g(z))
            ok = (unify_types(g, FunctionType(a, b), s)
                  and unify_types(f, FunctionType(a, FunctionType(b, c)), s))
        res = FunctionType(a, c)
    if not ok:
        return None
    if s:
        names = {k: _resolve(v, s) for k, v in names.items()}
    return TypeInfo(_resolve(res, s), names, vars_.union(new))


def raised(info: TypeInfo) -> TypeInfo:
    """The info of ``λF.F(a)``: ``<<type(a),r>,r>``."""
    r = _fresh()
    return TypeInfo(FunctionType(FunctionType(info.type, r), r), info.names, info.vars | {r})

