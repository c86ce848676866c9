"""The structural walk the ASP compiler uses: conjuncts, implications, literals, binder prefixes."""
from __future__ import annotations

from typing import Iterator

from ..errors import ReasoningError
from .terms import All, And, App, Const, Eq, Imp, Lam, Not, Quantifier, Term, Var

__all__ = ["conjuncts", "disjuncts", "split_implication", "literals", "strip_lambdas",
           "strip_quantifiers", "is_atom"]


def _flatten(term: Term, cls) -> list[Term]:
    out: list[Term] = []
    stack = [term]
    while stack:
        t = stack.pop()
        if type(t) is cls:
            stack.append(t.right)
            stack.append(t.left)
        else:
            out.append(t)
    return out


def conjuncts(term: Term) -> list[Term]:
    """The conjuncts of ``term``, flattening nested ``&`` left to right (a non-conjunction is its
    own single conjunct)."""
    return _flatten(term, And)


def disjuncts(term: Term) -> list[Term]:
    """The disjuncts of ``term``, flattening nested ``|``."""
    from .terms import Or
    return _flatten(term, Or)


def split_implication(term: Term) -> tuple[Term, Term] | None:
    """``(antecedent, consequent)`` of an implication, else ``None``."""
    if type(term) is Imp:
        return term.left, term.right
    return None


def is_atom(term: Term) -> bool:
    """A predication or equality: ``P``, ``divided(x)``, ``on_top(a,b)``, ``a = b``."""
    if type(term) is Eq:
        return True
    head = term
    while type(head) is App:
        head = head.fn
    return type(head) in (Var, Const)


def literals(term: Term) -> Iterator[tuple[bool, Term]]:
    """``(positive, atom)`` for each conjunct of a conjunction of (possibly negated) atoms;
    anything else raises ``ReasoningError`` naming the offending conjunct."""
    for c in conjuncts(term):
        positive = True
        while type(c) is Not:
            positive = not positive
            c = c.body
        if not is_atom(c):
            raise ReasoningError(f"not a literal: {c} (in {term}); expected an atom or a negated atom")
        yield positive, c


def strip_lambdas(term: Term) -> tuple[list[Var], Term]:
    """``\\x y.body`` → ``([x, y], body)``."""
    vs: list[Var] = []
    while type(term) is Lam:
        vs.append(term.var)
        term = term.body
    return vs, term


def strip_quantifiers(term: Term) -> tuple[str | None, list[Var], Term]:
    """``all x y.body`` → ``("all", [x, y], body)``; ``exists`` likewise; otherwise
    ``(None, [], term)``. Only a prefix of one kind is stripped."""
    if not isinstance(term, Quantifier):
        return None, [], term
    cls = type(term)
    vs: list[Var] = []
    while type(term) is cls:
        vs.append(term.var)
        term = term.body
    return ("all" if cls is All else "exists"), vs, term
