"""Higher-order pattern matching (Miller's fragment) and the two inverse-λ problems.

``match(pattern, target, metavars)`` finds a substitution σ for the unknowns of ``pattern`` with
``normalize(pattern σ) ≡α target``. An unknown may occur applied to distinct λ/quantifier-bound
variables (``M(x, y)``), where the solution is unique (``M = \\x y.…``); applied to closed terms
(``M(john)``), there are several solutions and, with ``ground_args="abstract"``, the one that
abstracts every occurrence of each argument is chosen. The target must be free of unknowns
(matching, not full unification).
"""
from __future__ import annotations

from functools import lru_cache
from typing import Iterable

from ..errors import UnificationError
from .normal import normalize
from .ops import (alpha_equivalent, alpha_key, fresh_name, free_names, names, size, subterms,
                  substitute_many, uncurry)
from .terms import App, Binder, Const, Lam, Not, Term, Var

__all__ = ["match", "unify_pattern", "solve_function", "solve_argument", "abstract_occurrences",
           "instantiate"]


def _meta_names(metavars, pattern: Term) -> set[str]:
    if metavars is None:
        return free_names(pattern)
    out = set()
    for m in metavars:
        out.add(m.name if isinstance(m, Var) else str(m))
    return out


def abstract_occurrences(term: Term, sub: Term, var: Var) -> Term:
    """``term`` with every occurrence of ``sub`` (up to α, not where a binder captures one of its
    free variables) replaced by ``var``."""
    key = alpha_key(sub)
    sub_free = free_names(sub)
    from .ops import _Build, _assemble
    n_sub = size(sub)
    out: list[Term] = []
    stack: list = [(term, frozenset())]
    while stack:
        item = stack.pop()
        if type(item) is _Build:
            _assemble(out, item)
            continue
        t, bound = item
        if type(t) is type(sub) and not (bound & sub_free) and (t == sub or (
                size(t) == n_sub and alpha_key(t) == key)):
            out.append(var)
            continue
        tt = type(t)
        if tt is Var or tt is Const:
            out.append(t)
        elif isinstance(t, Binder):
            stack.append(_Build(tt, t.var))
            stack.append((t.body, bound | {t.var.name}))
        else:
            stack.append(_Build(tt))
            for k in reversed(t.children()):
                stack.append((k, bound))
    return out[0]


def instantiate(term: Term, solution: dict) -> Term:
    """``normalize(term σ)``."""
    return normalize(substitute_many(term, solution))


def match(pattern: Term, target: Term, metavars: Iterable[Var | str] | None = None, *,
          ground_args: str = "error") -> dict[Var, Term] | None:
    """A substitution for ``metavars`` (default: the free variables of ``pattern``) making
    ``pattern`` β-equal to ``target`` up to α, or ``None`` when there is none. An unknown applied
    to anything but distinct bound variables (or, with ``ground_args="abstract"``, closed terms)
    is outside the fragment: ``UnificationError``."""
    if ground_args not in ("error", "abstract"):
        raise ValueError("ground_args must be 'error' or 'abstract'")
    p0, t0 = normalize(pattern), normalize(target)
    metas = _meta_names(metavars, p0)
    if metas & free_names(t0):
        clash = sorted(metas & free_names(t0))
        raise UnificationError(f"the target {t0} contains the unknowns {', '.join(clash)}; only "
                               f"matching against a target free of unknowns is supported")
    sol: dict[str, Term] = {}
    avoid = names(p0) | names(t0)
    # problem: (pattern, target, pattern scope name->level, target scope name->level, depth)
    stack: list = [(p0, t0, {}, {}, 0)]
    while stack:
        p, t, penv, tenv, depth = stack.pop()
        head, args = uncurry(p)
        if type(head) is Var and head.name in metas and head.name not in penv:
            cand = _flex(head, args, t, penv, tenv, avoid, metas, ground_args)
            if cand is None:
                return None
            old = sol.get(head.name)
            if old is None:
                sol[head.name] = cand
            elif not alpha_equivalent(old, cand):
                return None
            continue
        tp = type(p)
        if tp is Var:
            if p.name in penv:
                if type(t) is not Var or tenv.get(t.name) != penv[p.name]:
                    return None
            elif type(t) is not Var or t.name != p.name or t.name in tenv:
                return None
        elif tp is Const:
            if type(t) is not Const or t.name != p.name:
                return None
        elif tp is App:
            thead, targs = uncurry(t)
            if len(targs) != len(args):
                return None
            for a, b in zip(reversed(args), reversed(targs)):
                stack.append((a, b, penv, tenv, depth))
            stack.append((head, thead, penv, tenv, depth))
        elif type(t) is not tp:
            return None
        elif isinstance(p, Binder):
            penv2 = dict(penv)
            penv2[p.var.name] = depth
            tenv2 = dict(tenv)
            tenv2[t.var.name] = depth
            stack.append((p.body, t.body, penv2, tenv2, depth + 1))
        elif tp is Not:
            stack.append((p.body, t.body, penv, tenv, depth))
        else:
            stack.append((p.right, t.right, penv, tenv, depth))
            stack.append((p.left, t.left, penv, tenv, depth))
    return {Var(k): v for k, v in sorted(sol.items())}


def _flex(head: Var, args: list[Term], t: Term, penv: dict, tenv: dict, avoid: set,
          metas: set, ground_args: str) -> Term | None:
    levels = []
    pattern_ok = True
    for a in args:
        if type(a) is Var and a.name in penv and penv[a.name] not in levels:
            levels.append(penv[a.name])
        else:
            pattern_ok = False
            break
    ys = []
    for i in range(len(args)):
        y = fresh_name("v" if len(args) == 1 else f"v{i + 1}", avoid)
        avoid.add(y)
        ys.append(Var(y))
    t_free_bound = {n: tenv[n] for n in free_names(t) if n in tenv}
    if pattern_ok:
        mapping = {}
        for n, level in t_free_bound.items():
            if level not in levels:
                return None  # the solution would need a variable bound outside it
            mapping[n] = ys[levels.index(level)]
        body = substitute_many(t, mapping) if mapping else t
    else:
        bad = [a for a in args if (free_names(a) & (set(penv) | metas))]
        if ground_args != "abstract" or bad:
            raise UnificationError(
                f"outside the higher-order pattern fragment: the unknown {head.name} is applied to "
                f"{', '.join(str(a) for a in args)} (only distinct bound variables, or closed terms "
                f"with ground_args='abstract', are supported)")
        if t_free_bound:
            return None
        body = t
        for a, y in zip(args, ys):
            body = abstract_occurrences(body, normalize(a), y)
    for y in reversed(ys):
        body = Lam(y, body)
    return body


def unify_pattern(pattern: Term, target: Term, metavars: Iterable[Var | str] | None = None, *,
                  ground_args: str = "error") -> dict[Var, Term]:
    """Like ``match`` but raises ``UnificationError`` when there is no solution. Either side may
    hold the unknowns, not both."""
    metas = _meta_names(metavars, pattern) if metavars is not None else None
    if metas is not None and not (metas & free_names(normalize(pattern))) and \
            (metas & free_names(normalize(target))):
        pattern, target = target, pattern
    result = match(pattern, target, metas, ground_args=ground_args)
    if result is None:
        raise UnificationError(f"{pattern} and {target} do not unify")
    return result


def _rigid_key(t: Term) -> tuple:
    """What ``match`` compares first of a pattern with a rigid head and a target ``t``: the
    name of a variable or constant; of an application, its head's and its number of arguments;
    else the node's class. A target whose key differs from the pattern's does not match."""
    tt = type(t)
    if tt is Var or tt is Const:
        return tt, t.name
    if tt is App:
        n = 0
        while type(t) is App:
            t, n = t.fn, n + 1
        head = type(t)
        return App, n, head, (t.name if head is Var or head is Const else None)
    return (tt,)


@lru_cache(maxsize=4096)
def _function_candidates(h: Term) -> tuple[tuple[Term, tuple], ...]:
    """The distinct (up to α) subterms of the normal term ``h`` that mention no variable bound
    inside ``h``, largest first (ties: in the pre-order of first occurrence), each with its
    ``_rigid_key``: ``solve_function``'s candidates, a function of ``h`` alone, remembered for
    the last 4096 ``h`` (by structural equality: exact)."""
    h_free = free_names(h)
    distinct = sorted({alpha_key(s): s for s in subterms(h)}.values(), key=lambda s: -size(s))
    return tuple((s, _rigid_key(s)) for s in distinct if not (free_names(s) - h_free))


def solve_function(h: Term, g: Term, limit: int | None = None) -> list[Term]:
    """Inverse-λ for an unknown function: every ``F`` found with ``F(G) ≡β H``.

    For each subterm of ``H`` that is an instance of ``G`` (``G`` itself, or ``G``'s body with its
    λ-variables instantiated), ``F = \\v.H[that instance := v(…)]`` abstracts all occurrences.
    Results are distinct up to α, most specific (largest instance) first, and all checked.
    ``limit``: stop after that many (exactly the first ``limit`` of the full list)."""
    if limit is not None and (type(limit) is not int or limit < 0):
        raise ValueError(f"solve_function: limit must be a non-negative int or None, not {limit!r}")
    h, g = normalize(h), normalize(g)
    results: list[Term] = []
    if limit == 0:
        return results
    avoid = names(h) | names(g)
    v = Var(fresh_name("v" if "v" not in avoid else "f", avoid))
    gvars, gbody = [], g
    while type(gbody) is Lam:
        gvars.append(gbody.var)
        gbody = gbody.body
    seen = set()
    head = uncurry(gbody)[0]
    # where G's body has a rigid head, match fails at its first step on a candidate of another key
    gkey = None if type(head) is Var and head in gvars else _rigid_key(gbody)
    for s, skey in _function_candidates(h):
        if gvars:
            if gkey is not None and skey != gkey:
                continue
            try:
                sigma = match(gbody, s, gvars)
            except UnificationError:
                sigma = None
            if sigma is None:
                continue
            replacement: Term = v
            for gv in gvars:
                replacement = App(replacement, sigma.get(gv, gv))
        else:
            if not alpha_equivalent(s, g):
                continue
            replacement = v
        hole = Var(fresh_name("hole", avoid | {v.name}))
        body = substitute_many(abstract_occurrences(h, s, hole), {hole: replacement})
        f = Lam(v, body)
        key = alpha_key(f)
        if key in seen:
            continue
        if alpha_equivalent(normalize(App(f, g)), h):
            seen.add(key)
            results.append(f)
            if limit is not None and len(results) >= limit:
                break
    return results


def solve_argument(h: Term, f: Term) -> Term | None:
    """Inverse-λ for an unknown argument: ``G`` with ``F(G) ≡β H``, or ``None``. Unique inside
    the pattern fragment; where ``F`` applies its argument to closed terms, the solution
    abstracting all their occurrences is returned."""
    avoid = names(h) | names(f)
    m = Var(fresh_name("M", avoid))
    sol = match(App(f, m), h, [m], ground_args="abstract")
    if sol is None:
        return None
    g = sol.get(m)
    if g is None:  # F ignores its argument: any G works; give none
        return None
    return g if alpha_equivalent(normalize(App(f, g)), normalize(h)) else None
