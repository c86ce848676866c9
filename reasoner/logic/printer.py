"""Canonical printing (ASCII, NLTK-compatible, and Unicode) without recursion.

Parentheses are the fewest that make the text parse back (with NLTK's precedence) to the same
term, plus a few for readability: a λ or quantifier left of a connective is parenthesised, and
so is every compound operand of ``=`` and every compound λ/quantifier body. A left operand
whose text would end in an open binder (``-\\x.f(x)``, ``a & \\x.f(x)``) is parenthesised too,
so the text reads back the same with wide binder scope (``parse(..., scope="wide")``).

Printing is bounded: a term whose tree (every occurrence of a shared subterm counted) has more
than ``MAX_PRINT_SIZE`` nodes raises ``ResourceLimitError`` before any text is made — the size
is cached in each node, so the check is O(1) even for a term of 30 shared nodes standing for
2³⁰ leaves. Within the bound, time and memory are linear in the printed text.
"""
from __future__ import annotations

from ..errors import ResourceLimitError
from .normal import DEFAULT_MAX_SIZE
from .terms import App, All, And, Const, Eq, Exists, Iff, Imp, Lam, Not, Or, Term, Var

__all__ = ["to_ascii", "to_unicode", "ASCII", "UNICODE", "MAX_PRINT_SIZE"]

#: The largest term (in tree nodes) that prints: the normaliser's default size bound, so every
#: normal form it returns prints. A larger term raises ``ResourceLimitError``.
MAX_PRINT_SIZE = DEFAULT_MAX_SIZE

ASCII = {"lam": "\\", "all": "all ", "exists": "exists ", "not": "-", And: " & ", Or: " | ",
         Imp: " -> ", Iff: " <-> ", "eq": " = ", "neq": " != "}
UNICODE = {"lam": "λ", "all": "∀", "exists": "∃", "not": "¬", And: " ∧ ", Or: " ∨ ",
           Imp: " → ", Iff: " ↔ ", "eq": " = ", "neq": " ≠ "}

PREC = {And: 6, Or: 7, Imp: 8, Iff: 9}

# kinds of printed terms
ATOM, APPLVL, PREFIX, EQKIND, BIN = range(5)
# contexts
TOP, BODY, ARG, EQOP, LEFT, RIGHT = range(6)


def _kind(t: Term) -> int:
    tt = type(t)
    if tt is Var or tt is Const:
        return ATOM
    if tt is App:
        head = t.fn
        while type(head) is App:
            head = head.fn
        return ATOM if type(head) in (Var, Const) else APPLVL
    if tt is Not:
        return EQKIND if type(t.body) is Eq else PREFIX
    if tt is Lam or tt is All or tt is Exists:
        return PREFIX
    if tt is Eq:
        return EQKIND
    return BIN


def _ends_open(t: Term) -> bool:
    """Whether ``t``'s text ends in a binder whose body is not closed by a parenthesis."""
    while True:
        tt = type(t)
        if tt is Lam or tt is All or tt is Exists:
            return True
        if tt is Not and type(t.body) is not Eq:
            t = t.body
        elif tt in PREC:
            right = t.right
            if type(right) in PREC and PREC[type(right)] >= PREC[tt]:
                return False  # printed in parentheses
            t = right
        else:
            return False


def _needs_parens(t: Term, ctx: int, prec: int) -> bool:
    if ctx == TOP:
        return False
    k = _kind(t)
    if ctx == BODY:
        return k not in (ATOM, PREFIX)
    if ctx == ARG:
        return k not in (ATOM, APPLVL, PREFIX)
    if ctx == EQOP:
        return k not in (ATOM, APPLVL)
    if ctx == LEFT:
        if k == BIN and PREC[type(t)] > prec:
            return True
        return _ends_open(t)
    # RIGHT
    if k == BIN:
        return PREC[type(t)] >= prec
    return False


def _render(term: Term, sym: dict, limit: int | None = None) -> str:
    if limit is None and term._size > MAX_PRINT_SIZE:
        raise ResourceLimitError(
            f"term too large to print: {term._size} nodes (counting every occurrence of a shared "
            f"subterm), over the limit of {MAX_PRINT_SIZE:,}")
    out: list[str] = []
    emit = out.append
    stack: list = [(term, TOP, 0)]
    pop, push = stack.pop, stack.append
    binder_word = {Lam: sym["lam"], All: sym["all"], Exists: sym["exists"]}
    while stack:
        if limit is not None and len(out) > limit:   # each piece is at least one character
            break
        item = pop()
        if type(item) is str:
            emit(item)
            continue
        t, ctx, prec = item
        if _needs_parens(t, ctx, prec):
            push(")")
            push((t, TOP, 0))
            emit("(")
            continue
        tt = type(t)
        if tt is Var or tt is Const:
            emit(t.name)
        elif tt is App:
            args = []
            head = t
            while type(head) is App:
                args.append(head.arg)
                head = head.fn
            push(")")
            for i, arg in enumerate(args):  # args are reversed: the last is pushed first
                push((arg, ARG, 0))
                if i != len(args) - 1:
                    push(",")
            if type(head) is Var or type(head) is Const:
                emit(head.name)
                emit("(")
            else:
                push("(")
                push(")")
                push((head, TOP, 0))
                emit("(")
        elif tt is Lam or tt is All or tt is Exists:
            names = [t.var.name]
            body = t.body
            while type(body) is tt:
                names.append(body.var.name)
                body = body.body
            emit(binder_word[tt])
            emit(" ".join(names))
            emit(".")
            push((body, BODY, 0))
        elif tt is Not:
            if type(t.body) is Eq:
                eq = t.body
                push((eq.right, EQOP, 0))
                push(sym["neq"])
                push((eq.left, EQOP, 0))
            else:
                emit(sym["not"])
                push((t.body, BODY, 0))
        elif tt is Eq:
            push((t.right, EQOP, 0))
            push(sym["eq"])
            push((t.left, EQOP, 0))
        else:
            p = PREC[tt]
            push((t.right, RIGHT, p))
            push(sym[tt])
            push((t.left, LEFT, p))
    return "".join(out)


def _bounded(term: Term, sym: dict, limit: int | None) -> str:
    if limit is None:
        return _render(term, sym)
    return _render(term, sym, limit)[:limit + 1]


def to_ascii(term: Term, limit: int | None = None) -> str:
    """Canonical ASCII text (NLTK notation) that parses back to ``term``. With ``limit``, an
    excerpt: the text's first ``limit + 1`` characters at most, made in time linear in ``limit``
    whatever the term's size (no size bound applies; longer than ``limit``: the text goes on)."""
    return _bounded(term, ASCII, limit)


def to_unicode(term: Term, limit: int | None = None) -> str:
    """Unicode text (``λx.``, ``∧``, ``∨``, ``¬``, ``→``, ``↔``, ``∀x.``, ``∃x.``); ``limit`` as
    for :func:`to_ascii`."""
    return _bounded(term, UNICODE, limit)
