"""The inverse-λ operators of NL2KR (SPEC §4, "Learning") on top of ``reasoner.logic.unify``.

``inverse_left(H, G)`` finds functions F with ``F(G) ≡β H``; ``inverse_right(H, F)`` finds
arguments G with ``F(G) ≡β H``. Both return a tuple of candidates (empty: no solution), every
one verified by β-normalising the application and comparing up to α.

Candidate bound: ``inverse_left`` returns at most ``limit`` (default :data:`MAX_CANDIDATES`)
functions: first the ones of the higher-order pattern unifier (``solve_function``: every
occurrence of each instance of G abstracted, most specific first), then, for a closed G that
occurs k ≥ 2 times with k ≤ :data:`MAX_OCCURRENCES`, the abstractions of proper non-empty
subsets of its occurrences (larger subsets first, then left to right). A vacuous F
(``λv.H`` with v unused) is never returned: a meaning must use its argument.
``inverse_right`` has at most one solution inside the pattern fragment.
"""
from __future__ import annotations

from itertools import combinations

from .. import logic
from ..errors import UnificationError
from ..logic import App, Binary, Binder, Const, Lam, Not, Term, Var

__all__ = ["inverse_left", "inverse_right", "canonical", "MAX_CANDIDATES", "MAX_OCCURRENCES"]

#: Most functions ``inverse_left`` returns for one problem.
MAX_CANDIDATES = 4
#: Partial abstractions are tried only when G occurs at most this many times in H.
MAX_OCCURRENCES = 4

_NAMES = {1: ("x",), 2: ("y", "x"), 3: ("z", "y", "x")}


def _verified(f: Term, g: Term, h: Term) -> bool:
    return logic.alpha_equivalent(logic.normalize(App(f, g)), h)


def _vacuous(f: Term) -> bool:
    return type(f) is Lam and f.var not in logic.free_variables(f.body)


def _count(term: Term, g: Term) -> int:
    key = logic.alpha_key(g)
    return sum(1 for s in _occurrences(term) if logic.alpha_key(s) == key)


def _occurrences(term: Term):
    """Subterms in left-to-right pre-order (with repetitions)."""
    stack = [term]
    while stack:
        t = stack.pop()
        yield t
        stack.extend(reversed(t.children()))


def _replace(term: Term, key, chosen: frozenset, var: Var, counter: list) -> Term:
    """``term`` with the occurrences (pre-order numbers in ``chosen``) of the closed subterm
    whose α-key is ``key`` replaced by ``var``."""
    if logic.alpha_key(term) == key:
        i = counter[0]
        counter[0] += 1
        if i in chosen:
            return var
        return term
    t = type(term)
    if t is Var or t is Const:
        return term
    if isinstance(term, Binder):
        return t(term.var, _replace(term.body, key, chosen, var, counter))
    if isinstance(term, Binary):
        left = _replace(term.left, key, chosen, var, counter)
        return t(left, _replace(term.right, key, chosen, var, counter))
    if t is Not:
        return Not(_replace(term.body, key, chosen, var, counter))
    if t is App:
        fn = _replace(term.fn, key, chosen, var, counter)
        return App(fn, _replace(term.arg, key, chosen, var, counter))
    raise TypeError(f"unexpected term {term!r}")


def inverse_left(h, g, *, limit: int = MAX_CANDIDATES) -> tuple[Term, ...]:
    """Functions F with ``F(G) ≡β H`` (at most ``limit``; empty when none)."""
    h, g = logic.normalize(_term(h)), logic.normalize(_term(g))
    out: list[Term] = []
    seen: set = set()

    def keep(f: Term) -> None:
        f = canonical(f)
        k = logic.alpha_key(f)
        if k in seen or _vacuous(f) or not _verified(f, g, h):
            return
        seen.add(k)
        out.append(f)

    try:
        for f in logic.solve_function(h, g):
            keep(f)
    except UnificationError:
        pass  # outside the pattern fragment: only the partial abstractions below
    if not logic.free_names(g) and type(g) is not Lam:
        n = _count(h, g)
        if 2 <= n <= MAX_OCCURRENCES:
            v = Var(logic.fresh_name("v", logic.names(h) | logic.names(g)))
            key = logic.alpha_key(g)
            for size in range(n - 1, 0, -1):
                for chosen in combinations(range(n), size):
                    keep(Lam(v, _replace(h, key, frozenset(chosen), v, [0])))
    return tuple(out[:limit])


def inverse_right(h, f) -> tuple[Term, ...]:
    """Arguments G with ``F(G) ≡β H``: one inside the pattern fragment, none when F ignores
    its argument, cannot produce H, or applies it outside the fragment."""
    h, f = logic.normalize(_term(h)), logic.normalize(_term(f))
    try:
        g = logic.solve_argument(h, f)
    except UnificationError:
        return ()
    if g is None:
        return ()
    g = canonical(logic.normalize(g))
    return (g,) if _verified(f, g, h) else ()


def canonical(term: Term) -> Term:
    """``term`` with its leading λ-variables renamed by position (innermost ``x``, then ``y``,
    ``z``; ``v1``… beyond three), so that equal meanings print alike."""
    term = _term(term)
    vars_, body = [], term
    while type(body) is Lam:
        vars_.append(body.var)
        body = body.body
    if not vars_:
        return term
    n = len(vars_)
    targets = _NAMES.get(n) or tuple(f"v{i + 1}" for i in range(n))
    bound_inside = logic.names(body) - {v.name for v in vars_}
    if set(targets) & bound_inside or len(set(v.name for v in vars_)) != n:
        return term
    mapping = {v: Var(t) for v, t in zip(vars_, targets)}
    new_body = logic.substitute_many(body, mapping)
    out = new_body
    for t in reversed(targets):
        out = Lam(Var(t), out)
    return out if logic.alpha_equivalent(out, term) else term


def _term(t) -> Term:
    return logic.parse(t) if isinstance(t, str) else t
