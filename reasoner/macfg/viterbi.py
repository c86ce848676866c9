"""The probabilistic MACFG parser of SPEC §3: exact Viterbi CKY in log space, 1-best and k-best.

A sentence is a sequence of ``Position``s. A slot position (``@left_grasp``) carries a belief
over labels, and a rule ``X -> @slot`` covers it with each label's belief as the rule
probability; a literal position (``'LeftHand'``) is matched by rules ``X -> 'LeftHand' [p]``.
A tree's probability is the product of its rule probabilities and beliefs, which is what NLTK's
``ViterbiParser`` reports for the equivalent PCFG (see ``nltk_equivalent``).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

from ..errors import MACFGError, ResourceLimitError, ValidationError
from ..observations import Belief, RobotGrasp, VisualSentence, parse_robot_grasp
from .grammar import PMACFG, Grammar
from .tree import Tree

__all__ = [
    "MAX_POSITIONS",
    "Parse",
    "Position",
    "ViterbiParser",
    "from_nltk_tree",
    "kbest_parse",
    "nltk_equivalent",
    "sentence_positions",
    "viterbi_parse",
]

MAX_POSITIONS = 256
_CODES = frozenset(g.code for g in RobotGrasp)
_NEG = -math.inf


@dataclass(frozen=True)
class Position:
    """One token position: a belief over labels, read by rules ``X -> @slot`` (``slot`` set) or
    ``X -> 'label'`` (``slot`` is None)."""
    belief: Belief
    slot: str | None = None

    @classmethod
    def word(cls, word: str) -> Position:
        return cls(Belief.certain(word))

    @classmethod
    def _make(cls, belief: Belief, slot: str | None) -> Position:
        """``Position(belief, slot)`` for arguments known to be right, without the frozen
        dataclass's ``__init__`` (one per slot of every sentence parsed)."""
        pos = object.__new__(cls)
        object.__setattr__(pos, "belief", belief)
        object.__setattr__(pos, "slot", slot)
        return pos


@dataclass(frozen=True)
class Parse:
    """A parse tree with its natural-log probability."""
    tree: Tree
    log_probability: float

    @property
    def probability(self) -> float:
        return math.exp(self.log_probability)

    @classmethod
    def _make(cls, tree: Tree, log_probability: float) -> Parse:
        """``Parse(tree, log_probability)`` without the frozen dataclass's ``__init__`` (one per
        sentence of ``mirror commands``)."""
        parse = object.__new__(cls)
        object.__setattr__(parse, "tree", tree)
        object.__setattr__(parse, "log_probability", log_probability)
        return parse

    def __str__(self) -> str:
        return f"{self.tree.to_penn()}  p={self.probability:.6g}"


def _grasp_belief(b: Belief) -> Belief:
    """A grasp belief with every label as the 6-type short code (masses of synonyms summed)."""
    if _CODES.issuperset(b.p):
        return b
    out: dict[str, float] = {}
    for label, mass in b.p.items():
        code = parse_robot_grasp(label).code
        out[code] = out.get(code, 0.0) + mass
    return Belief(out)


def sentence_positions(sentence: VisualSentence, grammar: Grammar | None = None,
                       _literals: dict | None = None) -> tuple[Position, ...]:
    """The token positions of a visual sentence by the grammar's ``sentence`` layout.

    Grasp slots (names ending in ``grasp``) accept the 6-type short codes (``PoS``, ``PrL``,
    ``Rest``) and the data model's names, and are normalised to the short codes.
    """
    grammar = grammar or PMACFG()
    if not grammar.sentence:
        raise MACFGError("the grammar has no 'sentence' layout for visual sentences")
    out = []
    for sym in grammar.sentence:
        if sym.kind == "terminal":
            out.append(_literals[sym.name] if _literals and sym.name in _literals else Position.word(sym.name))
            continue
        belief = getattr(sentence, sym.name, None)
        if not isinstance(belief, Belief):
            raise MACFGError(f"the grammar's sentence position @{sym.name} is not a belief of a visual sentence")
        if sym.name.endswith("grasp"):
            try:
                belief = _grasp_belief(belief)
            except ValidationError as exc:
                raise ValidationError(f"{sym.name}: {exc.message}") from None
        out.append(Position._make(belief, sym.name))
    return tuple(out)


class ViterbiParser:
    """Exact Viterbi CKY over a probabilistic grammar's binary and lexical rules."""

    def __init__(self, grammar: Grammar | None = None):
        grammar = grammar or PMACFG()
        if not grammar.probabilistic:
            raise MACFGError("the Viterbi parser needs a probabilistic grammar (rules with [p])")
        self.grammar = grammar
        self._slot_rules: dict[str, list[str]] = {}
        self._word_rules: dict[str, list[tuple[str, float]]] = {}
        for r in grammar.lexical:
            sym = r.rhs[0]
            if sym.kind == "slot":
                self._slot_rules.setdefault(sym.name, []).append(r.lhs)
            else:
                self._word_rules.setdefault(sym.name, []).append((r.lhs, math.log(r.prob)))
        by_left: dict[str, list[tuple[str, str, float]]] = {}
        for r in grammar.binary:
            by_left.setdefault(r.rhs[0].name, []).append((r.rhs[1].name, r.lhs, math.log(r.prob)))
        self._by_left = by_left
        self._literals = {s.name: Position.word(s.name) for s in grammar.sentence if s.kind == "terminal"}
        # the 1-best lexical cells of those literal positions, the same for every sentence (keyed
        # by the position's id: the parser holds the positions, so no other object has their id)
        self._literal_cells = {id(pos): {lhs: entries[0] for lhs, entries in self._lexical(pos, 1).items()}
                               for pos in self._literals.values()}
        self._templates: dict[tuple, tuple | None] = {}   # by layout: see _layout_template
        # the sentence layout as (literal position, or a visual sentence's belief field and
        # whether it is a grasp slot), when every slot names a belief field (else None: then
        # sentence_positions says what is wrong, sentence by sentence)
        fields = {name for name, f in VisualSentence.model_fields.items() if f.annotation in (Belief, "Belief")}
        self._layout = (tuple((self._literals[s.name], None, False) if s.kind == "terminal"
                              else (None, s.name, s.name.endswith("grasp")) for s in grammar.sentence)
                        if grammar.sentence and all(s.kind == "terminal" or s.name in fields for s in grammar.sentence)
                        else None)
        # the layout's one derivation when the layout has one (``_layout_template``; found on the
        # first visual sentence parsed, False until then): the 1-best parse of a visual sentence
        # is then read off its beliefs (``_visual1``)
        self._visual_template = False if self._layout is not None and len(self._layout) <= MAX_POSITIONS else None

    def positions(self, sentence) -> tuple[Position, ...]:
        if isinstance(sentence, VisualSentence):
            if self._layout is None:
                return sentence_positions(sentence, self.grammar, self._literals)
            # sentence_positions by the layout read once: each field a Belief (the model's type)
            state, make, out = sentence.__dict__, Position._make, []
            for literal, name, grasp in self._layout:
                if literal is not None:
                    out.append(literal)
                elif grasp:
                    belief = state[name]
                    if not _CODES.issuperset(belief.p):
                        return sentence_positions(sentence, self.grammar, self._literals)   # synonyms, or its error
                    out.append(make(belief, name))
                else:
                    out.append(make(state[name], name))
            return tuple(out)
        out = tuple(Position.word(p) if isinstance(p, str) else p for p in sentence)
        if not all(isinstance(p, Position) for p in out):
            raise MACFGError("a sentence is a VisualSentence or a sequence of Positions / words")
        return out

    def _lexical(self, pos: Position, k: int) -> dict[str, list[tuple[float, object]]]:
        cell: dict[str, list[tuple[float, object]]] = {}
        if pos.slot is not None:
            labels = pos.belief.top(k) if k > 1 else [max(pos.belief.p.items(), key=_mass)]
            for lhs in self._slot_rules.get(pos.slot, ()):
                cell[lhs] = [(math.log(m), w) for w, m in labels if m > 0]
        else:
            for w, m in pos.belief.p.items():
                if m <= 0:
                    continue
                for lhs, lp in self._word_rules.get(w, ()):
                    cell.setdefault(lhs, []).append((lp + math.log(m), w))
            for lhs in cell:
                cell[lhs] = _best(cell[lhs], k)
        return {lhs: v for lhs, v in cell.items() if v}

    def parse(self, sentence, k: int = 1, beam: float | None = None) -> list[Parse]:
        """The k most likely trees, most likely first (empty when the grammar has none).

        Ties keep the derivation found first (shorter left parts first, rules in file order).
        ``beam`` (a log-probability margin) prunes each chart cell; ``None`` is exact.
        """
        if k == 1 and beam is None and self._visual_template and type(sentence) is VisualSentence:
            parses = self._visual1(sentence)
            if parses is not None:
                return parses
        positions = self.positions(sentence)
        n = len(positions)
        if n == 0:
            return []
        if n > MAX_POSITIONS:
            raise ResourceLimitError(f"sentence of {n} positions exceeds the limit of {MAX_POSITIONS}")
        if k < 1:
            raise MACFGError(f"k must be at least 1, got {k}")
        if k == 1 and beam is None:
            if self._visual_template is False and isinstance(sentence, VisualSentence):
                self._visual_template = self._layout_template(positions) or None
            return self._parse1(positions)
        chart: list[list[dict]] = [[{} for _ in range(n + 1)] for _ in range(n + 1)]
        for i, pos in enumerate(positions):
            chart[i][i + 1] = self._lexical(pos, k)
        by_left = self._by_left
        for span in range(2, n + 1):
            for i in range(n - span + 1):
                j = i + span
                cell: dict[str, list] = {}
                for m in range(i + 1, j):
                    left_cell, right_cell = chart[i][m], chart[m][j]
                    if not left_cell or not right_cell:
                        continue
                    for b, lefts in left_cell.items():
                        for c, a, lp in by_left.get(b, ()):
                            rights = right_cell.get(c)
                            if rights is None:
                                continue
                            entries = cell.setdefault(a, [])
                            if k == 1:
                                score = lp + lefts[0][0] + rights[0][0]
                                if not entries:
                                    entries.append((score, (m, b, 0, c, 0)))
                                elif score > entries[0][0]:
                                    entries[0] = (score, (m, b, 0, c, 0))
                            else:
                                for ib, (sb, _) in enumerate(lefts):
                                    for ic, (sc, _) in enumerate(rights):
                                        entries.append((lp + sb + sc, (m, b, ib, c, ic)))
                if k > 1:
                    cell = {a: _best(v, k) for a, v in cell.items()}
                if beam is not None and cell:
                    top = max(v[0][0] for v in cell.values())
                    cell = {a: [e for e in v if e[0] >= top - beam] for a, v in cell.items()}
                    cell = {a: v for a, v in cell.items() if v}
                chart[i][j] = cell
        roots = chart[0][n].get(self.grammar.start, [])
        return [Parse(self._tree(chart, 0, n, self.grammar.start, r), score)
                for r, (score, _) in enumerate(roots)]

    def _visual1(self, sentence: VisualSentence) -> list[Parse] | None:
        """``_parse1``'s template path for a visual sentence, read from its beliefs by the layout
        (no positions made): the same tree and float. None where ``_parse1`` leaves the template
        (a grasp belief with synonyms to normalise, a belief without a positive mass): then the
        general path decides."""
        state, scores, words, log = sentence.__dict__, [], [], math.log
        for literal, name, grasp in self._layout:
            if literal is not None:
                scores.append(None)   # the literal's score is the scorer's constant
                words.append(None)
                continue
            p = state[name].p
            if grasp and not _CODES.issuperset(p):
                return None
            m = max(p.values())
            if m <= 0:
                return None
            for w, mass in p.items():   # the first label of the largest mass (labels are sorted)
                if mass == m:
                    break
            scores.append(log(m))
            words.append(w)
        plan, scorer = self._visual_template
        return [Parse._make(_planned_tree(plan, tuple(words)), scorer(scores))]

    def _layout_template(self, positions: tuple[Position, ...]):
        """The one derivation of a sentence of this layout, or None.

        The chart's shape — which cells hold which labels, and each entry's candidates — depends
        on the positions' slots (and the parser's literal positions) only, not on the beliefs:
        a slot position's cell holds every label of its slot. When every entry of that chart has
        exactly one candidate, every sentence of the layout has that one tree; its score is then
        replayed in the order the chart adds it (``_replay``), the same float. Computed once per
        layout (``None`` when some entry has rival candidates: the chart decides)."""
        key = tuple(pos.slot if pos.slot is not None else id(pos) for pos in positions)
        try:
            return self._templates[key]
        except KeyError:
            pass
        template = None
        n = len(positions)
        cells: dict = {}
        ok = True
        for i, pos in enumerate(positions):
            if pos.slot is not None:
                cells[i, i + 1] = {lhs: (i,) for lhs in self._slot_rules.get(pos.slot, ())}
            else:   # the parser's own literal position (else the key could not match)
                cells[i, i + 1] = {lhs: (i,) for lhs in self._literal_cells[id(pos)]}
        for span in range(2, n + 1):
            for i in range(n - span + 1):
                j, cell = i + span, {}
                for m in range(i + 1, j):
                    left, right = cells.get((i, m)), cells.get((m, j))
                    if not left or not right:
                        continue
                    for b, sub_b in left.items():
                        for c, a, lp in self._by_left.get(b, ()):
                            if c in right:
                                if a in cell:
                                    ok = False   # rival candidates: scores decide
                                cell[a] = (a, lp, (b, sub_b), (c, right[c]))
                if cell:
                    cells[i, j] = cell
        root = cells.get((0, n), {}).get(self.grammar.start)
        if ok and root is not None:
            template = self._compile(self.grammar.start, root, positions)
        if len(self._templates) >= 64:
            self._templates.clear()
        self._templates[key] = template
        return template

    def _compile(self, label: str, root, positions: tuple[Position, ...]):
        """A layout's one derivation as (its tree plan, its scorer), or None when the derivation is
        nested too deeply for one expression (the chart then parses the layout).

        The plan gives each node its label, its span and a memo of the subtrees made for the words
        of that span (immutable trees: a subtree seen before is shared, not built again; a literal
        leaf's one tree is made here). The scorer adds the leaves' log masses up exactly as the
        chart does (an entry's score is ``(rule + left) + right``, a leaf's its lexical entry's),
        written out once as one expression of the rules' log probabilities (``repr`` of a float
        reads back as the same float): the same float as the chart's, without a call per node."""
        depth, constants = 0, []

        def plan(label, node, level):
            nonlocal depth
            depth = max(depth, level)
            if len(node) == 1:   # a leaf: the position's index
                i = node[0]
                if positions[i].slot is not None:
                    return (label, i, i + 1, None, None, {}), f"L[{i}]"
                score, w = self._literal_cells[id(positions[i])][label]
                memo = {(None,): Tree.make(label, (w,), penn=f"({label} {w})")}   # its only key
                constants.append(score)
                return (label, i, i + 1, None, None, memo), repr(score)
            _, lp, (b, sub_b), (c, sub_c) = node
            constants.append(lp)
            left, left_score = plan(b, sub_b, level + 1)
            right, right_score = plan(c, sub_c, level + 1)
            return (label, left[1], right[2], left, right, {}), f"(({lp!r} + {left_score}) + {right_score})"

        tree_plan, expression = plan(label, root, 0)
        if depth > 40 or not all(map(math.isfinite, constants)):   # Python's parser nests 200 brackets at most
            return None
        return tree_plan, eval(f"lambda L: {expression}", {"__builtins__": {}})   # floats and indices only

    def _parse1(self, positions: tuple[Position, ...]) -> list[Parse]:
        """The exact 1-best chart (same result as ``parse(k=1)``'s general path, less bookkeeping)."""
        if all(pos.slot is not None or id(pos) in self._literal_cells for pos in positions):
            template = self._layout_template(positions)
            if template is not None:
                scores, words = [], []
                for pos in positions:
                    if pos.slot is not None:
                        p = pos.belief.p
                        masses = list(p.values())
                        m = max(masses)   # the first label of the largest mass (labels are sorted)
                        if m <= 0:
                            break
                        scores.append(math.log(m))
                        words.append(list(p)[masses.index(m)])
                    else:
                        scores.append(None)   # the literal's score is the scorer's constant
                        words.append(None)
                else:
                    plan, scorer = template
                    return [Parse._make(_planned_tree(plan, tuple(words)), scorer(scores))]
        n, log = len(positions), math.log
        chart: dict[tuple[int, int], dict] = {}
        for i, pos in enumerate(positions):
            cell: dict = {}
            if pos.slot is not None:
                lhss = self._slot_rules.get(pos.slot)
                if lhss:
                    p = pos.belief.p
                    w = max(p, key=p.get)  # ties: the first label (labels are sorted)
                    m = p[w]
                    if m > 0:
                        for lhs in lhss:
                            cell[lhs] = (log(m), w)
            else:
                known = self._literal_cells.get(id(pos))
                if known is not None:
                    cell = known   # read only, like every cell of the chart
                else:
                    for lhs, entries in self._lexical(pos, 1).items():
                        cell[lhs] = entries[0]
            chart[i, i + 1] = cell
        by_left = self._by_left
        ends = [[i + 1] if chart[i, i + 1] else [] for i in range(n)]  # non-empty cells (i, m) by start
        get = chart.get
        for span in range(2, n + 1):
            for i in range(n - span + 1):
                j = i + span
                cell = {}
                for m in ends[i]:
                    if m >= j:
                        break
                    right = get((m, j))
                    if not right:
                        continue
                    for b, (sb, _) in chart[i, m].items():
                        rules = by_left.get(b)
                        if rules is None:
                            continue
                        for c, a, lp in rules:
                            r = right.get(c)
                            if r is None:
                                continue
                            score = lp + sb + r[0]
                            old = cell.get(a)
                            if old is None or score > old[0]:
                                cell[a] = (score, (m, b, c))
                if cell:
                    chart[i, j] = cell
                    ends[i].append(j)
        root = chart.get((0, n), {}).get(self.grammar.start)
        if root is None:
            return []
        return [Parse(self._tree1(chart, 0, n, self.grammar.start), root[0])]

    def _tree1(self, chart, i: int, j: int, label: str) -> Tree:
        """The best tree of the span with its Penn brackets, made on the way (``to_penn`` then
        costs nothing; printing the tree is what ``mirror commands`` does with it)."""
        back = chart[i, j][label][1]
        if isinstance(back, str):
            return Tree.make(label, (back,), penn=f"({label} {back})")
        m, b, c = back
        left, right = self._tree1(chart, i, m, b), self._tree1(chart, m, j, c)
        return Tree.make(label, (left, right), penn=f"({label} {left._penn} {right._penn})")

    def _tree(self, chart, i: int, j: int, label: str, rank: int) -> Tree:
        score, back = chart[i][j][label][rank]
        if isinstance(back, str):
            return Tree(label, (back,))
        m, b, ib, c, ic = back
        return Tree(label, (self._tree(chart, i, m, b, ib), self._tree(chart, m, j, c, ic)))


_MEMO = 2048   # subtrees remembered per node of a layout's plan


def _planned_tree(plan, words: tuple) -> Tree:
    """The tree of a layout's plan (see ``ViterbiParser._compile``) for the words of its slots."""
    label, i, j, left, right, memo = plan
    key = words[i:j]
    tree = memo.get(key)
    if tree is None:
        if left is None:
            w = words[i]
            tree = Tree.make(label, (w,), penn=f"({label} {w})")
        else:
            a, b = _planned_tree(left, words), _planned_tree(right, words)
            tree = Tree.make(label, (a, b), penn=f"({label} {a._penn} {b._penn})")
        if len(memo) >= _MEMO:
            memo.clear()
        memo[key] = tree
    return tree


def _mass(item: tuple[str, float]) -> float:
    return item[1]


def _best(entries: list, k: int) -> list:
    # stable: among equal scores the entry found first stays first
    return sorted(entries, key=lambda e: -e[0])[:k]


@lru_cache(maxsize=16)
def _parser_for(grammar: Grammar) -> ViterbiParser:
    return ViterbiParser(grammar)


def viterbi_parse(sentence, grammar: Grammar | None = None) -> Parse:
    """The most likely tree of a visual sentence (or of positions); ``MACFGError`` when none."""
    parses = _parser_for(grammar or PMACFG()).parse(sentence, k=1)
    if not parses:
        raise MACFGError("the grammar has no parse for this sentence")
    return parses[0]


def kbest_parse(sentence, k: int, grammar: Grammar | None = None) -> list[Parse]:
    """The k most likely trees, most likely first."""
    return _parser_for(grammar or PMACFG()).parse(sentence, k=k)


# ----------------------------------------------------------------------------- NLTK bridge

def _qualified(slot: str, label: str) -> str:
    return f"{slot}:{label}"


def nltk_equivalent(sentence, grammar: Grammar | None = None, labels: Sequence[str] | None = None):
    """The equivalent ``nltk.PCFG`` and token list for NLTK's ``ViterbiParser`` (an oracle).

    A slot's labels become terminals qualified by the slot (``left_object:knife``) so that a
    position reads only its own belief; ``labels`` picks the label of each slot position
    (default: each belief's most likely label). Needs nltk (a test dependency).
    """
    import nltk
    grammar = grammar or PMACFG()
    positions = _parser_for(grammar).positions(sentence)
    slot_beliefs: dict[str, Belief] = {}
    for p in positions:
        if p.slot is not None:
            if slot_beliefs.setdefault(p.slot, p.belief) != p.belief:
                raise MACFGError(f"slot @{p.slot} carries two different beliefs; NLTK cannot express that")
        elif len(p.belief.p) != 1:
            raise MACFGError("an uncertain literal position has no NLTK equivalent")
    lines = []
    for r in grammar.rules:
        sym = r.rhs[0]
        if r.is_lexical and sym.kind == "slot":
            belief = slot_beliefs.get(sym.name)
            if belief is None:
                continue
            for w, m in belief.p.items():
                if m > 0:
                    lines.append(nltk.grammar.ProbabilisticProduction(nltk.Nonterminal(r.lhs), [_qualified(sym.name, w)], prob=m))
        elif r.is_lexical:
            lines.append(nltk.grammar.ProbabilisticProduction(nltk.Nonterminal(r.lhs), [sym.name], prob=r.prob))
        else:
            lines.append(nltk.grammar.ProbabilisticProduction(
                nltk.Nonterminal(r.lhs), [nltk.Nonterminal(s.name) for s in r.rhs], prob=r.prob))
    used = {p.lhs() for p in lines}
    lines = [p for p in lines if all(not isinstance(s, nltk.Nonterminal) or s in used for s in p.rhs())]
    pcfg = nltk.PCFG(nltk.Nonterminal(grammar.start), lines)
    tokens, picks = [], iter(labels) if labels is not None else None
    for p in positions:
        if p.slot is None:
            tokens.append(p.belief.labels[0])
        else:
            w = next(picks) if picks is not None else p.belief.argmax()
            tokens.append(_qualified(p.slot, w))
    return pcfg, tokens


def from_nltk_tree(t) -> Tree:
    """Our ``Tree`` from an NLTK tree produced over ``nltk_equivalent`` (slot qualifiers dropped)."""
    kids = []
    for c in t:
        kids.append(c.split(":", 1)[1] if isinstance(c, str) and ":" in c else c if isinstance(c, str) else from_nltk_tree(c))
    label = t.label()
    return Tree(str(label.symbol() if hasattr(label, "symbol") else label), tuple(kids))
