"""The on-line MACFG parser of SPEC §2: a forest updated by construction and destruction.

``OnlineParser.feed(triplet)`` applies one observation and returns the new ``Forest``; the
history of forests is kept. A rejected observation raises ``MACFGError`` (with ``index`` and
``observation``) and leaves the parser exactly as it was; in lenient mode it is recorded instead.
"""
from __future__ import annotations

import warnings
from collections import deque
from dataclasses import dataclass
from typing import Iterable

from ..errors import MACFGError
from ..observations import RobotGrasp, Triplet, is_hand, parse_robot_grasp
from ..errors import ValidationError
from .actions import ActionTable, action_name, default_action_table
from .grammar import Grammar, MACFG
from .tree import Forest, Tree

__all__ = ["OnlineParser", "Step", "MACFGWarning", "parse_triplets"]


class MACFGWarning(UserWarning):
    """An action the look-up table does not know (treated as constructive)."""


@dataclass(frozen=True, slots=True)
class Step:
    """One observation of the history: its index, the triplet, the forest after it, any error."""
    index: int
    observation: Triplet
    forest: Forest
    error: MACFGError | None = None


class _Compiled:
    """Look-ups the parser needs from a grammar, computed once."""

    def __init__(self, grammar: Grammar):
        self.grammar = grammar
        self.hand = grammar.preterminal_of_slot("hand")
        self.object = grammar.preterminal_of_slot("object")
        self.action = grammar.preterminal_of_slot("action")
        if self.action is None:
            raise MACFGError("the grammar has no rule 'X -> @action' for action leaves")
        self.words = {r.rhs[0].name: r.lhs for r in grammar.lexical if r.rhs[0].kind == "terminal"}
        self.pairs: dict[tuple[str, str], str] = {}
        for r in grammar.binary:
            self.pairs.setdefault((r.rhs[0].name, r.rhs[1].name), r.lhs)

    def category(self, entity: str) -> str | None:
        if entity in self.words:
            return self.words[entity]
        return self.hand if is_hand(entity) else self.object


class OnlineParser:
    """Dynamic MACFG parsing of a triplet stream (SPEC §2 construction and destruction)."""

    def __init__(self, grammar: Grammar | None = None, table: ActionTable | None = None, *,
                 lenient: bool = False, max_history: int | None = None):
        """``max_history`` keeps only the latest steps (for unbounded live streams); None keeps all."""
        self.grammar = grammar or MACFG()
        self.table = table or default_action_table()
        self.lenient = lenient
        self._g = _Compiled(self.grammar)
        self._forest = Forest()
        if max_history is not None and max_history < 1:
            raise MACFGError(f"max_history must be at least 1, got {max_history}")
        self._history: deque[Step] = deque(maxlen=max_history)
        self._count = 0
        self._next_id = 1
        self._counts: dict[str, int] = {}
        self._grasp_types: dict[str, RobotGrasp] = {}
        self._warned: set[str] = set()
        self._same: dict[tuple[str, str], bool] = {}   # table.same(action, constructive), memoised
        self.errors: list[MACFGError] = []
        self.warnings: list[str] = []

    # ------------------------------------------------------------------ state
    @property
    def forest(self) -> Forest:
        return self._forest

    @property
    def history(self) -> tuple[Step, ...]:
        return tuple(self._history)

    @property
    def latest(self) -> Step | None:
        """The last step of the history (O(1), unlike ``history[-1]``, which copies it)."""
        return self._history[-1] if self._history else None

    @property
    def observations_seen(self) -> int:
        """How many observations were fed (accepted or rejected)."""
        return self._count

    def forests(self) -> list[Forest]:
        """The forest after each observation, in order."""
        return [s.forest for s in self._history]

    @property
    def grasp_types(self) -> dict[str, RobotGrasp]:
        """Grasp types of action leaves (``Grasp1`` → type) from the triplets' ``grasp`` beliefs."""
        return dict(self._grasp_types)

    def add_pair(self, constructive: str, destructive: str) -> None:
        """Extend the look-up table at run time."""
        self.table = self.table.with_pair(constructive, destructive)
        self._same.clear()

    # ------------------------------------------------------------------ feeding
    def feed(self, triplet: Triplet) -> Forest:
        """Apply one observation; return the new forest (unchanged on a lenient error)."""
        index = self._count
        try:
            forest, next_id, occurrence, grasp = self._apply(triplet, index)
        except MACFGError as exc:
            exc.index, exc.observation = index, triplet
            if not self.lenient:
                raise
            self.errors.append(exc)
            self._history.append(Step(index, triplet, self._forest, exc))
            self._count += 1
            return self._forest
        self._forest, self._next_id = forest, next_id
        if occurrence is not None:
            self._counts[occurrence[0]] = occurrence[1]
        if grasp is not None:
            self._grasp_types[grasp[0]] = grasp[1]
        self._history.append(Step(index, triplet, forest))
        self._count += 1
        return forest

    def feed_all(self, triplets: Iterable[Triplet]) -> list[Forest]:
        return [self.feed(t) for t in triplets]

    def _fail(self, index: int, triplet: Triplet, why: str) -> MACFGError:
        return MACFGError(f"observation {index} ({triplet}): {why}; the forest is unchanged")

    def _apply(self, t: Triplet, index: int):
        kind = self.table.kind(t.action)
        if kind != "destructive" and t.action[-1].isdigit():
            raise self._fail(index, t, digit_ending(t.action))
        if kind is None:
            if t.action not in self._warned:
                self._warned.add(t.action)
                msg = f"action {t.action!r} is not in the look-up table; treated as constructive"
                self.warnings.append(msg)
                warnings.warn(msg, MACFGWarning, stacklevel=3)
            kind = "constructive"
        if kind == "constructive":
            return self._construct(t, index)
        return self._destruct(t, index) + (None,)

    # ------------------------------------------------------------------ construction
    def _construct(self, t: Triplet, index: int):
        g, s, p = self._g, t.subject, t.patient
        if s == p:
            raise self._fail(index, t, f"subject and patient are both {s!r}")
        cs, cp = g.category(s), g.category(p)
        for ent, cat in ((s, cs), (p, cp)):
            if cat is None:
                raise self._fail(index, t, f"the grammar has no category for {ent!r}")
        next_id, trees = self._next_id, list(self._forest.trees)
        i_s, i_p = self._forest.find(s), self._forest.find(p)
        if cs == g.object and i_s is None and i_p is None:  # object-object with both unseen
            raise self._fail(index, t, f"neither {s!r} nor {p!r} is in the forest")
        if i_s is not None and i_s == i_p:
            raise self._fail(index, t, f"{s!r} and {p!r} are already in one tree")
        if i_s is None:
            left, next_id = Tree.make(cs, (s,), next_id), next_id + 1
        else:
            left = trees[i_s]
        if i_p is None:
            right, next_id = Tree.make(cp, (p,), next_id), next_id + 1
        else:
            right = trees[i_p]
        occurrence = self._counts.get(t.action, 0) + 1
        word = f"{t.action}{occurrence}"
        act = Tree.make(g.action, (word,), next_id)
        next_id += 1
        combined, next_id = self._combine(left, act, right, next_id, index, t)
        if i_s is None and i_p is None:
            trees.append(combined)
        elif i_s is None or i_p is None:
            trees[i_s if i_p is None else i_p] = combined
        else:
            lo, hi = (i_s, i_p) if i_s < i_p else (i_p, i_s)
            del trees[hi]
            trees[lo] = combined
        grasp = None
        if t.beliefs and "grasp" in t.beliefs:
            try:
                grasp = (word, parse_robot_grasp(t.beliefs["grasp"].argmax()))
            except ValidationError as exc:
                raise self._fail(index, t, exc.message) from None
        return Forest(tuple(trees)), next_id, (t.action, occurrence), grasp

    def _combine(self, left: Tree, act: Tree, right: Tree, next_id: int, index: int, t: Triplet):
        """Bottom-up chart over [left, A, right]: (A right) first, then (left A)."""
        pairs = self._g.pairs
        mid = pairs.get((act.label, right.label))
        if mid is not None:
            top = pairs.get((left.label, mid))
            if top is not None:
                inner = Tree.make(mid, (act, right), next_id)
                return Tree.make(top, (left, inner), next_id + 1), next_id + 2
        mid = pairs.get((left.label, act.label))
        if mid is not None:
            top = pairs.get((mid, right.label))
            if top is not None:
                inner = Tree.make(mid, (left, act), next_id)
                return Tree.make(top, (inner, right), next_id + 1), next_id + 2
        raise self._fail(index, t, f"the grammar cannot combine {left.label} {act.label} {right.label} "
                                   f"({' '.join(left.leaves())} | {act.children[0]} | {' '.join(right.leaves())})")

    # ------------------------------------------------------------------ destruction
    def _destruct(self, t: Triplet, index: int):
        s, p = t.subject, t.patient
        target = self.table.constructive_of(t.action)
        i = self._forest.find(s)
        if i is None:
            raise self._fail(index, t, f"destructive {t.action} but {s!r} is not in the forest")
        tree = self._forest.trees[i]
        leaves, s_path = _action_leaves(tree, self._g.action, s)
        best = None
        same = self._same
        for a_path, word in leaves:  # tree order: ties keep the first
            action = action_name(word)
            ok = same.get((action, target))
            if ok is None:
                ok = same[(action, target)] = self.table.same(action, target)
            if not ok:
                continue
            lca = _common_prefix(s_path, a_path)
            phrase = _node_at(tree, a_path[:-1]) if len(a_path) >= 1 else tree
            involves_p = p in phrase.words
            key = (involves_p, len(lca), _occurrence(word))
            if best is None or key > best[0]:
                best = (key, lca, a_path)
        if best is None:
            raise self._fail(index, t, f"destructive {t.action} without its constructive {target}: "
                                       f"no {target} of {s!r} in the forest")
        _, lca, a_path = best
        top = _node_at(tree, lca)
        pieces: list[Tree] = []
        _collect_pieces(top, a_path[len(lca):], pieces)
        trees = list(self._forest.trees)
        if not lca:
            trees[i:i + 1] = pieces
            return Forest(tuple(trees)), self._next_id, None
        # SPEC §2 attaches the highest piece holding s to T's parent; where the grammar forbids
        # that (a hand handing its object over), the first piece the grammar allows there goes.
        parent = _node_at(tree, lca[:-1])
        first = next(k for k, piece in enumerate(pieces) if s in piece.words)
        holder, kids = None, None
        for k in [first] + [k for k in range(len(pieces)) if k != first]:
            trial = list(parent.children)
            trial[lca[-1]] = pieces[k]
            if self._g.pairs.get(tuple(c.label for c in trial)) == parent.label:
                holder, kids = k, trial
                break
        if holder is None:
            raise self._fail(index, t, f"after deleting {top.label}, no remaining piece can take its place "
                                       f"under {parent.label} by the grammar")
        rebuilt = _replace(tree, lca[:-1], Tree(parent.label, tuple(kids), parent.id))
        rest = [piece for k, piece in enumerate(pieces) if k != holder]
        trees[i:i + 1] = [rebuilt] + rest
        return Forest(tuple(trees)), self._next_id, None


def _occurrence(word: str) -> int:
    digits = word[len(action_name(word)):]
    return int(digits) if digits else 0


def digit_ending(action: str) -> str:
    """Why an action name ending in a digit is refused: reverse parsing reads a trailing number
    as the leaf's occurrence (``Cut2`` would be ``Cut``)."""
    return f"action {action!r} ends in a digit; action leaves are numbered per occurrence ({action}1 would be ambiguous)"


def _action_leaves(tree: Tree, action_label: str, word: str):
    """(path to the action preterminal, action word) of every action leaf, left to right, and the
    path to the node holding the leaf ``word``, in one walk without recursion."""
    out, stack, found = [], [(tree, ())], None
    while stack:
        node, prefix = stack.pop()
        kids = node.children
        if len(kids) == 1 and type(kids[0]) is str:
            if node.label == action_label:
                out.append((prefix, kids[0]))
            if kids[0] == word:
                found = prefix
            continue
        for k in range(len(kids) - 1, -1, -1):
            c = kids[k]
            if type(c) is not str:
                stack.append((c, prefix + (k,)))
            elif c == word:
                found = prefix
    if found is None:
        raise KeyError(word)
    return out, found


def _common_prefix(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[int, ...]:
    n = 0
    while n < len(a) and n < len(b) and a[n] == b[n]:
        n += 1
    return a[:n]


def _node_at(tree: Tree, path: tuple[int, ...]) -> Tree:
    for k in path:
        tree = tree.children[k]
    return tree


def _collect_pieces(node: Tree, path: tuple[int, ...], out: list[Tree]) -> None:
    """Delete the nodes from ``node`` down ``path``; keep their other children, left to right."""
    if not path:
        return  # the action preterminal itself: its leaf goes with it
    for k, c in enumerate(node.children):
        if k == path[0]:
            _collect_pieces(c, path[1:], out)
        elif isinstance(c, Tree):
            out.append(c)


def _replace(tree: Tree, path: tuple[int, ...], new: Tree) -> Tree:
    if not path:
        return new
    kids = list(tree.children)
    kids[path[0]] = _replace(tree.children[path[0]], path[1:], new)
    return Tree(tree.label, tuple(kids), tree.id)


def parse_triplets(triplets: Iterable[Triplet], grammar: Grammar | None = None,
                   table: ActionTable | None = None, lenient: bool = False) -> OnlineParser:
    """Feed every triplet to a fresh parser and return it (its ``history`` holds the forests)."""
    parser = OnlineParser(grammar, table, lenient=lenient)
    parser.feed_all(triplets)
    return parser
