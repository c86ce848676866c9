"""SPF logical forms ↔ the project's λ-calculus, and comparison up to α and conjunct order.

``and:<t*,t>`` / ``or:<t*,t>`` (variadic) become right-nested ``And`` / ``Or``; ``not:<t,t>``
becomes ``Not``; ``(lambda $0:e body)`` a ``Lam`` over ``x0``; every other constant a ``Const``
whose name carries its type (:func:`reasoner.spf.types.encode_constant`); ``argmax``,
``count``, ``exists``, ... stay constants applied to λ-terms, as in SPF. The λ-variable type
annotations are checked against the hierarchy but not kept (types are inferred).
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, UnexpectedInput

from ..errors import LogicTypeError, ParseError
from ..logic import (And, App, Const, Lam, Not, Or, Term, Var, conjuncts, disjuncts, infer_types,
                     uncurry)
from ..logic.ops import alpha_key, eta_reduce
from .types import (STAR, TypeHierarchy, constant_type, decode_constant, encode_constant,
                    parse_spf_type, spf_type_text)

__all__ = ["read_logical_form", "write_logical_form", "canonical", "lf_key", "same_meaning",
           "signature_of", "check_types", "rename_bound"]

_HERE = Path(__file__).parent
_CONNECTIVES = {"and": And, "or": Or}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark((_HERE / "spf.lark").read_text(encoding="utf-8"), parser="lalr",
                propagate_positions=True)


def read_logical_form(text: str, hierarchy: TypeHierarchy | None = None, *,
                      source: str = "<text>", line: int = 1) -> Term:
    """Parse one SPF logical form. Raises ``ParseError`` (with ``source``/``line``) for
    unbalanced parentheses, untyped constants, unbound variables and unknown types."""
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        col = getattr(exc, "column", 1)
        depth = text.count("(") - text.count(")")
        why = (f"unbalanced parentheses ({abs(depth)} {'unclosed' if depth > 0 else 'extra'})"
               if depth else "malformed logical form")
        raise ParseError(f"{why} at column {col}", source=source, line=line, column=col,
                         text=text) from None
    return _convert(tree, {}, hierarchy, source, line, text)


def _err(msg, source, line, text, col=1):
    return ParseError(msg, source=source, line=line, column=col, text=text)


def _convert(node, scope: dict, h, source, line, text) -> Term:
    if isinstance(node, Token):
        raise AssertionError(node)
    kind = node.data
    if kind == "const":
        tok = node.children[0]
        name, ty = str(tok).split(":", 1)
        typ = parse_spf_type(ty, h, source=source, line=line)
        return Const(encode_constant(name, typ))
    if kind == "var":
        tok = node.children[0]
        if str(tok) not in scope:
            raise _err(f"unbound variable {tok}", source, line, text, tok.column)
        return scope[str(tok)]
    if kind == "untyped":
        tok = node.children[0]
        raise _err(f"untyped constant {str(tok)!r} (SPF constants are written name:type)",
                   source, line, text, tok.column)
    if kind == "lam":
        tvar, body = node.children
        vname, vtype = str(tvar).split(":", 1)
        parse_spf_type(vtype, h, source=source, line=line)
        var = Var("x" + vname[1:])
        inner = dict(scope)
        inner[vname] = var
        return Lam(var, _convert(body, inner, h, source, line, text))
    # application
    head, *args = node.children
    if head.data == "const":
        name, ty = str(head.children[0]).split(":", 1)
        conn = _CONNECTIVES.get(name)
        if conn is not None and ty.replace(" ", "") == "<t*,t>":
            parts = [_convert(a, scope, h, source, line, text) for a in args]
            if len(parts) < 2:
                raise _err(f"{name} needs at least two arguments", source, line, text)
            out = parts[-1]
            for p in reversed(parts[:-1]):
                out = conn(p, out)
            return out
        if name == "not" and ty.replace(" ", "") == "<t,t>":
            if len(args) != 1:
                raise _err("not takes one argument", source, line, text)
            return Not(_convert(args[0], scope, h, source, line, text))
    out = _convert(head, scope, h, source, line, text)
    for a in args:
        out = App(out, _convert(a, scope, h, source, line, text))
    return out


# -- writing -----------------------------------------------------------------------------------

def write_logical_form(term: Term) -> str:
    """The SPF notation of a term read by :func:`read_logical_form` (or built from such)."""
    names: dict[str, str] = {}
    return _write(term, names, [0])


def _write(t: Term, names: dict, counter: list) -> str:
    tt = type(t)
    if tt is Const:
        d = decode_constant(t.name)
        return t.name if d is None else f"{d[0]}:{spf_type_text(d[1])}"
    if tt is Var:
        return names.get(t.name, t.name)
    if tt is Lam:
        v = f"${counter[0]}"
        counter[0] += 1
        inner = dict(names)
        inner[t.var.name] = v
        return f"(lambda {v}:e {_write(t.body, inner, counter)})"
    if tt in (And, Or):
        op = "and" if tt is And else "or"
        parts = [_write(p, names, counter) for p in (conjuncts(t) if tt is And else disjuncts(t))]
        return f"({op}:<t*,t> {' '.join(parts)})"
    if tt is Not:
        return f"(not:<t,t> {_write(t.body, names, counter)})"
    if tt is App:
        head, args = uncurry(t)
        parts = [_write(head, names, counter)] + [_write(a, names, counter) for a in args]
        return "(" + " ".join(parts) + ")"
    return str(t)


# -- comparison --------------------------------------------------------------------------------

def canonical(t: Term) -> Term:
    """``t`` with every and/or nest flattened, its operands sorted (by α-key) and duplicates
    dropped, then re-nested to the right: α-equivalent canonical forms mean the same up to
    the commutativity and associativity of ``and``/``or``."""
    tt = type(t)
    if tt in (And, Or):
        parts = [canonical(p) for p in (conjuncts(t) if tt is And else disjuncts(t))]
        uniq = {}
        for p in parts:
            uniq.setdefault(alpha_key(p), p)
        ordered = [uniq[k] for k in sorted(uniq, key=repr)]
        out = ordered[-1]
        for p in reversed(ordered[:-1]):
            out = tt(p, out)
        return out
    if tt is App:
        return App(canonical(t.fn), canonical(t.arg))
    if tt is Lam:
        return Lam(t.var, canonical(t.body))
    if tt is Not:
        return Not(canonical(t.body))
    return t


def lf_key(t: Term):
    """A hashable key equal for logical forms equal up to α and conjunct order. Bound
    variables are renamed by position before sorting so that names do not affect order;
    η-redexes are reduced first (``size:<lo,i>`` and ``(lambda $1:e (size:<lo,i> $1))`` agree)."""
    return alpha_key(canonical(rename_bound(eta_reduce(t))))


def rename_bound(t: Term) -> Term:
    """``t`` with its bound variables renamed ``v0``, ``v1`` … in pre-order (a canonical
    spelling: α-equivalent terms become equal)."""
    counter = [0]

    def go(x, env):
        tt = type(x)
        if tt is Var:
            return env.get(x.name, x)
        if tt is Lam:
            v = Var(f"v{counter[0]}")
            counter[0] += 1
            e2 = dict(env)
            e2[x.var.name] = v
            return Lam(v, go(x.body, e2))
        if tt is App:
            return App(go(x.fn, env), go(x.arg, env))
        if tt in (And, Or):
            return tt(go(x.left, env), go(x.right, env))
        if tt is Not:
            return Not(go(x.body, env))
        return x
    return go(t, {})


def same_meaning(a: Term, b: Term) -> bool:
    """Exact match as GeoQuery scores it: equal up to α and ``and``/``or`` operand order."""
    return lf_key(a) == lf_key(b)


# -- types -------------------------------------------------------------------------------------

def signature_of(term: Term) -> dict:
    """name → type for every typed constant in ``term``."""
    from ..logic import constants
    return {c.name: constant_type(c.name) for c in constants(term)
            if constant_type(c.name) is not None and STAR not in str(constant_type(c.name))}


def check_types(term: Term, hierarchy: TypeHierarchy):
    """The term's type under its constants' types and the subtype hierarchy; raises
    ``LogicTypeError`` on a clash."""
    return infer_types(term, signature_of(term), subtypes=hierarchy.as_dict()).type


class WellTyped:
    """``WellTyped(hierarchy)(term)``: does ``term`` type-check under the subtype hierarchy?
    Answers are remembered (up to ``size`` terms, then forgotten at once): a chart asks about
    the same meanings over and over."""

    def __init__(self, hierarchy: TypeHierarchy, size: int = 200_000):
        self.hierarchy, self.size, self.memo = hierarchy, size, {}

    def __call__(self, term: Term) -> bool:
        hit = self.memo.get(term)
        if hit is None:
            try:
                check_types(term, self.hierarchy)
                hit = True
            except (LogicTypeError, RecursionError):
                hit = False
            if len(self.memo) >= self.size:
                self.memo.clear()
            self.memo[term] = hit
        return hit

    def __getstate__(self):      # a pickled model does not carry the memo
        return {"hierarchy": self.hierarchy, "size": self.size, "memo": {}}


__all__ += ["LogicTypeError", "WellTyped"]
