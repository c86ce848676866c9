"""Type inference (monomorphic, Hindley–Milner style unification) against a signature.

Unknown constants get type variables that are solved from their use; each name has one type
throughout a term. Connectives and quantified bodies are ``t``; ``=`` relates two terms of one
type. A clash raises ``LogicTypeError`` naming the subterm and both types. Everything is
iterative (explicit stacks), including unification and the occurs check.

A shared subterm (the same object at several places, as normal forms have) of
``SHARED_MIN_SIZE`` nodes or more that binds no variable is typed once: in a monomorphic term
every occurrence gets the same type, so the work is linear in the distinct nodes, not in the
tree (2³⁰ leaves for a 30-deep ``(\\x.g(x,x))(…)``). Subterms with binders are typed at each
occurrence (their bound variables may take other types there).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import LogicTypeError
from .terms import SHARED_MIN_SIZE, App, Binder, Const, Eq, Lam, Not, Term, Var
from .types import (BasicType, FunctionType, Signature, T, Type, TypeVar, find_type, occurs_in,
                    resolve_type, unify_types)

__all__ = ["TypeResult", "infer_types", "well_typed"]


@dataclass(frozen=True)
class TypeResult:
    """The inferred ``type`` of a term, and the types of its constants and free variables."""

    type: Type
    constants: dict[str, Type] = field(default_factory=dict)
    free_variables: dict[str, Type] = field(default_factory=dict)

    def __str__(self):
        return str(self.type)


def _short(term, limit: int = 160) -> str:
    from .printer import to_ascii
    text = to_ascii(term, limit=limit)
    return text if len(text) <= limit else text[:limit - 1] + "…"


class _Solver:
    def __init__(self, subtypes: dict[str, str] | None = None):
        self.bind: dict[str, Type] = {}
        self.count = 0
        self.up = subtypes or {}

    def compatible(self, x: Type, y: Type) -> bool:
        """Two basic types meet when one is an ancestor of the other in ``subtypes``."""
        if type(x) is not BasicType or type(y) is not BasicType or not self.up:
            return False
        return _above(self.up, x.name, y.name) or _above(self.up, y.name, x.name)

    def fresh(self) -> TypeVar:
        self.count += 1
        return TypeVar(f"?{self.count}")

    def find(self, t: Type) -> Type:
        return find_type(t, self.bind)

    def resolve(self, t: Type) -> Type:
        return resolve_type(t, self.bind)

    def occurs(self, name: str, t: Type) -> bool:
        return occurs_in(name, t, self.bind)

    def unify(self, a: Type, b: Type) -> bool:
        return unify_types(a, b, self.bind, self.compatible if self.up else None)


def _above(up: dict[str, str], name: str, ancestor: str) -> bool:
    seen = 0
    while name != ancestor and name in up and seen <= len(up):
        name, seen = up[name], seen + 1
    return name == ancestor


def _instantiate(solver: _Solver, ty: Type, mapping: dict[str, TypeVar]) -> Type:
    if not ty.variables():
        return ty
    out: list[Type] = []
    stack: list = [ty]
    while stack:
        item = stack.pop()
        if item is None:
            res = out.pop()
            arg = out.pop()
            out.append(FunctionType(arg, res))
        elif type(item) is FunctionType:
            stack.extend((None, item.res, item.arg))
        elif type(item) is TypeVar:
            if item.name not in mapping:
                mapping[item.name] = solver.fresh()
            out.append(mapping[item.name])
        else:
            out.append(item)
    return out[0]


def _pretty(solver: _Solver, types: list[Type]) -> list[Type]:
    """Resolve and rename remaining variables ?a, ?b, … in order of appearance."""
    resolved = [solver.resolve(t) for t in types]
    names: dict[str, TypeVar] = {}
    alphabet = "abcdefghijklmnopqrstuvwxyz"

    def rename(t: Type) -> Type:
        order = []
        stack = [t]
        while stack:
            x = stack.pop()
            if type(x) is FunctionType:
                stack.append(x.res)
                stack.append(x.arg)
            elif type(x) is TypeVar and x.name not in names:
                i = len(names)
                names[x.name] = TypeVar("?" + (alphabet[i] if i < 26 else f"t{i}"))
                order.append(x)
        if not names:
            return t
        tmp = _Solver()
        tmp.bind = {k: v for k, v in names.items()}
        return tmp.resolve(t)

    return [rename(t) for t in resolved]


def infer_types(term: Term, signature: Signature | dict | None = None, *,
                expect: Type | str | None = None,
                subtypes: dict[str, str] | None = None) -> TypeResult:
    """Infer the type of ``term`` (optionally required to be ``expect``), using and extending
    ``signature`` (name → type; applies to constants and free variables). ``subtypes`` (basic
    type name → parent, e.g. ``{"s": "lo", "lo": "e"}``) lets two basic types meet when one is
    an ancestor of the other (a state where a location is expected, an entity variable
    where a state is); a type variable takes the first basic type it meets."""
    if signature is None:
        sig = Signature()
    elif isinstance(signature, Signature):
        sig = signature
    else:
        sig = Signature(signature)
    solver = _Solver(subtypes)
    named: dict[tuple[str, str], Type] = {}   # ("c"|"v", name) -> type of that free name
    scope: dict[str, list[Type]] = {}
    out: list[Type] = []
    plain: list[bool] = []     # beside ``out``: whether that subterm binds no variable
    memo: dict[int, Type] = {}   # id of a large binder-free subterm -> its type
    stack: list = [(0, term)]
    pop, push = stack.pop, stack.append

    def free_type(kind: str, name: str) -> Type:
        key = (kind, name)
        ty = named.get(key)
        if ty is None:
            given = sig.get(name)
            ty = _instantiate(solver, given, {}) if given is not None else solver.fresh()
            named[key] = ty
        return ty

    def show(t: Type) -> str:
        return str(_pretty(solver, [t])[0])

    while stack:
        phase, t = pop()
        tt = type(t)
        if phase == 0:
            if tt is Var:
                bound = scope.get(t.name)
                out.append(bound[-1] if bound else free_type("v", t.name))
                plain.append(True)
            elif tt is Const:
                out.append(free_type("c", t.name))
                plain.append(True)
            elif t._size >= SHARED_MIN_SIZE and id(t) in memo:
                out.append(memo[id(t)])
                plain.append(True)
            elif isinstance(t, Binder):
                v = solver.fresh()
                scope.setdefault(t.var.name, []).append(v)
                push((1, t))
                push((0, t.body))
            else:
                push((1, t))
                for k in reversed(t.children()):
                    push((0, k))
            continue
        # phase 1: children's types are on ``out``
        ok = plain.pop()
        if not (tt is Not or isinstance(t, Binder)):
            ok = plain.pop() and ok
        if tt is App:
            arg_t = out.pop()
            fn_t = out.pop()
            res = solver.fresh()
            if not solver.unify(fn_t, FunctionType(arg_t, res)):
                f = solver.find(fn_t)
                if type(f) is FunctionType:
                    raise LogicTypeError(
                        f"type clash in {_short(t)}: the function {_short(t.fn)} has type {show(fn_t)} and cannot "
                        f"take {_short(t.arg)} of type {show(arg_t)} (its argument must have type "
                        f"{show(f.arg)})")
                if type(f) is TypeVar:
                    raise LogicTypeError(
                        f"type clash in {_short(t)}: {_short(t.fn)} would need an infinite type (a function "
                        f"taking {_short(t.arg)} of type {show(arg_t)}, which is itself)")
                raise LogicTypeError(
                    f"type clash in {_short(t)}: {_short(t.fn)} has type {show(fn_t)}, not a function type, so it "
                    f"cannot take {_short(t.arg)} of type {show(arg_t)}")
            out.append(res)
        elif isinstance(t, Binder):
            body_t = out.pop()
            var_t = scope[t.var.name].pop()
            if not scope[t.var.name]:
                del scope[t.var.name]
            if tt is Lam:
                out.append(FunctionType(var_t, body_t))
            else:
                if not solver.unify(body_t, T):
                    raise LogicTypeError(
                        f"type clash in {_short(t)}: the body {_short(t.body)} has type {show(body_t)}, "
                        f"but a quantified body must have type t")
                out.append(T)
        elif tt is Not:
            body_t = out.pop()
            if not solver.unify(body_t, T):
                raise LogicTypeError(f"type clash in {_short(t)}: the negated {_short(t.body)} has type "
                                     f"{show(body_t)}, but negation needs type t")
            out.append(T)
        elif tt is Eq:
            right_t = out.pop()
            left_t = out.pop()
            if not solver.unify(left_t, right_t):
                raise LogicTypeError(f"type clash in {_short(t)}: {_short(t.left)} has type {show(left_t)} but "
                                     f"{_short(t.right)} has type {show(right_t)}; '=' needs one type")
            out.append(T)
        else:
            right_t = out.pop()
            left_t = out.pop()
            op = {"And": "&", "Or": "|", "Imp": "->", "Iff": "<->"}[tt.__name__]
            for side, st in ((t.left, left_t), (t.right, right_t)):
                if not solver.unify(st, T):
                    raise LogicTypeError(f"type clash in {_short(t)}: the operand {_short(side)} of '{op}' has type "
                                         f"{show(st)}, but '{op}' needs type t")
            out.append(T)
        ok = ok and not isinstance(t, Binder)
        plain.append(ok)
        if ok and t._size >= SHARED_MIN_SIZE:
            memo[id(t)] = out[-1]
    result = out[0]
    if expect is not None:
        from .types import parse_type
        want = parse_type(expect)
        if not solver.unify(result, _instantiate(solver, want, {})):
            raise LogicTypeError(f"{_short(term)} has type {show(result)}, expected {want}")
    keys = sorted(named)
    pretty = _pretty(solver, [result] + [named[k] for k in keys])
    consts = {k[1]: ty for k, ty in zip(keys, pretty[1:]) if k[0] == "c"}
    frees = {k[1]: ty for k, ty in zip(keys, pretty[1:]) if k[0] == "v"}
    return TypeResult(pretty[0], consts, frees)


def well_typed(term: Term, signature: Signature | dict | None = None) -> bool:
    """True when ``term`` has a type under ``signature``."""
    try:
        infer_types(term, signature)
    except LogicTypeError:
        return False
    return True
