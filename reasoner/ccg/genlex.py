"""Lexical induction (GENLEX) by inverse-λ (SPEC §4, "Learning").

For one example (tokens, meaning H) the tokens without an entry get a placeholder meaning, an
unknown ``U0``, ``U1`` … for each category the seed allows unknown tokens (its template-less
generators, e.g. ``generator /[a-z_]+/ := (AP\\NP)/NP``). The chart then gives derivations whose
meanings contain those unknowns; each derivation is solved top-down: the root must mean H;
at a forward or backward application whose argument is known, the function is found by
``inverse_left``; when the function is known, the argument by ``inverse_right``; when neither
is known (two unknown tokens), the meaning is *split*: each closed term in an argument position of
H (outermost first, at most :data:`MAX_SPLITS`) is tried as the argument. Unary rules without semantics pass the
meaning through. Derivations using composition or type raising are not inverted (their
application-only twins are). Every solution is checked by substituting it into the root's
meaning and β-normalising: it must give H up to α.

Bounds: at most ``max_unknown`` (2) unknown tokens, :data:`MAX_DERIVATIONS` derivations per
root, :data:`MAX_SPLITS` splits per node, ``inverse.MAX_CANDIDATES`` per inverse problem and
:data:`MAX_PROPOSALS` entries per example.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

from .. import logic
from ..errors import CCGParseError, LexiconError, MirrorError
from ..logic import Term, Var
from . import semantics as sem
from .chart import build_chart
from .inverse import canonical, inverse_left, inverse_right
from .lexicon import LexicalEntry, Lexicon
from .pccg import derivations

__all__ = ["GenlexResult", "genlex", "split_seed", "unknown_tokens",
           "MAX_DERIVATIONS", "MAX_SPLITS", "MAX_PROPOSALS"]

MAX_DERIVATIONS = 64
MAX_SPLITS = 6
MAX_PROPOSALS = 12
_INVERTIBLE = {">", "<"}


@dataclass(frozen=True)
class GenlexResult:
    """The entries proposed for one example (sorted), or ``reason`` why there are none."""
    entries: tuple[LexicalEntry, ...]
    reason: str | None = None



def split_seed(seed: Lexicon) -> tuple[Lexicon, tuple]:
    """The seed without its template-less generators, and their (regex, category) pairs:
    the categories an unknown token may take."""
    syntax = tuple(g for g in seed.generators if g.template is None)
    base = replace(seed, generators=tuple(g for g in seed.generators if g.template is not None))
    return base, syntax


def unknown_tokens(base: Lexicon, tokens) -> list[str]:
    """Distinct tokens (in order) with neither an entry nor a templated generator."""
    out: list[str] = []
    for t in tokens:
        if t in out:
            continue
        try:
            base.lookup(t)
        except CCGParseError:
            out.append(t)
    return out


def genlex(seed: Lexicon, tokens, meaning, *, max_unknown: int = 2,
           syntax: tuple | None = None) -> GenlexResult:
    """Propose entries for the unknown tokens of ``tokens`` so that the sequence can mean
    ``meaning`` (see the module docstring). ``seed`` may still hold its template-less
    generators; ``syntax`` overrides them."""
    if syntax is None:
        base, syntax = split_seed(seed)
    else:
        base = seed
    tokens = tuple(tokens)
    target = sem.normalize(logic.parse(meaning) if isinstance(meaning, str) else meaning)
    unknown = unknown_tokens(base, tokens)
    if not unknown:
        return GenlexResult((), "no unknown token: every token already has entries")
    if len(unknown) > max_unknown:
        return GenlexResult((), f"{len(unknown)} unknown tokens ({', '.join(unknown)}); "
                                f"GENLEX splits at most {max_unknown}")
    options = []
    for tok in unknown:
        cats = [g.category for g in syntax if g.regex.fullmatch(tok)]
        if not cats:
            return GenlexResult((), f"no category for the unknown token {tok!r} "
                                    f"(no template-less generator matches it)")
        options.append(sorted(set(cats), key=str))
    found: dict = {}
    for cats in itertools.product(*options):
        metas = {}
        placeholders = []
        for n, (tok, cat) in enumerate(zip(unknown, cats)):
            v = Var(f"U{n}")
            metas[v.name] = (tok, cat)
            placeholders.append(LexicalEntry(tok, cat, v))
        try:
            lex = base.with_entries(*placeholders)
            chart = build_chart(lex, tokens)
        except MirrorError:
            continue
        for root in chart.roots():
            for d in derivations(chart, root, limit=MAX_DERIVATIONS):
                if not _invertible(d):
                    continue
                for sol in _solve(d, target, metas, lex):
                    if set(sol) != set(metas) or not _check(root.sem, sol, target):
                        continue
                    for name, term in sol.items():
                        tok, cat = metas[name]
                        e = _entry(base, tok, cat, canonical(term))
                        if e is not None:
                            found.setdefault((e.word, str(e.category), str(e.semantics)), e)
                    if len(found) >= MAX_PROPOSALS:
                        break
    if not found:
        return GenlexResult((), "inverse-λ found no meaning for "
                                + ", ".join(repr(t) for t in unknown) + " that derives the annotation")
    kept = list(found.values())[:MAX_PROPOSALS]          # discovery order: most general first
    return GenlexResult(tuple(sorted(kept, key=lambda e: (e.word, str(e.category), str(e.semantics)))))


def _invertible(d) -> bool:
    if d.rule == "lex":
        return True
    if len(d.children) == 2 and d.rule not in _INVERTIBLE:
        return False
    if len(d.children) == 1 and d.rule.endswith("T"):
        return False
    return all(_invertible(c) for c in d.children)


def _metas_in(term, metas) -> bool:
    return term is not None and bool(logic.free_names(term) & set(metas))


def _solve(d, m: Term, metas: dict, lex: Lexicon) -> list[dict]:
    """Assignments of the unknowns under ``d`` making it mean ``m``."""
    if d.rule == "lex":
        if type(d.semantics) is Var and d.semantics.name in metas:
            return [{d.semantics.name: m}]
        return [{}] if logic.alpha_equivalent(sem.normalize(d.semantics), m) else []
    if len(d.children) == 1:
        rule = next((u for u in lex.unary if u.name == d.rule), None)
        if rule is None:
            return []
        if rule.semantics is None:
            return _solve(d.children[0], m, metas, lex)
        return [s for g in inverse_right(m, rule.semantics) for s in _solve(d.children[0], g, metas, lex)]
    fn, arg = d.children if d.rule == ">" else (d.children[1], d.children[0])
    out: list[dict] = []
    if not _metas_in(arg.semantics, metas):
        for f in inverse_left(m, arg.semantics):
            out.extend(_solve(fn, f, metas, lex))
    elif not _metas_in(fn.semantics, metas):
        for g in inverse_right(m, fn.semantics):
            out.extend(_solve(arg, g, metas, lex))
    else:
        for g in _splits(m):
            for f in inverse_left(m, g):
                for a in _solve(arg, g, metas, lex):
                    for b in _solve(fn, f, metas, lex):
                        merged = _merge(a, b)
                        if merged is not None:
                            out.append(merged)
    return out


def _splits(m: Term) -> list[Term]:
    """Closed terms in argument positions of ``m``, outermost first (bounded)."""
    from collections import deque
    seen: list[Term] = []
    queue = deque([m])
    while queue:
        t = queue.popleft()
        if type(t) is logic.App:
            head, args = logic.uncurry(t)
            for a in args:
                if not logic.free_names(a) and a not in seen:
                    seen.append(a)
            queue.extend(args)
        else:
            queue.extend(t.children())
    return seen[:MAX_SPLITS]


def _merge(a: dict, b: dict) -> dict | None:
    out = dict(a)
    for k, v in b.items():
        if k in out and not logic.alpha_equivalent(out[k], v):
            return None
        out[k] = v
    return out


def _check(root_sem: Term, sol: dict, target: Term) -> bool:
    got = sem.normalize(logic.substitute_many(root_sem, {Var(k): v for k, v in sol.items()}))
    return logic.alpha_equivalent(got, target)


def _entry(base: Lexicon, tok: str, cat, term: Term) -> LexicalEntry | None:
    """A type-checked entry, or None when the meaning does not fit the category."""
    try:
        lex = base.with_entries(LexicalEntry(tok, cat, sem.normalize(term)))
    except (LexiconError, MirrorError):
        return None
    return lex.entries[-1]
