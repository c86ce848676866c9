"""CKY over a packed chart: items are (span, category, meaning up to α-equivalence).

Each item keeps every way of deriving it (backpointers), so derivations whose β-normal
semantics are α-equivalent share one item: the chart is the packed forest over which
:mod:`.pccg` sums (SPEC eq. 6.5). Every new meaning is β-normalised and type checked
(:mod:`.typecheck`); an ill-typed combination is dropped. Type raising is triggered by a
neighbour (see :mod:`.combinators`); declared unary rules close each cell.

Two passes: CKY over categories alone (any sentence length, O(n³) cell pairs), then meanings
bottom-up for the category items that take part in a complete parse; items that cannot reach
a complete parse contribute nothing to any probability, so they get no meaning
(``prune=False`` computes them all).

Bounds (``ResourceLimitError``, raised as soon as one is passed): ``max_items`` chart items in
either pass, and ``max_nodes`` λ-term nodes over all the meanings the chart makes (each
combination's β-normal form, unary and type-raised meanings, counted once when made). The
node bound is the one that grows with ambiguity: an ambiguous sentence has one meaning per
bracketing in each cell, each as long as its span, so memory and time follow the nodes (about
400 bytes and a few microseconds each), not the item count.

A multi-word entry (``"new york" := NP``) is a lexical item over its whole span; a token that
only such an entry covers needs no entry of its own.

The same builder fills a *beam* chart when :class:`ChartPolicy` sets ``beam`` (the on-line
learner's, :mod:`.online`): Viterbi items with a linear score from a weight dict, the best
``beam`` per span, optional word skipping, a type test on meanings, type-shifting rules and a
target constraint (see :class:`ChartPolicy`).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import CCGParseError, ResourceLimitError
from . import semantics as sem
from . import typecheck as tc
from .category import substitute, unify
from .combinators import BINARY_RULES, combine, combine_all, raise_against, expand_rules
from .lexicon import Lexicon, UnaryRule

__all__ = ["Item", "Back", "Chart", "build_chart", "tokenize", "MAX_ITEMS", "MAX_NODES",
           "ChartPolicy", "BeamItem", "SKIP", "TYPE_SHIFTS", "best_features", "best_entries"]

#: Default bound on the number of chart items (``ResourceLimitError`` beyond it).
MAX_ITEMS = 500_000
#: Default bound on the λ-term nodes of all meanings the chart makes (about 200 MB of terms).
MAX_NODES = 500_000


class Back:
    """One way of deriving an item: ``rule`` applied to ``children``, with local features."""

    __slots__ = ("rule", "children", "entry", "features", "score")

    def __init__(self, rule: str, children: tuple, entry, features: tuple, score: float):
        self.rule = rule
        self.children = children
        self.entry = entry
        self.features = features
        self.score = score


class Item:
    """A chart item: a category with a meaning over the span [start, end)."""

    __slots__ = ("cat", "sem", "key", "start", "end", "backs", "index", "bp_keys", "info", "free")

    def __init__(self, cat, term, key, start, end, index, info=None, free=frozenset()):
        self.cat = cat
        self.sem = term
        self.info = info
        self.free = free
        self.key = key
        self.start = start
        self.end = end
        self.backs: list[Back] = []
        self.bp_keys: set = set()
        self.index = index

    def __repr__(self):
        return f"Item({self.start},{self.end} {self.cat} : {self.sem})"


@dataclass
class Chart:
    """The packed chart of one token sequence (``cells[(i, j)]``: key → Item)."""
    tokens: tuple[str, ...]
    lexicon: Lexicon
    rules: tuple[str, ...]
    cells: dict
    items: list
    rejected: int = 0

    def cell(self, i: int, j: int) -> list[Item]:
        return list(self.cells.get((i, j), {}).values())

    def roots(self) -> list[Item]:
        """Items spanning the input whose category is a start category (any, when none)."""
        n = len(self.tokens)
        out = []
        starts = self.lexicon.starts
        for item in self.cells.get((0, n), {}).values():
            if not starts or any(unify(s, item.cat) is not None for s in starts):
                out.append(item)
        return out


def tokenize(tokens_or_text) -> tuple[str, ...]:
    """A token tuple from a list or a whitespace-separated string."""
    if isinstance(tokens_or_text, str):
        toks = tokens_or_text.split()
    else:
        toks = [str(t) for t in tokens_or_text]
    if not toks:
        raise CCGParseError("nothing to parse: no tokens")
    return tuple(toks)


class _Builder:
    def __init__(self, lexicon: Lexicon, tokens, rules, max_items, syntactic=False,
                 max_nodes=MAX_NODES):
        self.syntactic = syntactic
        self.max_nodes = max_nodes
        self.nodes = 0
        self.lex = lexicon
        self.tokens = tokens
        self.rules = rules
        self.binary = tuple(r for r in rules if r in BINARY_RULES)
        self.fwd_raise = ">T" in rules
        self.bwd_raise = "<T" in rules
        self.max_items = max_items
        self.cells: dict = {}
        self.by_cat: dict = {}
        self.items: list = []
        self.rw = lexicon.rule_weight
        self.sem_memo: dict = {}
        self.rejected = 0
        self.raised_done: set = set()

    # -------------------------------------------------------------- item store
    def made(self, term, i, j):
        """Count a meaning just made for span [i, j) against the node bound."""
        if term is None:
            return term
        self.nodes += term._size
        if self.nodes > self.max_nodes:
            raise ResourceLimitError(
                f"chart meanings exceed {self.max_nodes:,} λ-term nodes for {len(self.tokens)} "
                f"tokens (at tokens {i + 1}-{j}): the sentence is too ambiguous; parse a shorter "
                f"one, restrict the combinators or raise max_nodes")
        return term

    def _rule_back(self, rule, children, default=0.0):
        return Back(rule, children, None, ((("rule", rule), 1),), self.rw.get(rule, default))

    def add(self, i, j, cat, term, info, back: Back, free=None, skey=False) -> Item | None:
        if term is not None and info is None:
            self.rejected += 1       # an ill-typed meaning
            return None
        key = (cat, sem.key(term) if skey is False else skey)
        cell = self.cells.setdefault((i, j), {})
        item = cell.get(key)
        new = item is None
        if new:
            if len(self.items) >= self.max_items:
                raise ResourceLimitError(
                    f"chart exceeds {self.max_items} items for {len(self.tokens)} tokens; "
                    f"restrict the combinators or raise max_items")
            if free is None:
                free = sem.free_names(term) if term is not None else frozenset()
            item = Item(cat, term, key, i, j, len(self.items), info, free)
            cell[key] = item
            self.items.append(item)
            self.by_cat.setdefault((i, j), {}).setdefault(cat, []).append(item)
        bk = (back.rule, tuple(c.index for c in back.children), id(back.entry) if back.entry else None)
        if bk in item.bp_keys:
            return item if new else None
        item.bp_keys.add(bk)
        item.backs.append(back)
        return item if new else None

    # -------------------------------------------------------------- phases
    def lexical(self):
        n = len(self.tokens)
        covered: set = set()     # tokens inside a multi-word entry
        for length in range(2, min(n, self.lex.longest) + 1):
            for i in range(0, n - length + 1):
                for e in self.lex.phrase(self.tokens[i:i + length]):
                    self._add_entry(i, i + length, e)
                    covered.update(range(i, i + length))
        for i, tok in enumerate(self.tokens):
            try:
                found = self.lex.lookup(tok)
            except CCGParseError:
                if i in covered:
                    continue
                raise
            for e in found:
                self._add_entry(i, i + 1, e)
            self.close_unary(i, i + 1)

    def _add_entry(self, i, j, e):
        feats = tuple((f, 1) for f in e.feats)
        if self.syntactic:
            self.add(i, j, e.category, None, None, Back("lex", (), e, feats, e.weight))
        else:
            self.add(i, j, e.category, e.semantics, e.type_info, Back("lex", (), e, feats, e.weight))

    def close_unary(self, i, j):
        if not self.lex.unary:
            return
        cell = self.cells.get((i, j), {})
        queue = list(cell.values())
        while queue:
            item = queue.pop(0)
            for u in self.lex.unary:
                s = unify(u.source, item.cat)
                if s is None:
                    continue
                target = substitute(u.target, s)
                term = info = None
                if item.sem is not None:
                    term = self.made(sem.apply_unary(u.semantics, item.sem), i, j)
                    info = item.info if u.semantics is None else tc.combine("app<", u.type_info, item.info)
                key = (target, sem.key(term))
                existing = cell.get(key)
                if existing is not None and (existing is item or self._reaches(item, existing)):
                    continue  # would make a unary cycle
                back = self._rule_back(u.name, (item,), u.weight)
                back.entry = u
                new = self.add(i, j, target, term, info, back)
                if new is not None:
                    queue.append(new)

    @staticmethod
    def _reaches(src: Item, target: Item) -> bool:
        """True when ``src`` is derived (through same-span unary steps) from ``target``."""
        stack, seen = [src], set()
        while stack:
            it = stack.pop()
            if it is target:
                return True
            if it.index in seen:
                continue
            seen.add(it.index)
            for b in it.backs:
                if len(b.children) == 1 and b.children[0].start == src.start and b.children[0].end == src.end:
                    stack.append(b.children[0])
        return False

    def combined(self, op, li, ri, i, j, fcache=None):
        """The meaning of ``li`` and ``ri`` combined by ``op`` over [i, j), memoised by their
        meanings: ``(term, info, free names, key)``; ``info`` None when ill-typed."""
        mk = (op, li.key[1], ri.key[1])
        got = self.sem_memo.get(mk)
        if got is None:
            info = tc.combine(op, li.info, ri.info)
            free = li.free | ri.free
            term = None if info is None else sem.combine(op, li.sem, ri.sem, free, fcache)
            self.made(term, i, j)
            got = self.sem_memo[mk] = (term, info, free, sem.key(term))
        return got

    def raise_types(self, lspan, rspan):
        lcats = self.by_cat.get(lspan, {})
        rcats = self.by_cat.get(rspan, {})
        for rule, on, own, other, span in ((">T", self.fwd_raise, lcats, rcats, lspan),
                                           ("<T", self.bwd_raise, rcats, lcats, rspan)):
            if not on:
                continue
            for cat in [c for c in own if c.is_atom]:
                for ocat in list(other):      # (raised items join the cells as they are made)
                    raised = raise_against(rule, cat, ocat)
                    if raised is not None:
                        for it in list(own[cat]):
                            self._add_raised(span, raised, it, rule)

    def _add_raised(self, span, cat, it, rule):
        mk = (it.index, cat, rule)
        if mk in self.raised_done:
            return
        self.raised_done.add(mk)
        if it.sem is None:
            self.add(*span, cat, None, None, self._rule_back(rule, (it,)))
        else:
            self.add(*span, cat, self.made(sem.type_raise(it.sem, it.free), *span), tc.raised(it.info),
                     self._rule_back(rule, (it,)), it.free)

    def combine_cells(self, i, k, j):
        lspan, rspan = (i, k), (k, j)
        if lspan not in self.by_cat or rspan not in self.by_cat:
            return
        if self.fwd_raise or self.bwd_raise:
            self.raise_types(lspan, rspan)
        lcats = list(self.by_cat[lspan].items())
        rcats = list(self.by_cat[rspan].items())
        binary = self.binary
        for lcat, litems in lcats:
            for rcat, ritems in rcats:
                for rule, cat, op in combine_all(binary, lcat, rcat):
                    for li in litems:
                        for ri in ritems:
                            if li.sem is None or ri.sem is None:
                                term = info = skey = None
                                free = frozenset()
                            else:
                                term, info, free, skey = self.combined(op, li, ri, i, j)
                                if info is None:
                                    self.rejected += 1
                                    continue
                            self.add(i, j, cat, term, info, self._rule_back(rule, (li, ri)), free, skey)

    def run(self):
        n = len(self.tokens)
        self.lexical()
        for length in range(2, n + 1):
            for i in range(0, n - length + 1):
                j = i + length
                for k in range(i + 1, j):
                    self.combine_cells(i, k, j)
                self.close_unary(i, j)
        return Chart(self.tokens, self.lex, self.rules, self.cells, self.items, self.rejected)


def build_chart(lexicon: Lexicon, tokens_or_text, *, rules=None, max_items: int = MAX_ITEMS,
                prune: bool = True, max_nodes: int = MAX_NODES, policy: "ChartPolicy | None" = None,
                weights=None, extra=None) -> Chart:
    """Fill the chart for a token sequence (``rules`` overrides the lexicon's).

    Without a ``policy`` (or one without a beam): the exact packed chart, in two passes: CKY
    over categories (the syntactic chart), then meanings, bottom-up, for the category items
    that belong to a complete parse (all of them with ``prune=False``). ``ResourceLimitError``
    when either pass makes more than ``max_items`` items or the meanings made have more than
    ``max_nodes`` λ-term nodes in all (see the module docstring).

    With ``policy.beam``: the beam chart (:class:`ChartPolicy`), scored by ``weights`` (feature
    → weight) over the entries of ``lexicon`` and ``extra`` (more entries for this sentence)."""
    if policy is not None and policy.beam is not None:
        return _beam_chart(lexicon, tuple(tokens_or_text), policy, weights or {}, extra,
                           lexicon.rules if rules is None else expand_rules(rules))
    tokens = tokenize(tokens_or_text)
    active = lexicon.rules if rules is None else expand_rules(rules)
    syn = _Builder(lexicon, tokens, active, max_items, syntactic=True).run()
    return _meanings(syn, lexicon, active, max_items, prune, max_nodes)


def _meanings(syn: Chart, lexicon: Lexicon, rules, max_items: int, prune: bool,
              max_nodes: int = MAX_NODES) -> Chart:
    from .pccg import topological
    if prune:
        keep: set = set()
        stack = list(syn.roots())
        while stack:
            it = stack.pop()
            if it.index in keep:
                continue
            keep.add(it.index)
            for b in it.backs:
                stack.extend(b.children)
    else:
        keep = {it.index for it in syn.items}
    out = _Builder(lexicon, syn.tokens, rules, max_items, max_nodes=max_nodes)
    of: dict = {}            # syntactic item index -> its meaning items
    fcache: dict = {}        # free names of subterms, for substitution
    for s_item in topological(syn):
        if s_item.index not in keep:
            continue
        i, j = s_item.start, s_item.end
        made: dict = {}
        for b in s_item.backs:
            if b.rule == "lex":
                e = b.entry
                got = out.add(i, j, s_item.cat, e.semantics, e.type_info,
                              Back("lex", (), e, b.features, b.score))
                _note(made, got, out, i, j, s_item.cat, e.semantics)
                continue
            if len(b.children) == 1:
                child = b.children[0]
                for m in of.get(child.index, ()):
                    back = Back(b.rule, (m,), b.entry, b.features, b.score)
                    if m.sem is None:
                        term = info = None
                    elif b.rule in (">T", "<T"):
                        term, info = out.made(sem.type_raise(m.sem, m.free), i, j), tc.raised(m.info)
                    else:
                        u = b.entry
                        term = out.made(sem.apply_unary(u.semantics, m.sem), i, j)
                        info = m.info if u.semantics is None else tc.combine("app<", u.type_info, m.info)
                    got = out.add(i, j, s_item.cat, term, info, back, m.free if term is not None else None)
                    _note(made, got, out, i, j, s_item.cat, term)
                continue
            lc, rc = b.children
            _, op = combine(b.rule, lc.cat, rc.cat)
            for li in of.get(lc.index, ()):
                for ri in of.get(rc.index, ()):
                    back = Back(b.rule, (li, ri), None, b.features, b.score)
                    if li.sem is None or ri.sem is None:
                        got = out.add(i, j, s_item.cat, None, None, back, frozenset(), None)
                        _note(made, got, out, i, j, s_item.cat, None)
                        continue
                    term, info, free, skey = out.combined(op, li, ri, i, j, fcache)
                    if info is None:
                        out.rejected += 1
                        continue
                    got = out.add(i, j, s_item.cat, term, info, back, free, skey)
                    _note(made, got, out, i, j, s_item.cat, term, skey)
        of[s_item.index] = list(made.values())
    return Chart(syn.tokens, lexicon, rules, out.cells, out.items, out.rejected)


def _note(made: dict, new, out, i, j, cat, term, skey=False):
    """Record the meaning item (new or existing) that a back was added to."""
    key = (cat, sem.key(term) if skey is False else skey)
    item = out.cells[(i, j)].get(key) if (i, j) in out.cells else None
    if item is not None:
        made[key] = item


# ============================================================================ the beam chart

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
    __slots__ = ("score", "counts")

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


def _beam_chart(lexicon, tokens: tuple, policy: ChartPolicy, weights, extra, rules) -> Chart:
    """CKY with a beam per span (see :class:`ChartPolicy`); ``chart.cell(0, n)`` lists the
    full-span items, best first."""
    from collections import Counter

    from ..logic import constant_counts
    n = len(tokens)
    target = policy.target
    limit = Counter() if target is None else constant_counts(target)
    w = weights.get
    skip_w = w(SKIP, -1.0)
    beam, typed, skip, max_items = policy.beam, policy.typed, policy.skip, policy.max_items
    unary = tuple(policy.unary) + tuple(getattr(lexicon, "unary", ()))   # the lexicon's too
    cells: dict[tuple[int, int], dict] = {}
    made = 0
    constrained = target is not None
    lex_counts: dict = {}
    skip_feats = ((SKIP, 1),)
    rule_feats = {u: ((("rule", u.name), 1),) for u in unary}

    def fits(counts) -> bool:
        for c, k in counts.items():
            if limit.get(c, 0) < k:
                return False
        return True

    longest = max(lexicon.longest, extra.longest if extra is not None else 1)
    for length in range(1, n + 1):
        for i in range(0, n - length + 1):
            j = i + length
            cell: dict = {}

            def add(cat, meaning, score, back, counts=None, _cell=cell, _i=i, _j=j):
                key = (cat, meaning)   # structural (hash-consed names make most merges)
                old = _cell.get(key)
                if old is None or score > old.score:
                    _cell[key] = BeamItem(cat, meaning, _i, _j, back, score, counts)

            if length <= longest:
                words = tokens[i:j]
                for lex in (lexicon, extra):
                    if lex is None:
                        continue
                    for e in lex.phrase(words):
                        counts = None
                        if constrained:
                            counts = lex_counts.get(e.semantics)
                            if counts is None:
                                counts = lex_counts[e.semantics] = dict(constant_counts(e.semantics))
                            if not fits(counts):
                                continue
                        feats = e.feats
                        score = 0.0
                        for f in feats:
                            score += w(f, 0.0)
                        add(e.category, e.semantics, score,
                            Back("lex", (), e, tuple((f, 1) for f in feats), score), counts)
            if skip and length > 1:
                for it in cells[(i + 1, j)].values():
                    add(it.cat, it.sem, it.score + skip_w, Back("skip", (it,), None, skip_feats, skip_w),
                        it.counts)
                for it in cells[(i, j - 1)].values():
                    add(it.cat, it.sem, it.score + skip_w, Back("skip", (it,), None, skip_feats, skip_w),
                        it.counts)
            for k in range(i + 1, j):
                left, right = cells[(i, k)], cells[(k, j)]
                if not left or not right:
                    continue
                lcats: dict = {}
                for it in left.values():
                    lcats.setdefault(it.cat, []).append(it)
                rcats: dict = {}
                for it in right.values():
                    rcats.setdefault(it.cat, []).append(it)
                for lc, litems in lcats.items():
                    for rc, ritems in rcats.items():
                        for rule, cat, op in combine_all(rules, lc, rc):
                            for a in litems:
                                for b in ritems:
                                    counts = None
                                    if constrained:   # upper bound: the sum of the parts
                                        ac = a.counts
                                        bad = False
                                        for c, k2 in b.counts.items():
                                            if limit.get(c, 0) < k2 + ac.get(c, 0):
                                                bad = True
                                                break
                                        if bad:
                                            continue
                                        counts = dict(ac)
                                        for c, k2 in b.counts.items():
                                            counts[c] = counts.get(c, 0) + k2
                                    made += 1
                                    try:   # meanings are closed: no name can be captured
                                        m = sem.combine(op, a.sem, b.sem, avoid=())
                                    except Exception:   # noqa: BLE001 - ill-formed meaning
                                        continue
                                    add(cat, m, a.score + b.score, Back(rule, (a, b), None, (), 0.0),
                                        counts)
                if made > max_items:
                    break
            for rule in unary:
                rw = w(("rule", rule.name), 0.0)
                for it in [it for it in cell.values() if it.cat == rule.source]:
                    try:
                        m = sem.apply_unary(rule.semantics, it.sem)
                    except Exception:   # noqa: BLE001 - ill-formed meaning
                        continue
                    add(rule.target, m, it.score + rw,
                        Back(rule.name, (it,), rule, rule_feats[rule], rw), it.counts)
            items = sorted(cell.values(), key=lambda it: -it.score)
            if typed is None:
                kept = items[:beam]
            else:
                kept = []
                for it in items:
                    if typed(it.sem):
                        kept.append(it)
                        if len(kept) == beam:
                            break
            cells[(i, j)] = {it.key: it for it in kept}
    return Chart(tokens, lexicon, tuple(rules), cells, [])
