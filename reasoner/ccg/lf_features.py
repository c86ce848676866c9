"""Features of a logical form itself (not of the words that built it), as in ZC07 and UBL:
which kinds of arguments each predicate takes.

An argument is labelled by what it is: a constant by its type (``texas:s`` → ``s``), a variable
by the unary predicates the conjunction that binds it applies to it (``λx. state(x) ∧ …`` →
``state``), an application by its head (``argmax``, ``the``), an abstraction by what it ranges
over (``λstate``) or else by its body's head (``λpopulation``), a function constant as its
η-expansion would be (``population:<lo,i>`` → ``λpopulation``). For every predicate application
``p(a₀, …)`` the features are ``("arg", p, i, label)`` per argument and, for a binary
predicate, ``("rel", p, label₀, label₁)``; a conjunction adds ``("conj", q, r)`` for each pair
of unary predicates it applies to one variable and ``("bare", c)`` for a constant conjunct
(``true``), and a negation ``("not", head)``. So "states
that the mississippi runs through" can learn that ``loc(state, s)`` (a state inside a state) is
rare and ``loc(r, state)`` common, which the lexical weights alone cannot tell apart.
"""
from __future__ import annotations

from collections import Counter

from ..logic import And, App, Const, FunctionType, Lam, Not, Or, Term, Var, conjuncts, uncurry
from ..spf.types import decode_constant

__all__ = ["lf_features", "lf_score"]


def _name(c: Const) -> str:
    d = decode_constant(c.name)
    return c.name if d is None else d[0]


def _unary_on(body: Term, var: Var) -> tuple[str, ...]:
    """Names of the unary predicates ``body``'s top-level conjunction applies to ``var``."""
    out = []
    for c in conjuncts(body):
        f, args = uncurry(c)
        if type(f) is Const and len(args) == 1 and type(args[0]) is Var and args[0].name == var.name:
            out.append(_name(f))
    return tuple(sorted(set(out)))


def _labels(t: Term, env: dict) -> tuple[str, ...]:
    tt = type(t)
    if tt is Const:   # an entity by its type; a function as its η-expansion would be
        d = decode_constant(t.name)
        if d is None:
            return (t.name,)
        return ("λ" + d[0],) if isinstance(d[1], FunctionType) else (str(d[1]),)
    if tt is Var:
        return env.get(t.name, ("e",))
    if tt is App:
        f, _ = uncurry(t)
        return (_name(f) if type(f) is Const else "app",)
    if tt is Lam:   # by what it ranges over, else by the head of its body
        unary = _unary_on(t.body, t.var)
        if unary:
            return tuple("λ" + u for u in unary)
        f, _ = uncurry(t.body)
        return ("λ" + (_name(f) if type(f) is Const else type(t.body).__name__),)
    return (tt.__name__,)


def lf_features(term: Term) -> Counter:
    """The logical-form features of ``term`` (see the module docstring), with counts."""
    out: Counter = Counter()
    stack = [(term, {})]
    while stack:
        t, env = stack.pop()
        tt = type(t)
        if tt is Lam:
            unary = _unary_on(t.body, t.var)
            for i, a in enumerate(unary):
                for b in unary[i + 1:]:
                    out[("conj", a, b)] += 1
            for c in conjuncts(t.body):
                if type(c) is Const:
                    out[("bare", _name(c))] += 1
            env2 = dict(env)
            env2[t.var.name] = unary or ("e",)
            stack.append((t.body, env2))
        elif tt is App:
            f, args = uncurry(t)
            if type(f) is Const:
                p = _name(f)
                labels = [_labels(a, env) for a in args]
                if len(args) == 1 and type(args[0]) is Var and p in labels[0]:
                    labels = []   # the unary predicate that labels its own variable
                for i, ls in enumerate(labels):
                    for lab in ls:
                        out[("arg", p, i, lab)] += 1
                if len(args) == 2:
                    for a in labels[0]:
                        for b in labels[1]:
                            out[("rel", p, a, b)] += 1
            else:
                stack.append((f, env))
            for a in args:
                stack.append((a, env))
        elif tt is And or tt is Or:
            stack.append((t.left, env))
            stack.append((t.right, env))
        elif tt is Not:
            for lab in _labels(t.body, env):
                out[("not", lab)] += 1
            stack.append((t.body, env))
    return out


def lf_score(term: Term, weights: dict) -> float:
    """Σ weight × count over ``term``'s logical-form features (missing weights are 0)."""
    w = weights.get
    return sum(w(f, 0.0) * k for f, k in lf_features(term).items())
