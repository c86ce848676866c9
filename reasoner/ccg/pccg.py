"""The log-linear probabilistic CCG (SPEC eq. 6.4–6.5) over a packed chart, in log space.

A derivation T of meaning L scores ``θ·f(L, T, M)``: ``f`` counts the lexical entries used
(and the rules, as ``('rule', name)`` features whose weights default to 0). Inside–outside over
the packed chart gives ``log Z = log Σ_{L,T} exp(θ·f)``, the marginal
``P(L | M) = Σ_T exp(θ·f(L,T,M)) / Z`` and feature expectations; the Viterbi pass gives each
meaning's best derivation. Sums are log-sum-exp, so long chains do not underflow.

The derivations summed over are the chart's: with meanings, the *normal-form* derivations
(Eisner's constraints on composition chains, :mod:`.chart`), so a chain like "big red knife"
counts once, not once per bracketing, and P(L | M), Z, the expectations and
``Parse.derivation_count`` are over those; a syntax-only chart holds every derivation.
Type raising keeps its twin derivations (``a >T`` applied to ``v`` beside ``v`` applied to
``a``): both are counted.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import semantics as sem
from .chart import Chart, Item, cell_order, meaning_key
from .derivation import Derivation

__all__ = ["Parse", "Scores", "Expectations", "score_chart", "parses", "expected_features",
           "derivations", "count_derivations"]

NEG_INF = float("-inf")


def logsumexp(values) -> float:
    values = [v for v in values if v != NEG_INF]
    if not values:
        return NEG_INF
    m = max(values)
    return m + math.log(sum(math.exp(v - m) for v in values))


def _add(a: float, b: float) -> float:
    if a == NEG_INF:
        return b
    if b == NEG_INF:
        return a
    if a < b:
        a, b = b, a
    return a + math.log1p(math.exp(b - a))


@dataclass(frozen=True)
class Parse:
    """One meaning of the input: ``semantics`` (a Term, or None for syntax-only lexicons),
    ``probability`` = P(L | M) summed over its derivations, ``derivation`` its best one."""
    tokens: tuple[str, ...]
    semantics: object
    probability: float
    log_probability: float
    derivation: Derivation
    categories: tuple = ()
    derivation_count: int = 1

    @property
    def category(self):
        return self.derivation.category

    @property
    def generalised(self) -> tuple:
        """The entries of the best derivation that generalisation made for words with no
        entry (each with its ``provenance``), in token order."""
        from .generalize import generalised
        return generalised(self.derivation)

    def to_dict(self, derivation: bool = False) -> dict:
        d = {"semantics": None if self.semantics is None else str(self.semantics),
             "probability": self.probability, "log_probability": self.log_probability,
             "category": str(self.category), "derivations": self.derivation_count}
        gen = self.generalised
        if gen:
            d["generalised"] = [{"word": e.word, "entry": str(e), "weight": e.weight,
                                 "provenance": e.provenance} for e in gen]
        if derivation:
            d["derivation"] = self.derivation.to_dict()
        return d


def topological(chart: Chart) -> list[Item]:
    """All items, children before parents (shorter spans first, unary order within a span;
    an ``ordered`` chart's own item list)."""
    if chart.ordered:
        return chart.items
    order: list = []
    for (i, j) in sorted(chart.cells, key=lambda s: (s[1] - s[0], s[0])):
        order.extend(cell_order(list(chart.cells[(i, j)].values())))
    return order


@dataclass
class Scores:
    """Inside, Viterbi and (on demand) outside scores of every item, by item index."""
    chart: Chart
    order: list
    inside: list
    best: list
    best_back: list
    roots: list
    log_z: float
    outside: list | None = None


def score_chart(chart: Chart, roots: list[Item] | None = None) -> Scores:
    """Inside and Viterbi scores; ``log_z`` sums the given roots (default: all roots)."""
    order = topological(chart)
    n = len(chart.items)
    inside = [NEG_INF] * n
    best = [NEG_INF] * n
    best_back = [None] * n
    for it in order:
        acc = NEG_INF
        top, top_b = NEG_INF, None
        for b in it.backs:
            s = b.score
            v = b.score
            for c in b.children:
                s += inside[c.index]
                v += best[c.index]
            acc = _add(acc, s)
            if v > top:
                top, top_b = v, b
        inside[it.index] = acc
        best[it.index] = top
        best_back[it.index] = top_b
    roots = chart.roots() if roots is None else roots
    log_z = logsumexp(inside[r.index] for r in roots)
    return Scores(chart, order, inside, best, best_back, roots, log_z)


def outside_scores(sc: Scores, roots: list[Item]) -> list:
    """Outside scores with respect to ``roots`` (each root's outside is 0)."""
    out = [NEG_INF] * len(sc.chart.items)
    for r in roots:
        out[r.index] = 0.0
    inside = sc.inside
    for it in reversed(sc.order):
        o = out[it.index]
        if o == NEG_INF:
            continue
        for b in it.backs:
            if not b.children:
                continue
            base = o + b.score
            for c in b.children:
                base += inside[c.index]
            for c in b.children:
                out[c.index] = _add(out[c.index], base - inside[c.index])
    return out


def _viterbi(sc: Scores, item: Item, tokens) -> Derivation:
    b = sc.best_back[item.index]
    if b.rule == "lex":
        return Derivation("lex", item.cat, item.sem, (item.start, item.end), (),
                          " ".join(tokens[item.start:item.end]), b.entry)
    kids = tuple(_viterbi(sc, c, tokens) for c in b.children)
    return Derivation(b.rule, item.cat, item.sem, (item.start, item.end), kids)


def count_derivations(chart: Chart, items: list[Item]) -> int:
    """How many derivations the items have in total (exact, by dynamic programming)."""
    counts = _counts(chart)
    return sum(counts[i.index] for i in items)


def parses(chart: Chart, k: int | None = 10) -> list[Parse]:
    """The ``k`` most probable meanings (all when ``k`` is None), best first; ties broken by
    the printed semantics. Meanings are merged across root categories."""
    sc = score_chart(chart)
    if not sc.roots or sc.log_z == NEG_INF:
        return []
    groups: dict = {}
    exported: dict = {}
    for r in sc.roots:
        s = exported[r.index] = _root_sem(r)
        groups.setdefault(_root_key(r, s, chart), []).append(r)
    results = []
    counts = _counts(chart)
    for items in groups.values():
        lp = logsumexp(sc.inside[i.index] for i in items) - sc.log_z
        best_item = max(items, key=lambda i: (sc.best[i.index], -i.index))
        results.append((lp, best_item, items))
    if len(results) > 1:
        results.sort(key=lambda r: (-r[0], str(r[1].sem)))
    if k is not None:
        results = results[:k]
    out = []
    for lp, item, items in results:
        out.append(Parse(chart.tokens, exported[item.index], math.exp(lp), lp,
                         _viterbi(sc, item, chart.tokens), tuple(sorted({str(i.cat) for i in items})),
                         sum(counts[i.index] for i in items)))
    return out


def _root_sem(item: Item):
    """A root's meaning in canonical form (nested implications exported)."""
    return None if item.sem is None else sem.export_implications(item.sem)


def _root_key(item: Item, exported=None, chart: Chart | None = None):
    """The key of a root's canonical meaning (``exported``: that meaning, when known); an exact
    chart's item key when exporting changed nothing."""
    if exported is None:
        exported = _root_sem(item)
    if exported is item.sem and chart is not None and chart.ordered:
        return meaning_key(item)
    return sem.key(exported)


def _counts(chart: Chart) -> dict:
    counts: dict = {}
    for it in topological(chart):
        total = 0
        for b in it.backs:
            p = 1
            for c in b.children:
                p *= counts[c.index]
            total += p
        counts[it.index] = total
    return counts


@dataclass(frozen=True)
class Expectations:
    """What the learner needs from one example. ``log_z``: log of the sum over all complete
    derivations; ``expected``: feature → E[f | M]. With a target meaning L:
    ``log_z_target`` (log of the sum over derivations of L; ``-inf`` when none) and
    ``expected_target``: feature → E[f | L, M]. The log-likelihood gradient of the example is
    ``expected_target − expected``; ``log_probability`` = log P(L | M)."""
    log_z: float
    expected: dict
    log_z_target: float | None = None
    expected_target: dict | None = None

    @property
    def log_probability(self) -> float | None:
        if self.log_z_target is None:
            return None
        return self.log_z_target - self.log_z

    def gradient(self) -> dict:
        """``E[f | L, M] − E[f | M]`` for every feature seen (needs a target)."""
        if self.expected_target is None:
            raise ValueError("gradient() needs a target meaning")
        keys = set(self.expected) | set(self.expected_target)
        return {f: self.expected_target.get(f, 0.0) - self.expected.get(f, 0.0) for f in keys}


def _expect(sc: Scores, roots: list[Item], log_z: float) -> dict:
    if log_z == NEG_INF:
        return {}
    out = outside_scores(sc, roots)
    inside = sc.inside
    exp: dict = {}
    for it in sc.order:
        o = out[it.index]
        if o == NEG_INF:
            continue
        for b in it.backs:
            if not b.features:
                continue
            s = o + b.score
            for c in b.children:
                s += inside[c.index]
            p = math.exp(s - log_z)
            if p == 0.0:
                continue
            for f, n in b.features:
                exp[f] = exp.get(f, 0.0) + n * p
    return exp


def expected_features(lexicon, tokens, target=None, *, rules=None, chart: Chart | None = None
                      ) -> Expectations:
    """Inside–outside for one example: ``log Z``, feature expectations, and (with a target
    meaning, a Term or text) the same conditioned on that meaning. Features are the
    ``LexicalEntry`` values used and ``('rule', name)``."""
    from .. import logic
    from .chart import build_chart
    if chart is None:
        chart = build_chart(lexicon, tokens, rules=rules)
    sc = score_chart(chart)
    expected = _expect(sc, sc.roots, sc.log_z)
    if target is None:
        return Expectations(sc.log_z, expected)
    if isinstance(target, str):
        target = logic.parse(target)
    tkey = sem.key(sem.normalize(target))
    troots = [r for r in sc.roots if _root_key(r, None, chart) == tkey]
    tz = logsumexp(sc.inside[r.index] for r in troots)
    return Expectations(sc.log_z, expected, tz, _expect(sc, troots, tz))


def derivations(chart: Chart, item: Item, limit: int = 10_000):
    """Every derivation of ``item`` (up to ``limit``), as ``Derivation`` trees."""
    memo: dict = {}
    tokens = chart.tokens

    def of(it: Item) -> list:
        if it.index in memo:
            return memo[it.index]
        res: list = []
        for b in it.backs:
            if b.rule == "lex":
                res.append(Derivation("lex", it.cat, it.sem, (it.start, it.end), (),
                                      " ".join(tokens[it.start:it.end]), b.entry))
                continue
            kid_lists = [of(c) for c in b.children]
            combos: list = [()]
            for kl in kid_lists:
                combos = [c + (k,) for c in combos for k in kl][:limit]
            res.extend(Derivation(b.rule, it.cat, it.sem, (it.start, it.end), kids) for kids in combos)
            if len(res) >= limit:
                break
        memo[it.index] = res[:limit]
        return memo[it.index]

    return of(item)
