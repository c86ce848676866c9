"""GeoQuery's GENLEX templates (Zettlemoyer & Collins 2005): the typed constants of a target
meaning trigger (category, meaning) templates, which ``reasoner.ccg.genlex.template_genlex``
pairs with every short span of the sentence.
"""
from __future__ import annotations

from ..ccg.category import parse_category
from ..logic import And, App, Const, Lam, Term, Var, constant_counts
from ..logic.types import FunctionType
from .types import constant_type

__all__ = ["templates", "target_constants"]

_C = {s: parse_category(s) for s in (
    "NP", "N", "S", "PP", "N/N", "NP/NP", "NP/N", "S\\NP", "(S\\NP)/NP", "PP/NP", "(N\\N)/NP",
    "S/NP", "N\\N", "S/N", "(S\\NP)/N", "PP/N", "(N\\N)/N")}
_HIGHER = {"argmax", "argmin", "count", "sum", "exists", "the", "forall", "equals"}


def target_constants(term: Term) -> list[tuple[str, str, object]]:
    """(encoded name, SPF name, type) of the typed constants of ``term``, sorted."""
    out = []
    for name in sorted(constant_counts(term)):
        ty = constant_type(name)
        if ty is not None:
            out.append((name, name.rsplit("@", 1)[0], ty))
    return out


def _arity(ty) -> list:
    args = []
    while isinstance(ty, FunctionType):
        args.append(ty.arg)
        ty = ty.res
    return args + [ty]


def templates(term: Term) -> list:
    """(category, meaning) pairs triggered by the constants of ``term``."""
    x, y, f = Var("u1"), Var("u2"), Var("g1")
    consts = target_constants(term)
    entities = [Const(n) for n, _, ty in consts if not isinstance(ty, FunctionType)]
    out = []
    for n, spf, ty in consts:
        c = Const(n)
        shape = _arity(ty)
        base = spf.split("?", 1)[0]
        if not isinstance(ty, FunctionType):
            out.append((_C["NP"], c))
            continue
        if base == "count":                                               # count:<<e,t>,i>
            out += [(_C["NP/N"], c),
                     (parse_category("S/(S\\NP)/N"),
                      Lam(f, Lam(y, App(c, Lam(x, And(App(f, x), App(y, x)))))))]
            continue
        if base in _HIGHER or any(isinstance(a, FunctionType) for a in shape[:-1]):
            continue
        res = shape[-1]
        if len(shape) == 2 and getattr(res, "name", "") == "t":          # p:<X,t>
            out += [(_C["N"], c), (_C["S\\NP"], c),
                    (_C["N/N"], Lam(f, Lam(x, And(App(f, x), App(c, x)))))]
        elif len(shape) == 2:                                             # f:<X,Y>
            out.append((_C["NP/NP"], c))
            for head in ("argmax", "argmin"):
                body = _app(head, f, c, term)
                if body is not None:
                    out.append((_C["NP/N"], Lam(f, body)))
        elif len(shape) == 3 and getattr(res, "name", "") == "t":        # p:<X,<Y,t>>
            pyx, pxy = App(App(c, y), x), App(App(c, x), y)
            out += [(_C["(S\\NP)/NP"], Lam(x, Lam(y, pyx))), (_C["(S\\NP)/NP"], Lam(x, Lam(y, pxy))),
                    (_C["PP/NP"], Lam(x, Lam(y, pyx))), (_C["PP/NP"], Lam(x, Lam(y, pxy))),
                    (_C["(N\\N)/NP"], Lam(x, Lam(f, Lam(y, And(App(f, y), pyx)))))]
            for e in entities:
                out += [(_C["N/N"], Lam(f, Lam(x, And(App(f, x), App(App(c, x), e))))),
                        (_C["N"], Lam(x, App(App(c, x), e)))]
            ex = _const(term, "exists")
            if ex is not None:   # "states that border states …": the relation over a set
                g = Var("g2")
                for rel in (App(App(c, x), y), App(App(c, y), x)):
                    some = App(ex, Lam(y, And(App(f, y), rel)))
                    out += [(_C["(S\\NP)/N"], Lam(f, Lam(x, some))),
                            (_C["PP/N"], Lam(f, Lam(x, some))),
                            (_C["(N\\N)/N"], Lam(f, Lam(g, Lam(x, And(App(g, x), some)))))]
    return [(cat, m) for cat, m in out if m is not None]


def _const(term: Term, head: str):
    """The typed constant named ``head`` in ``term`` (None when it has none)."""
    for name in constant_counts(term):
        if name.rsplit("@", 1)[0] == head:
            return Const(name)
    return None


def _app(head: str, g: Term, c: Term, term: Term):
    h = _const(term, head)
    return None if h is None else App(App(h, g), c)
