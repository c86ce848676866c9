"""CKY over a packed chart: items are (span, category, meaning up to α-equivalence).

Each item keeps every way of deriving it (backpointers), so derivations whose β-normal
semantics are α-equivalent share one item: the chart is the packed forest over which
:mod:`.pccg` sums (SPEC eq. 6.5). Every new meaning is β-normalised and type checked
(:mod:`.typecheck`); an ill-typed combination is dropped. When one typing fits every entry of
the lexicon (:func:`.typecheck.consistent`: each atomic category and each name one type) no
combination can be ill-typed, and the chart checks none (``typecheck=True`` checks anyway;
the same items either way). An item's meanings are told apart by their terms, and by α-keys
only once two different terms meet (:func:`meaning_key`). Type raising is triggered by a
neighbour (see :mod:`.combinators`); declared unary rules close each cell.

No memo a parse fills is needed for the next: the tables of category codes, combinations
and type raising and each entry's facts are kept across parses for speed (a corpus repeats
categories), and :func:`clear_caches` empties them (``benchmarks/bench_ccg.py`` times its
headline so).

Two passes: CKY over categories alone (any sentence length, O(n³) cell pairs), then meanings
bottom-up for the category items that take part in a complete parse; items that cannot reach
a complete parse contribute nothing to any probability, so they get no meaning
(``prune=False`` computes them all).

**Normal form.** When the lexicon gives meanings, the chart builds only *normal-form*
derivations (Eisner 1996): the result of a forward composition ``>B`` is never the primary
(left) functor of ``>`` or ``>B``, and the result of ``<B`` never the primary (right) functor
of ``<`` or ``<B``. ``(f >B g) > a`` is then built only as ``f > (g > a)``, ``(f >B g) >B h``
only as ``f >B (g >B h)``: the same category and, after β-reduction, the same meaning, so the
set of (category, meaning) items at every root is unchanged (checked by
``tests/ccg/test_chart_normal_form.py`` against the unconstrained chart and NLTK's). Crossed
composition is left unconstrained: with slash modes, its right-branching alternative can need
a crossing that a ``.`` mode forbids. To honour the constraint the chart keeps an item made by
``>B`` (or ``<B``) apart from an equal item made otherwise (the third part of
:attr:`Item.key`). The probabilistic model (:mod:`.pccg`) therefore sums over normal-form
derivations, the standard choice: a composition chain counts once, not once per bracketing.
Type raising keeps its spurious twin (``a >T`` applied to ``v`` beside ``v`` applied backward
to ``a``): both are built (that meaning is computed and type checked once). A chart without
meanings (no entry has one, NLTK-style syntax-only lexicons) keeps every derivation: there
a derivation *is* the result. ``normal_form=`` of :func:`build_chart` overrides the choice.

Bounds (``ResourceLimitError``, raised as soon as one is passed): ``max_items`` chart items in
either pass, and ``max_nodes`` λ-term nodes over all the meanings the chart makes (each
combination's β-normal form, unary and type-raised meanings, counted once when made). The
node bound is the one that grows with ambiguity: an ambiguous sentence has one meaning per
bracketing in each cell, each as long as its span, so memory and time follow the nodes (about
400 bytes and a few microseconds each), not the item count.

A multi-word entry (``"new york" := NP``) is a lexical item over its whole span; a token that
only such an entry covers needs no entry of its own.

One CKY loop (:func:`_fill`) fills both kinds of chart; a fill policy supplies what differs.
The exact chart's first pass (:class:`_Categories`) is one policy; the *beam* chart of
:mod:`.beam` (when a :class:`.beam.ChartPolicy` sets ``beam``: the on-line learner's) is the
other.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import CCGParseError, ResourceLimitError
from . import semantics as sem
from . import typecheck as tc
from .category import substitute, unify
from .combinators import (
    BINARY_RULES,
    combinations,
    expand_rules,
    intern,
    raised_against,
)
from .lexicon import Lexicon

if TYPE_CHECKING:
    from .beam import ChartPolicy

__all__ = ["Item", "Back", "Chart", "build_chart", "tokenize", "meaning_key", "cell_order",
           "clear_caches", "UnknownTokenError",
           "MAX_ITEMS", "MAX_NODES"]


class UnknownTokenError(CCGParseError):
    """A token with no lexical entry (none written, generated or generalised) and inside no
    multi-word entry: ``token``, at ``index`` of the parsed tokens (``mirror parse`` turns the
    index into the column of the token on its input line)."""

    def __init__(self, message: str, *, token: str | None = None, index: int | None = None, **kw):
        self.token = token
        self.index = index
        super().__init__(message, **kw)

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
    """A chart item: a category with a meaning over the span [start, end). ``key`` is
    ``(category, meaning key, normal-form tag)`` (the tag: 1 when made by ``>B``, 2 by
    ``<B``, else 0; see the module docstring); a meaning item of the exact chart has
    :data:`UNKEYED` for its meaning key until :func:`meaning_key` computes it."""

    __slots__ = ("cat", "sem", "key", "start", "end", "backs", "index", "info", "free")

    def __init__(self, cat, term, key, start, end, index, info=None, free=frozenset()):
        self.cat = cat
        self.sem = term
        self.info = info
        self.free = free
        self.key = key
        self.start = start
        self.end = end
        self.backs: list = []
        self.index = index

    def __repr__(self):
        return f"Item({self.start},{self.end} {self.cat} : {self.sem})"


@dataclass
class Chart:
    """The packed chart of one token sequence (``cells[(i, j)]``: key → Item). ``ordered``:
    ``items`` are in dependency order (children before parents), as the meaning pass makes
    them."""
    tokens: tuple[str, ...]
    lexicon: Lexicon
    rules: tuple[str, ...]
    cells: dict
    items: list
    rejected: int = 0
    ordered: bool = False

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


# ============================================================================ the one CKY loop

def _fill(n: int, policy) -> None:
    """CKY over ``n`` tokens, shortest spans first: each span gets its lexical items
    (``policy.open``), the combinations of its split points (``policy.combine``: the pairs of
    cells (i, k), (k, j)), then ``policy.close`` (unary rules; the beam's cut)."""
    for length in range(1, n + 1):
        for i in range(n - length + 1):
            j = i + length
            policy.open(i, j)
            policy.combine(i, j)
            policy.close(i, j)


def _too_many(max_items: int, tokens) -> ResourceLimitError:
    return ResourceLimitError(f"chart exceeds {max_items} items for {len(tokens)} tokens; "
                              f"restrict the combinators or raise max_items")


#: The meaning-key place of a meaning item's ``key`` until :func:`meaning_key` computes it.
UNKEYED = object()

#: Normal form: the tag of an item made by a rule (Eisner's: forward and backward composition).
_NF_TAG = {">B": 1, "<B": 2}


#: Codes of (category, normal-form tag) pairs, shared by all charts: ``(cat, tag) -> int``
#: (categories are values; equal ones share a code). The category pass keys its tables by them.
_CODES: dict = {}
#: Per (binary rules, normal form): ``lcode << 32 | rcode`` -> the combinations of an item of
#: code ``lcode`` with one of ``rcode`` (see ``_Categories._combos``). Grammar-level facts, kept.
_COMBOS: dict = {}
#: ``atom code << 32 | other code`` -> the atom raised against the other category (and its
#: code) or None (codes of tag 0); the same for both raising rules (``raised_against``).
_RAISES: dict = {}
_MISS = object()


def _code(cat, tag: int = 0) -> int:
    key = (cat, tag)
    code = _CODES.get(key)
    if code is None:
        code = _CODES[key] = len(_CODES)
    return code


_ENTRY_CODES: dict = {}   # id(entry) -> (entry, (its category interned, the code of it))


def _entry_code(e) -> tuple:
    """``(category, code)`` of a lexical entry: its category interned
    (:func:`.combinators.intern`: the chart's equal categories are one object) and the code."""
    hit = _ENTRY_CODES.get(id(e))
    if hit is not None and hit[0] is e:
        return hit[1]
    if len(_ENTRY_CODES) >= 100_000:
        _ENTRY_CODES.clear()
    cat = intern(e.category)
    got = (cat, _code(cat, 0))
    _ENTRY_CODES[id(e)] = (e, got)
    return got


class _Categories:
    """The fill policy of the exact chart's first pass: categories only, every derivation in
    normal form (``normal_form``) or all of them. A back is ``(rule, children, x)``: ``x`` the
    entry of a lexical or unary back, the semantic operation of a binary one.

    Each item has the code of its (category, tag) (:data:`_CODES`); what two codes combine
    into and what a category raises to against another are grammar-level tables
    (:data:`_COMBOS`, :data:`_RAISES`), so a pair of cells costs a table look-up per pair of
    items. Each span keeps its items with their codes (``seq``, its backward functors
    ``bseq``), and under raising rules its atomic items and its distinct categories of two or
    more arguments (those that trigger raising), updated as items are added (type raising adds
    to closed cells)."""

    def __init__(self, lexicon: Lexicon, tokens, rules, max_items, normal_form=None):
        self.lex = lexicon
        self.tokens = tokens
        self.rules = rules
        self.binary = tuple(r for r in rules if r in BINARY_RULES)
        self.fwd_raise = ">T" in rules
        self.bwd_raise = "<T" in rules
        self.raising = self.fwd_raise or self.bwd_raise
        self.max_items = max_items
        self.cells: dict = {}           # span -> {code: Item}
        self.seq: dict = {}             # span -> [(item, code, forward)] in the cell's order
        self.bseq: dict = {}            # span -> those of seq with a backward functor category
        self.atoms: dict = {}           # span -> [(item, category code)] of atomic category
        self.dcats: dict = {}           # span -> [(category, category code)], distinct, in order,
        #                                 of the categories that can trigger raising (two or
        #                                 more arguments: raised_against is None for the others)
        self.dseen: set = set()         # (span, category code) in dcats
        self.items: list = []
        self.raised_done: set = set()
        self.pairs: dict = {}           # (left, right category) -> their combinations
        self.ends: list = [[] for _ in range(len(tokens) + 1)]   # i -> ends of the cells (i, k)
        self.entries = self._lexical_entries()
        if normal_form is None:         # normal form when there are meanings to keep
            normal_form = any(e.semantics is not None for es in self.entries.values() for e in es)
        self.normal_form = normal_form
        self.tag = _NF_TAG if normal_form else {}
        table = (self.binary, bool(normal_form))
        got = _COMBOS.get(table)
        if got is None:
            if len(_COMBOS) >= 64:
                _COMBOS.clear()
            got = _COMBOS[table] = {}
        self.table = got

    def _lexical_entries(self) -> dict:
        """span -> the entries over it; an unknown token not inside a multi-word entry raises
        :class:`UnknownTokenError` (a ``CCGParseError``) naming its index."""
        n = len(self.tokens)
        out: dict = {}
        covered: set = set()     # tokens inside a multi-word entry
        for length in range(2, min(n, self.lex.longest) + 1):
            for i in range(n - length + 1):
                found = self.lex.phrase(self.tokens[i:i + length])
                if found:
                    out[(i, i + length)] = found
                    covered.update(range(i, i + length))
        for i, tok in enumerate(self.tokens):
            try:
                out[(i, i + 1)] = self.lex.lookup(tok)
            except CCGParseError as exc:
                if i in covered:
                    continue
                raise UnknownTokenError(exc.message, token=tok, index=i) from None
        return out

    def add(self, i, j, cat, back, tag=0, code=None) -> Item | None:
        """Add a back to the item (span, category, tag); the item when it is new. ``code``:
        that of (cat, tag) when the caller knows it."""
        if code is None:
            code = _code(cat, tag)
        span = (i, j)
        cell = self.cells.get(span)
        if cell is None:
            cell = self.cells[span] = {}
            self.seq[span] = []
            self.bseq[span] = []
            self.atoms[span] = []
            self.dcats[span] = []
            self.ends[i].append(j)      # (cells starting at i are made in order of their end)
        item = cell.get(code)
        if item is None:
            if len(self.items) >= self.max_items:
                raise _too_many(self.max_items, self.tokens)
            item = cell[code] = Item(cat, None, (cat, None, tag), i, j, len(self.items))
            self.items.append(item)
            item.backs.append(back)
            if cat.is_functor:
                if cat.slash == "/":
                    self.seq[span].append((item, code, True))
                else:
                    got = (item, code, False)
                    self.seq[span].append(got)
                    self.bseq[span].append(got)
            else:
                self.seq[span].append((item, code, False))
            if self.raising:
                if cat.is_atom:
                    self.atoms[span].append((item, code if tag == 0 else _code(cat, 0)))
                elif cat.is_functor and cat.result.is_functor:   # (can trigger raising)
                    ccode = code if tag == 0 else _code(cat, 0)
                    seen = self.dseen
                    if (span, ccode) not in seen:
                        seen.add((span, ccode))
                        self.dcats[span].append((cat, ccode))
            return item
        item.backs.append(back)
        return None

    # -------------------------------------------------------------- the policy
    def open(self, i, j):
        entries = self.entries.get((i, j))
        if entries:
            seen: set = set()
            for e in entries:
                if id(e) not in seen:
                    seen.add(id(e))
                    cat, code = _entry_code(e)
                    self.add(i, j, cat, ("lex", (), e), 0, code)

    def close(self, i, j):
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
                existing = cell.get(_code(target, 0))
                if existing is not None and (existing is item or self._reaches(item, existing)):
                    continue  # would make a unary cycle
                new = self.add(i, j, target, (u.name, (item,), u))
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
                kids = b[1]
                if len(kids) == 1 and kids[0].start == src.start and kids[0].end == src.end:
                    stack.append(kids[0])
        return False

    def _raise(self, rule, atoms, others, span):
        """Raise each atomic item of ``span`` against each category of its neighbour."""
        table = _RAISES
        done = self.raised_done
        for it, acode in atoms:
            base = acode << 32
            for ocat, ocode in others:
                got = table.get(base | ocode, _MISS)
                if got is _MISS:
                    raised = raised_against(it.cat, ocat)
                    got = table[base | ocode] = (None if raised is None
                                                 else (raised, _code(raised, 0)))
                if got is not None:
                    mk = (it.index, got[1], rule)
                    if mk not in done:
                        done.add(mk)
                        self.add(span[0], span[1], got[0], (rule, (it,), None), 0, got[1])

    def _combos(self, lcat, ltag, rcat, rtag) -> tuple:
        """``(rule, result, the result's tag, semantic operation, the result's code)`` for each
        rule combining an item of ``lcat`` made with tag ``ltag`` and one of ``rcat`` with
        ``rtag`` (normal form)."""
        tag = self.tag
        out = []
        pair = (lcat, rcat)             # (the same categories under other tags: one answer)
        made = self.pairs.get(pair)
        if made is None:
            made = self.pairs[pair] = combinations(self.binary, lcat, rcat)
        for rule, cat, op in made:
            if tag and ((ltag == 1 and rule in _FWD_PRIMARY) or (rtag == 2 and rule in _BWD_PRIMARY)):
                continue
            t = tag.get(rule, 0)
            out.append((rule, cat, t, op, _code(cat, t)))
        return tuple(out)

    def combine(self, i, j):
        """Every pair of filled cells (i, k), (k, j): type raising triggered across the split,
        then each pair of items by the table of their codes. Every binary rule needs a forward
        functor on the left or a backward one on the right, so a left item that is not a
        forward functor meets only the right cell's backward functors (``bseq``; the pairs
        skipped combine into nothing, and the order of those made is unchanged)."""
        seq, bseq, add, table = self.seq, self.bseq, self.add, self.table
        fwd, bwd = self.fwd_raise, self.bwd_raise
        atoms, dcats = self.atoms, self.dcats
        for k in self.ends[i]:          # (increasing: cells from i are made shortest first)
            if k >= j:
                break
            rspan = (k, j)
            rseq = seq.get(rspan)
            if rseq is None:
                continue
            lspan = (i, k)
            if fwd:
                got = atoms[lspan]
                if got and dcats[rspan]:
                    self._raise(">T", got, dcats[rspan], lspan)
            if bwd:
                got = atoms[rspan]
                if got and dcats[lspan]:
                    self._raise("<T", got, dcats[lspan], rspan)
            rback = bseq[rspan]
            for li, lc, lfwd in seq[lspan]:   # (the cells of a pair do not change meanwhile)
                base = lc << 32
                for ri, rc, _ in (rseq if lfwd else rback):
                    got = table.get(base | rc)
                    if got is None:
                        got = table[base | rc] = self._combos(li.cat, li.key[2], ri.cat,
                                                              ri.key[2])
                    for rule, cat, t, op, code in got:
                        add(i, j, cat, (rule, (li, ri), op), t, code)

    def run(self) -> Chart:
        _fill(len(self.tokens), self)
        return Chart(self.tokens, self.lex, self.rules, self.cells, self.items)


_FWD_PRIMARY = frozenset((">", ">B"))
_BWD_PRIMARY = frozenset(("<", "<B"))


def build_chart(lexicon: Lexicon, tokens_or_text, *, rules=None, max_items: int = MAX_ITEMS,
                prune: bool = True, max_nodes: int = MAX_NODES, policy: ChartPolicy | None = None,
                weights=None, extra=None, normal_form: bool | None = None,
                typecheck: bool | None = None) -> Chart:
    """Fill the chart for a token sequence (``rules`` overrides the lexicon's).

    Without a ``policy`` (or one without a beam): the exact packed chart, in two passes: CKY
    over categories (the syntactic chart), then meanings, bottom-up, for the category items
    that belong to a complete parse (all of them with ``prune=False``). ``ResourceLimitError``
    when either pass makes more than ``max_items`` items or the meanings made have more than
    ``max_nodes`` λ-term nodes in all (see the module docstring). ``normal_form``: build only
    normal-form derivations (default: when some entry has a meaning; see the module
    docstring). ``typecheck``: type check every combination of meanings (default: unless the
    lexicon has one typing for all its entries and the sentence uses only those,
    :func:`.typecheck.consistent`, where no combination can fail).

    With ``policy.beam``: the beam chart (:class:`ChartPolicy`), scored by ``weights`` (feature
    → weight) over the entries of ``lexicon`` and ``extra`` (more entries for this sentence)."""
    if policy is not None and policy.beam is not None:
        from .beam import _Beam
        return _Beam(lexicon, tuple(tokens_or_text), policy, weights or {}, extra,
                     lexicon.rules if rules is None else expand_rules(rules)).run()
    tokens = tokenize(tokens_or_text)
    active = lexicon.rules if rules is None else expand_rules(rules)
    first = _Categories(lexicon, tokens, active, max_items, normal_form)
    syn = first.run()
    if typecheck is None:
        typecheck = not _typed_once(lexicon, first.entries)
    return _Meanings(syn, lexicon, active, max_items, max_nodes, typecheck).run(prune)


#: Per lexicon's entries, unary rules and atom types (by identity, holding them: a lexicon
#: made by ``with_generalize`` or ``with_rules`` shares them): whether one typing fits all
#: its entries (:func:`.typecheck.consistent`) and the ids of its entries. A fact of the
#: lexicon alone (the same for every sentence), computed on its first parse.
_TYPED: dict = {}


def _typed_once(lexicon: Lexicon, entries: dict) -> bool:
    """Whether the combinations of a chart over ``entries`` (span -> lexical entries) need no
    type check: the lexicon has one typing for all its entries and the chart uses only
    those (an entry a generator made for an unknown word is not covered)."""
    parts = (lexicon.entries, lexicon.unary, lexicon.atom_types)
    key = tuple(map(id, parts))
    hit = _TYPED.get(key)
    if hit is None or any(a is not b for a, b in zip(hit[0], parts)):
        if len(_TYPED) >= 8:        # (a learner makes lexicon after lexicon: keep few)
            _TYPED.clear()
        ok = tc.consistent(lexicon.entries, lexicon.unary, lexicon.types)
        hit = _TYPED[key] = (parts, ok, frozenset(map(id, lexicon.entries)))
    if not hit[1]:
        return False
    ids = hit[2]
    return all(id(e) in ids for es in entries.values() for e in es)


def clear_caches() -> None:
    """Empty every memo the exact chart keeps across parses and fills from the sentences it
    parses (category codes and combinations, type raising, each entry's facts, and the
    category-level memos of :mod:`.combinators` and :mod:`.category`), so that the next parse
    computes them again, as on a sentence never seen. Kept: :data:`_TYPED`, a fact of each
    lexicon alone. For benchmarks (``benchmarks/bench_ccg.py`` times its headline row so)."""
    from . import category, combinators
    _CODES.clear()
    _COMBOS.clear()
    _RAISES.clear()
    _ENTRY_CODES.clear()
    _LEXICAL.clear()
    tc._GROUND.clear()
    combinators.combine_all.cache_clear()
    combinators._INTERNED.clear()
    category._match_ground.cache_clear()


class _Meanings:
    """The second pass: the meaning items of the category items (those of a complete parse
    when pruning), children before parents, each back of a category item giving the backs of
    its meaning items. Meaning items are made in dependency order (``Chart.ordered``).

    Each combination of two meanings is made once per chart (memoised by the two terms, and
    their infos when type checking). ``check``: type check every combination (False when the
    lexicon has one typing for all its entries, :func:`.typecheck.consistent`: no combination
    can fail, and items carry no info). A category item's meanings are told apart by their
    terms; α-keys are computed only when an item meets two different terms (or for the roots,
    see :func:`meaning_key`)."""

    def __init__(self, syn: Chart, lexicon: Lexicon, rules, max_items: int, max_nodes: int,
                 check: bool = True):
        self.syn = syn
        self.lex = lexicon
        self.rules = rules
        self.max_items = max_items
        self.max_nodes = max_nodes
        self.check = check
        self.nodes = 0
        self.cells: dict = {}
        self.items: list = []
        self.memo: dict = {}        # (op, left term, right term[, infos]) -> (term, info, free)
        self.fcache: dict = {}      # free names of subterms, for substitution
        self.rejected = 0

    def made(self, term, i, j):
        """Count a meaning just made for span [i, j) against the node bound."""
        if term is None:
            return term
        self.nodes += term._size
        if self.nodes > self.max_nodes:
            raise ResourceLimitError(
                f"chart meanings exceed {self.max_nodes:,} λ-term nodes for {len(self.syn.tokens)} "
                f"tokens (at tokens {i + 1}-{j}): the sentence is too ambiguous; parse a shorter "
                f"one, restrict the combinators or raise max_nodes")
        return term

    def combined(self, op, li, ri, i, j):
        """The meaning of ``li`` and ``ri`` combined by ``op`` over [i, j), memoised:
        ``(term, info, free names)``; ``term`` None when ill-typed."""
        if self.check:
            mk = (op, li.sem, ri.sem, id(li.info), id(ri.info))
        else:
            mk = (op, li.sem, ri.sem)
        got = self.memo.get(mk)
        if got is None:
            free = li.free | ri.free
            if self.check:
                info = tc.combine(op, li.info, ri.info)
                if info is None:
                    got = self.memo[mk] = (None, None, free, li.info, ri.info)
                    return got
            else:
                info = None
            term = self.made(sem.combine(op, li.sem, ri.sem, free, self.fcache), i, j)
            got = self.memo[mk] = (term, info, free, li.info, ri.info)   # (holds the infos)
        return got

    def _apply_raised(self, op, li, ri, i, j):
        """``(λF.F(a))(g)`` is ``g(a)``: a raised item applied is computed (and type checked)
        as the backward (forward) application of its argument to the item it raised."""
        if op == "app<" and li.backs[0].rule == ">T":
            return self.combined("app>", li.backs[0].children[0], ri, i, j)
        if op == "app>" and ri.backs[0].rule == "<T":
            return self.combined("app<", li, ri.backs[0].children[0], i, j)
        return self.combined(op, li, ri, i, j)

    def run(self, prune: bool) -> Chart:
        syn = self.syn
        if prune:
            keep: set = set()
            stack = list(syn.roots())
            while stack:
                it = stack.pop()
                if it.index in keep:
                    continue
                keep.add(it.index)
                for b in it.backs:
                    stack.extend(b[1])
        else:
            keep = None
        n = len(syn.tokens)
        rw = self.lex.rule_weight
        of: dict = {}            # category item index -> its meaning items
        cells = syn.cells
        unary = bool(self.lex.unary)
        for length in range(1, n + 1):
            for i in range(n - length + 1):
                j = i + length
                cell = cells.get((i, j))
                if not cell:
                    continue
                order = cell.values()
                if unary and len(cell) > 1:     # (a unary source made after its target)
                    order = cell_order(list(order), _tuple_children)
                for s_item in order:
                    if keep is None or s_item.index in keep:
                        of[s_item.index] = self._item(s_item, of, rw, i, j)
        return Chart(syn.tokens, self.lex, self.rules, self.cells, self.items, self.rejected,
                     ordered=True)

    def _item(self, s_item, of, rw, i, j) -> list:
        """The meaning items of ``s_item``: its backs' meanings, equal terms one item, α-equal
        ones one item (keys made once two different terms meet)."""
        out: list = []
        by_term: dict = {}          # term -> its item
        by_key: dict | None = None  # α-key -> item, once there are two terms
        cat, tag = s_item.cat, s_item.key[2]
        span = (i, j)
        check = self.check

        def put(term, info, free, back):
            nonlocal by_key
            item = by_term.get(term)
            if item is None:
                if out:
                    if by_key is None:
                        by_key = {meaning_key(x): x for x in out}
                    k = sem.key(term)
                    item = by_key.get(k)
                else:
                    k = None
                if item is None:
                    if len(self.items) >= self.max_items:
                        raise _too_many(self.max_items, self.syn.tokens)
                    if k is None:
                        item = Item(cat, term, (cat, UNKEYED, tag), i, j, len(self.items),
                                    info, free)
                    else:
                        item = Item(cat, term, (cat, k, tag), i, j, len(self.items), info, free)
                        by_key[k] = item
                    self.items.append(item)
                    cell = self.cells.get(span)
                    if cell is None:
                        cell = self.cells[span] = {}
                    cell[item.index] = item
                    out.append(item)
                by_term[term] = item
            item.backs.append(back)

        for rule, children, entry in s_item.backs:
            if rule == "lex":
                e = entry
                free, feats, fpairs = _lexical(e)
                if fpairs:          # (the free names of its subterms, for substitution)
                    self.fcache.update(fpairs)
                put(e.semantics, e.type_info if check else None, free,
                    Back("lex", (), e, feats, e.weight))
                continue
            if len(children) == 1:
                feats = ((("rule", rule), 1),)
                score = rw.get(rule, 0.0 if entry is None else entry.weight)
                for m in of.get(children[0].index, ()):
                    back = Back(rule, (m,), entry, feats, score)
                    if m.sem is None:
                        put(None, None, frozenset(), back)
                        continue
                    if entry is None:       # type raising
                        term = self.made(sem.type_raise(m.sem, m.free), i, j)
                        info = tc.raised(m.info) if check else None
                    else:
                        term = self.made(sem.apply_unary(entry.semantics, m.sem), i, j)
                        if not check or entry.semantics is None:
                            info = m.info
                        else:
                            info = tc.combine("app<", entry.type_info, m.info)
                            if info is None:
                                self.rejected += 1
                                continue
                    put(term, info, m.free, back)
                continue
            lc, rc = children
            op = entry                      # (a binary back holds its semantic operation)
            feats = ((("rule", rule), 1),)
            score = rw.get(rule, 0.0)
            raised = ((op == "app<" and any(b[0] == ">T" for b in lc.backs))
                      or (op == "app>" and any(b[0] == "<T" for b in rc.backs)))
            rights = of.get(rc.index, ())
            for li in of.get(lc.index, ()):
                for ri in rights:
                    back = Back(rule, (li, ri), None, feats, score)
                    if li.sem is None or ri.sem is None:
                        put(None, None, frozenset(), back)
                        continue
                    if raised:
                        term, info, free = self._apply_raised(op, li, ri, i, j)[:3]
                    else:
                        term, info, free = self.combined(op, li, ri, i, j)[:3]
                    if term is None:
                        self.rejected += 1
                        continue
                    put(term, info, free, back)
        return out


def cell_order(items: list, children=lambda b: b.children) -> list:
    """Items of one span in dependency order: by index, but each after its children in the
    span (a unary rule's source can be made after an equal target already there, which then
    gets a back from it). ``children(back)``: a back's children (a category item's back is
    a tuple, ``back[1]``)."""
    span_ids = {it.index for it in items}
    done: set = set()
    out: list = []
    for root in sorted(items, key=lambda it: it.index):
        if root.index in done:
            continue
        stack = [(root, False)]
        while stack:
            it, expanded = stack.pop()
            if it.index in done:
                continue
            if expanded:
                done.add(it.index)
                out.append(it)
                continue
            stack.append((it, True))
            for b in it.backs:
                for c in children(b):
                    if c.index in span_ids and c.index not in done:
                        stack.append((c, False))
    return out


def _tuple_children(b):
    return b[1]


def meaning_key(item: Item):
    """The α-key of a meaning item of an exact chart (computed on first use, then kept in
    ``item.key``: ``(category, key, normal-form tag)``)."""
    k = item.key
    if k[1] is UNKEYED:
        got = sem.key(item.sem)
        item.key = (k[0], got, k[2])
        return got
    return k[1]


_LEXICAL: dict = {}


def _lexical(e) -> tuple:
    """A lexical entry's free names, features and the free names of its meaning's subterms
    (entries of a substitution cache, :func:`.semantics.beta_apply`): facts of the entry, kept
    across parses (keyed by the entry object, which the memo holds; :func:`clear_caches`)."""
    hit = _LEXICAL.get(id(e))
    if hit is not None and hit[0] is e:
        return hit[1]
    fcache: dict = {}
    free = frozenset() if e.semantics is None else sem._free(e.semantics, fcache)
    got = (free, tuple((f, 1) for f in e.feats), tuple(fcache.items()))
    if len(_LEXICAL) >= 20_000:
        _LEXICAL.clear()
    _LEXICAL[id(e)] = (e, got)
    return got
