"""Incremental type checking of chart meanings.

Each chart item carries a :class:`TypeInfo`: the principal type of its meaning and the types of
the constants and free variables in it. Combining two items unifies their infos the way the
combinator builds the term (application, composition, substitution, raising), so every
derivation's meaning is type checked without re-inferring the whole term; a constant used at
two types anywhere in a derivation is a clash. Lexical infos come from
``reasoner.logic.infer_types`` at load time. Internally a type is ``'e'``, ``'t'``, another
basic name, an ``int`` (a type variable) or ``('>', arg, result)``.
"""
from __future__ import annotations

import itertools

from ..logic import types as _types

__all__ = ["TypeInfo", "from_result", "combine", "raised", "to_logic"]

_ids = itertools.count()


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
        return f"TypeInfo({_show(self.type)})"

    def __reduce__(self):
        return (_unpickled, (self.type, self.names, self.vars))


def _unpickled(type_, names: dict, vars_: frozenset) -> TypeInfo:
    """A pickled info with its type variables renamed to fresh ones of this process (variables
    are process-unique counters: another process's numbers would meet this one's)."""
    m: dict = {}
    return TypeInfo(_rename(type_, m), {k: _rename(v, m) for k, v in names.items()},
                    frozenset(_rename(v, m) for v in sorted(vars_)))


def _from_logic(t, varmap: dict):
    if isinstance(t, _types.FunctionType):
        return (">", _from_logic(t.arg, varmap), _from_logic(t.res, varmap))
    if isinstance(t, _types.TypeVar):
        v = varmap.get(t.name)
        if v is None:
            v = varmap[t.name] = next(_ids)
        return v
    return t.name


def to_logic(t):
    """An internal type as a ``reasoner.logic`` type."""
    if type(t) is tuple:
        return _types.FunctionType(to_logic(t[1]), to_logic(t[2]))
    if type(t) is int:
        return _types.TypeVar(f"t{t}")
    return _types.BasicType(t)


def _show(t) -> str:
    return str(to_logic(t))


def from_result(term_type, constants: dict, free_variables: dict) -> TypeInfo:
    """The info of a lexical meaning from its (unified) type and ``infer_types`` names."""
    varmap: dict = {}
    names = {("c", k): _from_logic(v, varmap) for k, v in constants.items()}
    names.update({("v", k): _from_logic(v, varmap) for k, v in free_variables.items()})
    t = _from_logic(term_type, varmap)
    return TypeInfo(t, names, frozenset(varmap.values()))


def _walk(t, s):
    while type(t) is int and t in s:
        t = s[t]
    return t


def _occurs(v, t, s) -> bool:
    t = _walk(t, s)
    if t == v:
        return True
    if type(t) is tuple:
        return _occurs(v, t[1], s) or _occurs(v, t[2], s)
    return False


def _unify(a, b, s) -> bool:
    a, b = _walk(a, s), _walk(b, s)
    if a == b:
        return True
    if type(a) is int:
        if _occurs(a, b, s):
            return False
        s[a] = b
        return True
    if type(b) is int:
        if _occurs(b, a, s):
            return False
        s[b] = a
        return True
    if type(a) is tuple and type(b) is tuple:
        return _unify(a[1], b[1], s) and _unify(a[2], b[2], s)
    return False


_GROUND: dict = {}   # a cache: type → whether it has no type variable


def _ground(t) -> bool:
    if type(t) is str:
        return True
    if type(t) is int:
        return False
    g = _GROUND.get(t)
    if g is None:
        g = _GROUND[t] = _ground(t[1]) and _ground(t[2])
    return g


def _resolve(t, s):
    if type(t) is str or (type(t) is tuple and _ground(t)):
        return t
    t = _walk(t, s)
    if type(t) is tuple:
        return (">", _resolve(t[1], s), _resolve(t[2], s))
    return t


def _rename(t, m):
    if type(t) is str:
        return t
    if type(t) is int:
        v = m.get(t)
        if v is None:
            v = m[t] = next(_ids)
        return v
    if _ground(t):
        return t
    return (">", _rename(t[1], m), _rename(t[2], m))


def _fresh():
    return next(_ids)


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
        if rename and not (type(v) is str or _ground(v)):
            v = _rename(v, mr)
        old = names.get(k)
        if old is not None and old == v:
            continue
        if old is not None:
            if not _unify(old, v, s):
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
        ok = _unify(f, (">", g, res), s)
    else:
        a, b, c = _fresh(), _fresh(), _fresh()
        new = (a, b, c)
        if op.startswith("comp"):      # λz.f(g(z))
            ok = _unify(g, (">", a, b), s) and _unify(f, (">", b, c), s)
        else:                          # λz.f(z)(g(z))
            ok = _unify(g, (">", a, b), s) and _unify(f, (">", a, (">", b, c)), s)
        res = (">", a, c)
    if not ok:
        return None
    if s:
        names = {k: _resolve(v, s) for k, v in names.items()}
    return TypeInfo(_resolve(res, s), names, vars_.union(new))


def raised(info: TypeInfo) -> TypeInfo:
    """The info of ``λF.F(a)``: ``<<type(a),r>,r>``."""
    r = _fresh()
    return TypeInfo((">", (">", info.type, r), r), info.names, info.vars | {r})
