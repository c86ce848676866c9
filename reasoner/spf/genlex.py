"""GENLEX for GeoQuery: candidate lexical entries for one training pair (sentence, meaning).

* ``template_genlex`` — Zettlemoyer & Collins (2005) style: the target's typed constants
  trigger category/meaning templates; every span of up to ``max_words`` tokens is paired with
  every triggered (category, meaning).
* ``inverse_genlex`` — inverse-λ (as NL2KR): the known items of a chart over the current
  lexicon (seed + NP list + learnt) are split off the target meaning: when the target of a
  span is H and a neighbouring known item has meaning G, the rest of the span gets
  F with F(G) = H (``solve_function``) or G' with F(G') = H (``solve_argument``), for
  application and composition, recursively down to spans of ``max_words`` tokens.
"""
from __future__ import annotations

from ..ccg import semantics as sem
from ..ccg.category import Functor, parse_category
from ..errors import MirrorError
from ..logic import And, App, Const, Lam, Term, Var, constant_counts, free_variables
from ..logic.types import FunctionType
from ..logic.unify import solve_argument, solve_function
from .parser import Entry, Item, Lexicon, parse
from .types import constant_type

__all__ = ["template_genlex", "inverse_genlex", "target_constants", "is_identity"]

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


def _templates(term: Term):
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


def template_genlex(tokens, target: Term, max_words: int = 3) -> list[Entry]:
    """ZC05 GENLEX: every span of ≤ ``max_words`` tokens × every triggered template."""
    tokens = tuple(tokens)
    temps = _templates(target)
    out = []
    for i in range(len(tokens)):
        for j in range(i + 1, min(len(tokens), i + max_words) + 1):
            for cat, m in temps:
                out.append(Entry(tokens[i:j], cat, m, "template"))
    return out


# -- inverse-λ ---------------------------------------------------------------------------------

def _known(lexicon: Lexicon, tokens, target, weights, beam, typed=None, unary=()) -> dict:
    """Items over every span from a target-constrained chart of the current lexicon."""
    chart: dict = {}
    parse(lexicon, tokens, weights, beam=beam, skip=False, target=target, chart_out=chart,
          typed=typed, unary=unary)
    return {span: items[:8] for span, items in chart.items() if items}


def _split(h: Term, cat, known: Item, known_left: bool):
    """Categories and meanings for the unknown side, given the known neighbour."""
    out = []
    kc, g = known.cat, known.sem
    slash = "\\" if known_left else "/"
    # unknown side is the function, known side its argument: F(G) = H
    for fn in solve_function(h, g)[:2]:
        out.append((Functor(cat, slash, kc), fn))
    # known side is the function X/Y (or X\Y) whose result is cat: F(G') = H
    if kc.is_functor and kc.result == cat and kc.slash == ("/" if known_left else "\\"):
        arg = solve_argument(h, g)
        if arg is not None:
            out.append((kc.arg, arg))
    return out


def is_identity(t: Term) -> bool:
    """Is ``t`` the identity ``λx.x``?"""
    return type(t) is Lam and t.body == t.var


def inverse_genlex(lexicon: Lexicon, tokens, target: Term, weights: dict, *, max_words: int = 3,
                   beam: int = 20, depth: int = 3, roots=("S",),
                   max_nodes: int = 400, typed=None, unary=()) -> list[Entry]:
    """Inverse-λ GENLEX: entries for unknown spans found by splitting known items off the
    target, recursively (``depth`` splits), keeping spans of ≤ ``max_words`` tokens; at most
    ``max_nodes`` (span, category, meaning) goals are expanded (a bound on the search).
    ``typed``, ``unary``: for the known items' chart (see ``parse``)."""
    tokens = tuple(tokens)
    known = _known(lexicon, tokens, target, weights, beam, typed, unary)
    out: dict[Entry, None] = {}
    seen = set()

    def go(i, j, cat, h, d):
        key = (i, j, cat, sem.key(h))
        if key in seen or len(seen) >= max_nodes:
            return
        seen.add(key)
        if j - i <= max_words:
            out[Entry(tokens[i:j], cat, h, "inverse")] = None
        if d == 0:
            return
        for k in range(i + 1, j):
            for (ki, kj), unk in (((i, k), (k, j)), ((k, j), (i, k))):
                items = known.get((ki, kj), ())
                for it in items[:3]:
                    try:
                        splits = _split(h, cat, it, known_left=(ki == i))
                    except (MirrorError, RecursionError, ValueError):
                        continue
                    # passing through an identity (the, of, is) costs no depth
                    cost = 0 if is_identity(it.sem) else 1
                    for c2, m2 in splits:
                        if free_variables(m2):
                            continue
                        go(unk[0], unk[1], c2, m2, d - cost)

    for r in roots:
        go(0, len(tokens), parse_category(r), target, depth)
    return list(out)
