"""Structural operations on λ-terms, all iterative: free variables, capture-avoiding
substitution, α-equivalence and its canonical key, η-reduction and small constructors."""
from __future__ import annotations

from collections import Counter
from typing import Callable, Iterable, Iterator

from .terms import (And, App, Binary, Binder, Const, Lam, Not, Or, Term, Var, VARIABLE_NAME,
                    make_name)

__all__ = [
    "free_variables", "free_names", "constants", "names", "substitute", "substitute_many",
    "alpha_key", "alpha_equivalent", "eta_reduce", "app", "lam", "conj", "disj", "uncurry",
    "subterms", "size", "fresh_name", "rename_constants", "map_leaves", "constant_names",
    "constant_counts",
]


def subterms(term: Term) -> Iterator[Term]:
    """Every subterm, pre-order, left to right (binder variables are not visited)."""
    stack = [term]
    while stack:
        t = stack.pop()
        yield t
        kids = t.children()
        if kids:
            stack.extend(reversed(kids))


def size(term: Term) -> int:
    """Number of nodes of ``term`` as a tree (a shared subterm counts at every occurrence); O(1),
    cached at construction."""
    return term._size


def names(term: Term) -> set[str]:
    """Every name occurring in ``term``: variables (bound or free), binders and constants."""
    out: set[str] = set()
    stack = [term]
    while stack:
        t = stack.pop()
        tt = type(t)
        if tt is Var or tt is Const:
            out.add(t.name)
        elif isinstance(t, Binder):
            out.add(t.var.name)
            stack.append(t.body)
        else:
            stack.extend(t.children())
    return out


_EXIT = object()


def free_names(term: Term) -> set[str]:
    """Names of the free variables of ``term``."""
    free: set[str] = set()
    _free_into(term, frozenset(), free)
    return free


def _free_into(t: Term, bound: frozenset, free: set) -> None:
    """Add the names of ``t``'s free variables (outside ``bound``) to ``free``. Of a node's two
    children the smaller is a call and the larger the next turn of the loop (sizes are cached), so
    the nesting of calls is at most log2 of the size, whatever the shape; leaf children are
    looked at where they stand (no call)."""
    while True:
        tt = type(t)
        if tt is App:
            a = t.fn
            ta = type(a)
            if ta is Const:     # f(…): a constant head (the commonest), then its argument
                t = t.arg
                continue
            if ta is Var:
                if a.name not in bound:
                    free.add(a.name)
                t = t.arg
                while type(t) is App and t.fn is a:     # the same head again, F(F(F(x)))
                    t = t.arg
                continue
            b = t.arg
        elif tt is Var:
            if t.name not in bound:
                free.add(t.name)
            return
        elif tt is Const:
            return
        elif tt is Not:
            t = t.body
            continue
        elif isinstance(t, Binder):
            bound = bound | {t.var.name}
            t = t.body
            continue
        else:
            a, b = t.left, t.right
        if a._size > b._size:
            a, b = b, a
        ta = type(a)
        if ta is Var:
            if a.name not in bound:
                free.add(a.name)
        elif ta is not Const:
            _free_into(a, bound, free)
        t = b


def free_variables(term: Term) -> frozenset[Var]:
    """The free variables of ``term`` (constants are not variables)."""
    return frozenset(Var(n) for n in free_names(term))


def constants(term: Term) -> frozenset[Const]:
    """Every constant occurring in ``term``."""
    return frozenset(t for t in subterms(term) if type(t) is Const)


def constant_names(term: Term) -> list[str]:
    """The names of ``term``'s constants with repetition, in pre-order (left to right), under
    every connective, quantifier and ``=`` (``all x.(dog(x) -> barks(x))`` → dog, barks)."""
    out: list[str] = []
    stack = [term]
    pop, push = stack.pop, stack.append
    while stack:
        t = pop()
        tt = type(t)
        if tt is Const:
            out.append(t.name)
        elif tt is App:
            push(t.arg)
            push(t.fn)
        elif tt is not Var:
            stack.extend(reversed(t.children()))
    return out


def constant_counts(term: Term) -> Counter:
    """How often each constant name occurs in ``term`` (see :func:`constant_names`)."""
    return Counter(constant_names(term))


def fresh_name(base: str, avoid: set[str] | frozenset[str]) -> str:
    """``base`` if not in ``avoid``, else ``base`` with the first numeric suffix not in ``avoid``."""
    if base not in avoid:
        return base
    stem = base.rstrip("0123456789") or base
    if not VARIABLE_NAME.match(stem + "1") and VARIABLE_NAME.match(base):
        stem = base[0]
    i = 1
    while f"{stem}{i}" in avoid:
        i += 1
    return f"{stem}{i}"


class _Build:
    __slots__ = ("cls", "var", "n")

    def __init__(self, cls, var=None, n=0):
        self.cls, self.var, self.n = cls, var, n


def _assemble(out: list, b: _Build) -> None:
    cls = b.cls
    if cls is App or issubclass(cls, Binary):
        right = out.pop()
        left = out.pop()
        out.append(cls(left, right))
    elif cls is Not:
        out.append(Not(out.pop()))
    else:
        out.append(cls(b.var, out.pop()))


def map_leaves(term: Term, leaf: Callable[[Term], Term]) -> Term:
    """Rebuild ``term`` with every ``Var``/``Const`` occurrence (not binder variables) replaced by
    ``leaf(occurrence)``; no capture check (callers decide). Unchanged subterms are shared."""
    out: list[Term] = []
    stack: list = [term]
    pop, push = stack.pop, stack.append
    while stack:
        t = pop()
        tt = type(t)
        if tt is _Build:
            n = 1 if (t.cls is Not or issubclass(t.cls, Binder)) else 2
            kids = out[-n:]
            orig = t.var
            if all(k is o for k, o in zip(kids, orig.children())):
                del out[-n:]
                out.append(orig)
            else:
                _assemble(out, _Build(t.cls, getattr(orig, "var", None)))
            continue
        if tt is Var or tt is Const:
            out.append(leaf(t))
            continue
        push(_Build(tt, t))
        kids = t.children()
        for k in reversed(kids):
            push(k)
    return out[0]


def rename_constants(term: Term, mapping: dict[str, Term]) -> Term:
    """Replace constants by name (``{name: replacement}``), without any capture check."""
    return map_leaves(term, lambda t: mapping.get(t.name, t) if type(t) is Const else t)


def substitute_many(term: Term, mapping: dict[Var, Term] | dict[str, Term]) -> Term:
    """Simultaneous capture-avoiding substitution of free variables (keys: ``Var`` or names)."""
    env = {(k.name if isinstance(k, Var) else k): v for k, v in mapping.items()}
    if not env:
        return term
    repl_free: set[str] = set()
    for v in env.values():
        repl_free |= free_names(v)
    avoid = names(term) | repl_free | set(env)
    out: list[Term] = []
    stack: list = [(term, env)]
    pop, push = stack.pop, stack.append
    while stack:
        item = pop()
        if type(item) is _Build:
            _assemble(out, item)
            continue
        t, env = item
        tt = type(t)
        if tt is Var:
            out.append(env.get(t.name, t))
        elif tt is Const or not env:
            out.append(t)
        elif isinstance(t, Binder):
            x = t.var.name
            if x in env:
                env = {k: v for k, v in env.items() if k != x}
            var = t.var
            if env and x in repl_free:
                new = fresh_name(x, avoid)
                avoid.add(new)
                var = Var(new)
                env = dict(env)
                env[x] = var
            push(_Build(tt, var))
            push((t.body, env))
        elif tt is Not:
            push(_Build(Not))
            push((t.body, env))
        else:
            push(_Build(tt))
            kids = t.children()
            push((kids[1], env))
            push((kids[0], env))
    return out[0]


def bind_constant_names(term: Term) -> Term:
    """Turn each ``Const(n)`` that lies under a binder of ``Var(n)`` into ``Var(n)``: a binder may
    bind a constant-like name (``exists _x.p(_x)``). One iterative pass, O(size) for any nesting
    (renaming per binder was quadratic in the nesting depth)."""
    out: list[Term] = []
    depth: dict[str, int] = {}   # name -> how many binders of it enclose the current node
    stack: list = [term]
    pop, push = stack.pop, stack.append
    while stack:
        t = pop()
        tt = type(t)
        if tt is _Build:
            if t.var is not None:   # a binder's scope ends
                depth[t.var.name] -= 1
            _assemble(out, t)
        elif tt is Const:
            out.append(Var(t.name) if depth.get(t.name) else t)
        elif tt is Var:
            out.append(t)
        elif isinstance(t, Binder):
            x = t.var.name
            depth[x] = depth.get(x, 0) + 1
            push(_Build(tt, t.var))
            push(t.body)
        elif tt is Not:
            push(_Build(Not))
            push(t.body)
        else:
            push(_Build(tt))
            kids = t.children()
            push(kids[1])
            push(kids[0])
    return out[0]


def substitute(term: Term, var: Var | str, replacement: Term) -> Term:
    """``term[var := replacement]``, renaming binders that would capture free variables."""
    return substitute_many(term, {var: replacement})


def alpha_key(term: Term) -> tuple:
    """A flat, hashable key equal for exactly the α-equivalent terms (bound variables become
    binder depths, de Bruijn levels)."""
    key: list = []
    emit = key.append
    scope: dict[str, list[int]] = {}
    depth = 0
    stack: list = [term]
    pop, push = stack.pop, stack.append
    while stack:
        t = pop()
        if t is _EXIT:
            name = pop()
            levels = scope[name]
            levels.pop()
            if not levels:
                del scope[name]
            depth -= 1
            continue
        tt = type(t)
        if tt is Var:
            levels = scope.get(t.name)
            if levels:
                emit(levels[-1])
            else:
                emit("v:" + t.name)
        elif tt is Const:
            emit("c:" + t.name)
        elif tt is App:
            emit("@")
            push(t.arg)
            push(t.fn)
        elif isinstance(t, Binder):
            emit(tt.__name__)
            name = t.var.name
            scope.setdefault(name, []).append(depth)
            depth += 1
            push(name)
            push(_EXIT)
            push(t.body)
        else:
            emit(tt.__name__)
            kids = t.children()
            for k in reversed(kids):
                push(k)
    return tuple(key)


def alpha_equivalent(a: Term, b: Term) -> bool:
    """True when ``a`` and ``b`` differ only in the names of bound variables."""
    if a is b:
        return True
    return alpha_key(a) == alpha_key(b)


def eta_reduce(term: Term) -> Term:
    """η-normal form: every ``\\x.f(x)`` with ``x`` not free in ``f`` becomes ``f``."""
    out: list[Term] = []
    stack: list = [term]
    pop, push = stack.pop, stack.append
    while stack:
        t = pop()
        tt = type(t)
        if tt is _Build:
            _assemble(out, t)
            if t.cls is Lam:
                lam_ = out[-1]
                body = lam_.body
                if (type(body) is App and type(body.arg) is Var and body.arg.name == lam_.var.name
                        and lam_.var.name not in free_names(body.fn)):
                    out[-1] = body.fn
            continue
        if tt is Var or tt is Const:
            out.append(t)
            continue
        push(_Build(tt, getattr(t, "var", None)))
        for k in reversed(t.children()):
            push(k)
    return out[0]


def _as_term(x) -> Term:
    if isinstance(x, Term):
        return x
    if isinstance(x, str):
        return make_name(x)
    raise TypeError(f"expected a Term or a name, got {type(x).__name__}")


def app(fn, *args) -> Term:
    """Curried application ``fn(a1)(a2)…``; names may be given as strings."""
    term = _as_term(fn)
    for a in args:
        term = App(term, _as_term(a))
    return term


def lam(variables: Iterable[str | Var] | str | Var, body: Term) -> Term:
    """``\\x y….body``; a constant in ``body`` named like a binder becomes that bound variable."""
    if isinstance(variables, (str, Var)):
        variables = [variables]
    vs = [v.name if isinstance(v, Var) else v for v in variables]
    if not vs:
        raise ValueError("lam() needs at least one variable")
    for name in reversed(vs):
        if not VARIABLE_NAME.match(name):
            body = rename_constants(body, {name: Var(name)})
        body = Lam(Var(name), body)
    return body


def _fold(cls, name: str, terms: tuple) -> Term:
    """Left-nested ``cls`` over ``terms`` (a tuple of terms, or one iterable of them)."""
    if len(terms) == 1 and not isinstance(terms[0], Term):
        terms = tuple(terms[0])
    if not terms:
        raise ValueError(f"{name}() needs at least one term")
    result = terms[0]
    for t in terms[1:]:
        result = cls(result, t)
    return result


def conj(*terms: Term) -> Term:
    """Left-nested conjunction ``t1 & t2 & …`` (as the parser builds it)."""
    return _fold(And, "conj", terms)


def disj(*terms: Term) -> Term:
    """Left-nested disjunction ``t1 | t2 | …``."""
    return _fold(Or, "disj", terms)


def uncurry(term: Term) -> tuple[Term, list[Term]]:
    """``f(a,b)`` → ``(f, [a, b])``; a non-application gives ``(term, [])``."""
    args = []
    while type(term) is App:
        args.append(term.arg)
        term = term.fn
    args.reverse()
    return term, args
