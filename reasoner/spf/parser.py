"""A beam CKY parser for SPF-style lexicons: multi-word entries, word skipping with a learned
cost, and an optional target constraint for learning.

It wraps the project's CCG pieces (``reasoner.ccg.combinators.combine`` for categories and
``reasoner.ccg.semantics.combine`` for β-normal meanings) in a chart that the GeoQuery lexicons
need and ``reasoner.ccg.chart`` does not provide: a lexical item may span several tokens, a
token may be skipped (feature ``SKIP``, weight learned), and each span keeps only the ``beam``
best items by linear score (the beam; items are first merged by category and α-equivalent
meaning, keeping the best-scoring derivation: Viterbi on a packed chart). With ``target``
given, an item survives only when every constant occurs in it no more often than in the target
(the learner's constrained parse). With ``typed`` given (a test on meanings, such as
:class:`reasoner.spf.logical_form.WellTyped`), ill-typed items are dropped before the beam cut,
so that they do not take the places of well-typed ones.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from ..ccg import semantics as sem
from ..ccg.category import Category, parse_category
from ..ccg.combinators import combine_all
from ..logic import And, App, Lam, Term, Var, constant_counts

__all__ = ["Entry", "Lexicon", "Item", "parse", "SKIP", "RULES", "Unary", "UNARY"]

SKIP = "SKIP"
RULES = (">", "<", ">B", "<B")


@dataclass(frozen=True)
class Unary:
    """A type-shifting rule ``source ⇒ target : meaning(item)``; each use counts as a feature
    (the rule itself), so its cost is learned like a word's."""
    name: str
    source: Category
    target: Category
    meaning: Term

    def __str__(self):
        return f"{self.source} => {self.target} ({self.name})"


def _modifier() -> Term:
    g, f, x = Var("ug"), Var("uf"), Var("ux")
    return Lam(g, Lam(f, Lam(x, And(App(f, x), App(g, x)))))


def _raise() -> Term:
    a, g = Var("ua"), Var("ug")
    return Lam(a, Lam(g, App(g, a)))


#: The type-shifting rules parse() knows (Settings.unary names them): a prepositional phrase
#: or a verb phrase modifies a noun ("states [that border texas]", "rivers [in texas]",
#: "states [bordering texas]"): PP or S\NP : g  ⇒  N\N : λf.λx.f(x) ∧ g(x); and forward
#: type raising, so that a subject composes with a transitive verb ("states [that [alabama
#: borders]]"): NP : a  ⇒  S/(S\NP) : λg.g(a).
UNARY = {"pp": Unary("pp", parse_category("PP"), parse_category("N\\N"), _modifier()),
         "vp": Unary("vp", parse_category("S\\NP"), parse_category("N\\N"), _modifier()),
         "tr": Unary("tr", parse_category("NP"), parse_category("S/(S\\NP)"), _raise())}


@dataclass(frozen=True)
class Entry:
    """``words := category : meaning``; ``origin`` says where it came from (seed, np, genlex
    kind) and ``parts`` its factors (lexeme, template; see :mod:`.factored`): neither is part
    of its identity. An entry's score is the sum of the weights of :attr:`feats`."""
    words: tuple[str, ...]
    category: Category
    meaning: Term
    origin: str = ""
    parts: tuple = field(default=())

    @property
    def feats(self) -> tuple:
        """The features an occurrence of this entry counts: itself and its factors."""
        return (self,) + self.parts

    def __hash__(self):
        return hash((self.words, self.category, self.meaning))

    def __eq__(self, other):
        return (isinstance(other, Entry) and self.words == other.words
                and self.category == other.category and self.meaning == other.meaning)

    def __str__(self):
        from .logical_form import write_logical_form
        return f"{' '.join(self.words)} :- {self.category} : {write_logical_form(self.meaning)}"


class Lexicon:
    """Entries indexed by their word tuple (immutable once built; ``with_entries`` copies)."""

    def __init__(self, entries=()):
        self.index: dict[tuple[str, ...], tuple[Entry, ...]] = {}
        acc: dict[tuple[str, ...], dict[Entry, None]] = {}
        for e in entries:
            acc.setdefault(e.words, {})[e] = None
        self.index = {k: tuple(v) for k, v in acc.items()}
        self.longest = max((len(k) for k in self.index), default=1)

    def __len__(self):
        return sum(len(v) for v in self.index.values())

    def __iter__(self):
        for k in sorted(self.index):
            yield from self.index[k]

    def __contains__(self, e):
        return e in self.index.get(e.words, ())

    def lookup(self, words: tuple[str, ...]) -> tuple[Entry, ...]:
        return self.index.get(words, ())

    def with_entries(self, entries) -> "Lexicon":
        new = [e for e in entries if e not in self]
        if not new:
            return self
        return Lexicon(list(self) + new)


class Item:
    """A chart item: category, β-normal meaning, Viterbi score and back-pointer."""
    __slots__ = ("cat", "sem", "key", "score", "back", "start", "end", "counts")

    def __init__(self, cat, sem_, key, score, back, start, end, counts=None):
        self.cat, self.sem, self.key, self.score, self.back = cat, sem_, key, score, back
        self.start, self.end, self.counts = start, end, counts

    def _leaves(self):
        """The entries of this item's best derivation, and ``SKIP`` once per skipped word."""
        stack = [self]
        while stack:
            it = stack.pop()
            kind = it.back[0]
            if kind == "lex":
                yield it.back[1]
            elif kind == "skip":
                yield SKIP
                stack.append(it.back[1])
            elif kind == "un":
                yield it.back[2]
                stack.append(it.back[1])
            else:
                stack.append(it.back[1])
                stack.append(it.back[2])

    def features(self) -> Counter:
        """Counts of the entries (their features) and ``SKIP`` of this item's best derivation."""
        out: Counter = Counter()
        for leaf in self._leaves():
            if leaf is SKIP or type(leaf) is Unary:
                out[leaf] += 1
            else:
                for f in leaf.feats:
                    out[f] += 1
        return out

    def entries(self) -> list[Entry]:
        """The lexical entries of this item's best derivation (each once, in no set order)."""
        return list(dict.fromkeys(leaf for leaf in self._leaves()
                                  if leaf is not SKIP and type(leaf) is not Unary))


def parse(lexicon: Lexicon, tokens, weights: dict, *, beam: int = 40, skip: bool = True,
          target: Term | None = None, extra: Lexicon | None = None, rules=RULES,
          max_items: int = 60_000, chart_out: dict | None = None,
          typed=None, unary=()) -> list[Item]:
    """The items spanning all of ``tokens``, best first. ``extra``: more entries for this
    sentence only (GENLEX). ``weights``: feature → weight (entries, ``SKIP``); missing ones
    are 0. ``chart_out``: filled with every span's items. ``typed``: meaning → bool; a span
    keeps the ``beam`` best items whose meanings pass it. ``unary``: type-shifting rules
    (:data:`UNARY`) applied to each span's items before the beam cut."""
    tokens = tuple(tokens)
    rules = tuple(rules)
    n = len(tokens)
    limit = Counter() if target is None else constant_counts(target)
    w = weights.get
    skip_w = w(SKIP, -1.0)
    chart: dict[tuple[int, int], list[Item]] = {} if chart_out is None else chart_out
    made = 0

    def fits(counts) -> bool:
        for c, k in counts.items():
            if limit.get(c, 0) < k:
                return False
        return True

    constrained = target is not None
    lex_counts: dict = {}

    longest = max(lexicon.longest, extra.longest if extra is not None else 1)
    for length in range(1, n + 1):
        for i in range(0, n - length + 1):
            j = i + length
            cell: dict = {}

            def add(cat, meaning, score, back, counts=None, _cell=cell, _i=i, _j=j):
                key = (cat, meaning)   # structural (hash-consed names make most merges)
                old = _cell.get(key)
                if old is None or score > old.score:
                    _cell[key] = Item(cat, meaning, meaning, score, back, _i, _j, counts)

            if length <= longest:
                words = tokens[i:j]
                for lex in (lexicon, extra):
                    if lex is None:
                        continue
                    for e in lex.lookup(words):
                        counts = None
                        if constrained:
                            counts = lex_counts.get(e.meaning)
                            if counts is None:
                                counts = lex_counts[e.meaning] = dict(constant_counts(e.meaning))
                            if not fits(counts):
                                continue
                        score = 0.0
                        for f in e.feats:
                            score += w(f, 0.0)
                        add(e.category, e.meaning, score, ("lex", e), counts)
            if skip and length > 1:
                for it in chart[(i + 1, j)]:
                    add(it.cat, it.sem, it.score + skip_w, ("skip", it), it.counts)
                for it in chart[(i, j - 1)]:
                    add(it.cat, it.sem, it.score + skip_w, ("skip", it), it.counts)
            for k in range(i + 1, j):
                left, right = chart[(i, k)], chart[(k, j)]
                if not left or not right:
                    continue
                lcats: dict = {}
                for it in left:
                    lcats.setdefault(it.cat, []).append(it)
                rcats: dict = {}
                for it in right:
                    rcats.setdefault(it.cat, []).append(it)
                for lc, litems in lcats.items():
                    for rc, ritems in rcats.items():
                        for _, cat, op in combine_all(rules, lc, rc):
                            for a in litems:
                                for b in ritems:
                                    counts = None
                                    if constrained:   # upper bound: the sum of the parts
                                        ac = a.counts
                                        bad = False
                                        for c, k in b.counts.items():
                                            if limit.get(c, 0) < k + ac.get(c, 0):
                                                bad = True
                                                break
                                        if bad:
                                            continue
                                        counts = dict(ac)
                                        for c, k in b.counts.items():
                                            counts[c] = counts.get(c, 0) + k
                                    made += 1
                                    try:   # meanings are closed: no name can be captured
                                        m = sem.combine(op, a.sem, b.sem, avoid=())
                                    except Exception:   # noqa: BLE001 - ill-formed meaning
                                        continue
                                    add(cat, m, a.score + b.score, ("bin", a, b), counts)
                if made > max_items:
                    break
            for rule in unary:
                rw = w(rule, 0.0)
                for it in [it for it in cell.values() if it.cat == rule.source]:
                    try:
                        m = sem.apply_unary(rule.meaning, it.sem)
                    except Exception:   # noqa: BLE001 - ill-formed meaning
                        continue
                    add(rule.target, m, it.score + rw, ("un", it, rule), it.counts)
            items = sorted(cell.values(), key=lambda it: -it.score)
            if typed is None:
                chart[(i, j)] = items[:beam]
            else:
                kept = []
                for it in items:
                    if typed(it.sem):
                        kept.append(it)
                        if len(kept) == beam:
                            break
                chart[(i, j)] = kept
    return chart.get((0, n), [])
