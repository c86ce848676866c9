"""The beam chart: the on-line learner's fill policy for :func:`.chart.build_chart`.

Viterbi items with a linear score from a weight dict, the best ``beam`` per span, optional
word skipping, a type test on meanings, type-shifting rules and a target constraint (see
:class:`ChartPolicy`), filled by the chart's one CKY loop (:func:`.chart._fill`). The beam chart
builds every derivation its rules allow (no normal form: its items keep only their best
derivation anyway). Its equal meanings share one object per chart, and each combination of two
meanings and each unary rule's application to a meaning is made once per chart (memoised by
identity): skipped items carry their neighbour's meanings, so the same pairs recur at every
skip level.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import semantics as sem
from .chart import Back, Chart, Item, _fill
from .combinators import combine_all, intern
from .lexicon import UnaryRule

__all__ = ["SKIP", "TYPE_SHIFTS", "BeamItem", "ChartPolicy", "best_entries", "best_features"]

#: The feature of a skipped token (its weight is the cost of skipping; -1 when unset).
SKIP = "SKIP"


@dataclass(frozen=True)
class ChartPolicy:
    """How :func:`build_chart` fills a chart. ``beam`` None: the exact packed chart (every
    derivation; inside–outside in :mod:`.pccg`; the other fields are not used: it has the
    lexicon's unary rules and type raising, and never skips). With ``beam``: each span keeps the ``beam``
    best items by linear score (items merged by category and meaning, keeping the best
    derivation: Viterbi on a packed chart), and

    * ``skip``: a token may be skipped, at the weight of the feature :data:`SKIP`;
    * ``typed``: meaning → bool; a span keeps the ``beam`` best items whose meanings pass it
      (ill-typed items do not take the places of well-typed ones);
    * ``unary``: type-shifting rules (:class:`UnaryRule`, e.g. :data:`TYPE_SHIFTS`) applied to
      each span's items before the cut, after them the lexicon's own unary rules (``N => NP``),
      each use counting the feature ``('rule', name)`` (a rule's source must equal the item's
      category; each rule is applied once, in order);
    * ``target``: an item survives only when every constant occurs in it no more often than in
      the target (the learner's constrained parse);
    * ``max_items``: a span stops combining once this many combinations were made in all.
    """
    beam: int | None = None
    skip: bool = True
    typed: object = None
    unary: tuple = ()
    target: object = None
    max_items: int = 60_000


class BeamItem(Item):
    """An item of a beam chart: its best derivation only (``backs[0]``) and its score."""
    __slots__ = ("counts", "score")

    def __init__(self, cat, term, start, end, back: Back, score: float, counts):
        self.cat, self.sem, self.key = cat, term, (cat, term)
        self.start, self.end, self.index, self.info = start, end, -1, None
        self.backs = [back]
        self.score, self.counts = score, counts

    def features(self):
        return best_features(self)

    def entries(self):
        return best_entries(self)


def _best_backs(item: Item):
    """The backs of an item's best derivation (``backs[0]`` at every node), top down."""
    stack = [item]
    while stack:
        b = stack.pop().backs[0]
        yield b
        stack.extend(b.children)


def best_features(item: Item):
    """Feature counts (entries and their factors, ``SKIP``, ``('rule', name)``) of a beam
    item's derivation."""
    from collections import Counter
    out: Counter = Counter()
    for b in _best_backs(item):
        for f, k in b.features:
            out[f] += k
    return out


def best_entries(item: Item) -> list:
    """The lexical entries of a beam item's derivation (each once)."""
    return list(dict.fromkeys(b.entry for b in _best_backs(item) if b.rule == "lex"))


def _type_shifts() -> dict:
    from ..logic import And, App, Lam, Var
    from .category import parse_category
    g, f, x, a = Var("ug"), Var("uf"), Var("ux"), Var("ua")
    modifier = Lam(g, Lam(f, Lam(x, And(App(f, x), App(g, x)))))
    raise_ = Lam(a, Lam(g, App(g, a)))
    return {"pp": UnaryRule(parse_category("PP"), parse_category("N\\N"), modifier),
            "vp": UnaryRule(parse_category("S\\NP"), parse_category("N\\N"), modifier),
            "tr": UnaryRule(parse_category("NP"), parse_category("S/(S\\NP)"), raise_)}


#: Type-shifting rules for a beam chart (``ChartPolicy.unary``), by name: a prepositional
#: phrase or a verb phrase modifies a noun ("states [that border texas]", "rivers [in texas]",
#: "states [bordering texas]"): PP or S\NP : g  ⇒  N\N : λf.λx.f(x) ∧ g(x); and forward type
#: raising, so that a subject composes with a transitive verb ("states [that [alabama
#: borders]]"): NP : a  ⇒  S/(S\NP) : λg.g(a).
TYPE_SHIFTS = _type_shifts()


class _Beam:
    """The beam chart's fill policy (see :class:`ChartPolicy`); ``chart.cell(0, n)`` lists the
    full-span items, best first.

    Every category in the chart is the shared object of :func:`.combinators.intern` and every
    meaning the chart's own object for it (``terms``), so a (category, meaning) pair is told
    by the objects' ids: the working cell, the combination memos and the category table are
    keyed by ids (no Python-level hashing or equality per pair); the objects stay alive for
    the chart's life (``terms`` holds every meaning, ``intern`` every category), so no id is
    reused. The published cells are keyed by ``(category, meaning)`` as every chart's are."""

    def __init__(self, lexicon, tokens: tuple, policy: ChartPolicy, weights, extra, rules):
        from collections import Counter

        from ..logic import constant_counts
        self.constant_counts = constant_counts
        self.lexicon, self.extra, self.tokens, self.rules = lexicon, extra, tokens, rules
        target = policy.target
        self.limit = Counter() if target is None else constant_counts(target)
        # An item's constant counts (constrained charts) packed in one int: a field per constant
        # of the target, wide enough for its limit plus a guard bit. Two items' counts add
        # field by field without carries (each is within the limits); adding ``slack`` (each
        # field: 2^(width-1) - 1 - limit) sets a guard bit exactly where a sum passes its limit.
        self.fields: dict = {}
        self.slack = self.guard = 0
        off = 0
        for c, k in self.limit.items():
            width = k.bit_length() + 1
            self.fields[c] = off
            self.slack |= ((1 << (width - 1)) - 1 - k) << off
            self.guard |= 1 << (off + width - 1)
            off += width
        self.w = w = weights.get
        self.skip_w = w(SKIP, -1.0)
        self.beam, self.typed, self.skip, self.max_items = (policy.beam, policy.typed, policy.skip,
                                                            policy.max_items)
        self.unary = tuple(policy.unary) + tuple(getattr(lexicon, "unary", ()))   # the lexicon's too
        # each rule with its source and target categories interned (compared by identity), its
        # name, weight and features (the weights do not change while a chart is built)
        self.unary_cats = tuple(
            (rule, intern(rule.source), intern(rule.target), rule.name,
             w(("rule", rule.name), 0.0), ((("rule", rule.name), 1),))
            for rule in self.unary)
        self.cells: dict[tuple[int, int], dict] = {}
        # (i, j) -> the cell's items grouped by category, in the cell's order:
        # [(cat, [(item, id(meaning), score, counts)])]
        self.groups: dict[tuple[int, int], list] = {}
        self.made = 0
        self.constrained = target is not None
        self.lex_counts: dict = {}  # meaning -> its packed counts, or None: past the limits
        self.longest = max(lexicon.longest, extra.longest if extra is not None else 1)
        self.cell: dict = {}        # the open span's items: (id(category), id(meaning)) -> item
        self.span = (0, 0)
        # Skipped items copy their neighbour's meaning objects, so the same pair of meanings
        # is combined again at every skip level: each combination is made once per chart.
        # op -> id(left meaning) -> id(right meaning) -> meaning or _FAILED.
        self.combos: dict = {}
        self.fcache: dict = {}      # free names of subterms, for substitution (one per chart)
        # One object per distinct meaning in the chart (meaning -> itself): equal meanings made
        # by different derivations share it, so the memos hit across derivations.
        self.terms: dict = {}
        # (id(rule), id(meaning)) -> (rule, meaning, the rule applied or _FAILED).
        self.unaries: dict = {}
        # (id(left category), id(right category)) -> combine_all(rules, left, right)
        self.cat_combos: dict = {}

    def combination(self, op, left, right):
        """``sem.combine(op, left, right)`` of two closed meanings of the chart, memoised for
        the chart by the meanings' ids; ``_FAILED`` when the meaning is ill-formed."""
        row = self.combos.setdefault(op, {}).setdefault(id(left), {})
        m = row.get(id(right), _MISS)
        if m is _MISS:
            m = row[id(right)] = self._combined(op, left, right)
        return m

    def _combined(self, op, left, right):
        try:   # meanings are closed: no name can be captured
            m = sem.combine(op, left, right, (), self.fcache)
        except Exception:   # noqa: BLE001 - ill-formed meaning
            return _FAILED
        return self.terms.setdefault(m, m)

    def unary_applied(self, rule, term):
        """``sem.apply_unary(rule.semantics, term)``, memoised for the chart like
        :meth:`combination`."""
        mk = (id(rule), id(term))
        got = self.unaries.get(mk)
        if got is not None and got[0] is rule and got[1] is term:
            return got[2]
        try:
            m = sem.apply_unary(rule.semantics, term)
        except Exception:   # noqa: BLE001 - ill-formed meaning
            m = _FAILED
        else:
            m = self.terms.setdefault(m, m)
        self.unaries[mk] = (rule, term, m)
        return m

    def packed(self, meaning):
        """``meaning``'s constant counts packed (see ``fields``), or None when some constant
        occurs more often than in the target (or not in it)."""
        got = self.lex_counts.get(meaning, _MISS)
        if got is _MISS:
            got = 0
            limit, fields = self.limit, self.fields
            for c, k in self.constant_counts(meaning).items():
                if limit.get(c, 0) < k:
                    got = None
                    break
                got += k << fields[c]
            self.lex_counts[meaning] = got
        return got

    def add(self, cat, meaning, score, back, counts=None):
        """Keep ``back`` for (``cat``, ``meaning``) — both the chart's shared objects — when
        it scores better than the span's item of that key (the first of equal scores stays)."""
        key = (id(cat), id(meaning))
        old = self.cell.get(key)
        if old is None or score > old.score:
            self.cell[key] = BeamItem(cat, meaning, self.span[0], self.span[1], back, score, counts)

    def combine(self, i, j):
        for k in range(i + 1, j):
            if self.pair(i, k, j) is False:    # (past max_items: stop the span's splits)
                break

    def open(self, i, j):
        self.cell, self.span = {}, (i, j)
        add, w, terms = self.add, self.w, self.terms
        if j - i <= self.longest:
            words = self.tokens[i:j]
            for lex in (self.lexicon, self.extra):
                if lex is None:
                    continue
                for e in lex.phrase(words):
                    counts = None
                    if self.constrained:
                        counts = self.packed(e.semantics)
                        if counts is None:
                            continue
                    feats = e.feats
                    score = 0.0
                    for f in feats:
                        score += w(f, 0.0)
                    m = e.semantics
                    m = terms.setdefault(m, m)
                    add(intern(e.category), m, score,
                        Back("lex", (), e, tuple((f, 1) for f in feats), score), counts)
        if self.skip and j - i > 1:
            cell, skip_w = self.cell, self.skip_w
            for side in ((i + 1, j), (i, j - 1)):
                for it in self.cells[side].values():
                    score = it.score + skip_w
                    key = (id(it.cat), id(it.sem))
                    old = cell.get(key)
                    if old is None or score > old.score:
                        cell[key] = BeamItem(it.cat, it.sem, i, j,
                                             Back("skip", (it,), None, _SKIP_FEATS, skip_w),
                                             score, it.counts)

    def pair(self, i, k, j):
        left, right = self.groups[(i, k)], self.groups[(k, j)]
        if not left or not right:
            return None
        constrained, rules = self.constrained, self.rules
        slack, guard = self.slack, self.guard
        cell, cat_combos, memo, made = self.cell, self.cat_combos, self.combos, self.made
        cell_get = cell.get
        combined = self._combined
        for lc, litems in left:
            for rc, ritems in right:
                ck = (id(lc), id(rc))
                cc = cat_combos.get(ck)
                if cc is None:
                    cc = cat_combos[ck] = combine_all(rules, lc, rc)
                for rule, cat, op in cc:
                    kc = id(cat)
                    memo_op = memo.get(op)
                    if memo_op is None:
                        memo_op = memo[op] = {}
                    for a, aid, ascore, ac in litems:
                        row = memo_op.get(aid)
                        if row is None:
                            row = memo_op[aid] = {}
                        for b, bid, bscore, bc in ritems:
                            if constrained and (ac + bc + slack) & guard:
                                continue    # a constant more often than in the target
                            made += 1
                            m = row.get(bid, _MISS)
                            if m is _MISS:
                                m = row[bid] = combined(op, a.sem, b.sem)
                            if m is _FAILED:
                                continue
                            score = ascore + bscore
                            key = (kc, id(m))
                            old = cell_get(key)
                            if old is None or score > old.score:
                                cell[key] = BeamItem(cat, m, i, j,
                                                     Back(rule, (a, b), None, (), 0.0), score,
                                                     ac + bc if constrained else None)
        self.made = made
        return made <= self.max_items

    def close(self, i, j):
        cell, add = self.cell, self.add
        for rule, source, target, name, rw, feats in self.unary_cats:
            for it in [it for it in cell.values() if it.cat is source]:
                m = self.unary_applied(rule, it.sem)
                if m is _FAILED:
                    continue
                add(target, m, it.score + rw, Back(name, (it,), rule, feats, rw), it.counts)
        items = sorted(cell.values(), key=lambda it: -it.score)
        beam, typed = self.beam, self.typed
        if typed is None:
            kept = items[:beam]
        else:
            kept = []
            for it in items:
                if typed(it.sem):
                    kept.append(it)
                    if len(kept) == beam:
                        break
        self.cells[(i, j)] = {it.key: it for it in kept}
        groups: dict = {}   # id(category) -> (category, [(item, id(meaning), score, counts)])
        for it in kept:
            row = (it, id(it.sem), it.score, it.counts)
            g = groups.get(id(it.cat))
            if g is None:
                groups[id(it.cat)] = (it.cat, [row])
            else:
                g[1].append(row)
        self.groups[(i, j)] = list(groups.values())

    def run(self) -> Chart:
        _fill(len(self.tokens), self)
        return Chart(self.tokens, self.lexicon, tuple(self.rules), self.cells, [])


_SKIP_FEATS = ((SKIP, 1),)
_FAILED = object()   # a memoised combination whose meaning is ill-formed
_MISS = object()     # not in a memo yet
