"""Reverse parsing: MACFG trees → ordered robot ``Command``s, and triplets ⇄ commands (SPEC §3).

A hand phrase ``HP → H AP`` lets the hand perform the action phrase; ``HP → HP AP`` lets the
phrase's tool (the object it last grasped) perform it; ``AP → G O`` and ``AP → A(Grasp) O`` are
grasps, any other ``AP → A X`` is ``Action(tool, patient)`` with the patient the head of ``X``.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

from ..errors import MACFGError, ValidationError
from ..observations import (
    Belief,
    Command,
    RobotGrasp,
    Triplet,
    command_from_parts,
    parse_robot_grasp,
)
from .actions import ActionTable, action_name, default_action_table
from .tree import Forest, Tree

__all__ = [
    "action_labels",
    "commands_from_forests",
    "commands_from_triplets",
    "forests_from_commands",
    "reverse_parse",
    "reverse_parser",
    "triplets_from_commands",
]

GRASP = "Grasp"
UNGRASP = "Ungrasp"
GraspSource = Mapping[str, RobotGrasp | str] | None
_MEMO = 4096   # subtrees whose reverse parse a reverse parser remembers


@lru_cache(maxsize=4096)
def _grasp_code(word: str) -> RobotGrasp | None:
    """The robot grasp a leaf word names, or None (asked for every action leaf: remembered)."""
    try:
        return parse_robot_grasp(word)
    except ValidationError:
        return None


@lru_cache(maxsize=16384)
def _command(action: str, args: tuple[str, ...], grasp: RobotGrasp | None = None) -> Command:
    """The validated ``Command`` (an immutable value, so one is made per distinct command and
    shared; a bad one raises every time, as ``Command`` does)."""
    return command_from_parts(action, args, grasp)


class _Reverse:
    def __init__(self, grasp_types: GraspSource, default_grasp: RobotGrasp | str | None,
                 action_labels: frozenset[str] | None = None):
        self.grasp_types = grasp_types or {}
        self.default = parse_robot_grasp(default_grasp) if isinstance(default_grasp, str) else default_grasp
        self.action_labels = action_labels if action_labels is not None else _default_action_labels()
        # what a subtree reverse-parses to, by the subtree's identity (trees are immutable values
        # and the parsers share subtrees: the Viterbi parser's layout plans, the on-line forests),
        # each entry holding its trees so that their ids stay theirs; bounded
        self._heads: dict[int, tuple[Tree, str]] = {}
        self._done: dict[tuple[int, int], tuple[Tree, Tree | None, tuple[Command, ...]]] = {}

    # structure ----------------------------------------------------------
    def is_action_leaf(self, t) -> bool:
        if type(t) is not Tree and not isinstance(t, Tree):
            return False
        kids = t.children
        return len(kids) == 1 and isinstance(kids[0], str) and t.label in self.action_labels

    def is_action_phrase(self, t: Tree) -> bool:
        return len(t.children) == 2 and self.is_action_leaf(t.children[0])

    def is_grasp(self, phrase: Tree) -> bool:
        word = phrase.children[0].children[0]
        return action_name(word) == GRASP or _grasp_code(word) is not None

    def hand(self, t: Tree | None) -> str:
        if t is None or self.is_action_phrase(t) or self.is_action_leaf(t):
            raise MACFGError("a grasp without a hand")
        if t.is_preterminal:
            return t.children[0]
        return self.hand(t.children[0])

    def head(self, t: Tree | None) -> str:
        """The entity a phrase stands for: a leaf's word, a hand phrase's tool, an AP's patient."""
        if t is None:
            raise MACFGError("an action without a subject")
        kids = t.children
        if len(kids) == 1 and isinstance(kids[0], str):   # a preterminal
            return kids[0]
        hit = self._heads.get(id(t))
        if hit is not None and hit[0] is t:
            return hit[1]
        if len(kids) != 2 or not (isinstance(kids[0], Tree) and isinstance(kids[1], Tree)):
            raise MACFGError(f"cannot reverse-parse {t.to_penn()}")
        first, second = kids
        if self.is_action_leaf(first):
            word = self.head(second)
        elif self.is_action_phrase(second) and self.is_grasp(second):
            word = self.head(second.children[1])
        else:
            word = self.head(first)
        if len(self._heads) >= _MEMO:
            self._heads.clear()
        self._heads[id(t)] = (t, word)
        return word

    def grasp_of(self, phrase: Tree, hand: str, obj: str) -> RobotGrasp:
        word = phrase.children[0].children[0]
        code = _grasp_code(word)
        if code is not None:
            return code
        given = self.grasp_types.get(word) or self.grasp_types.get(f"{hand}:{obj}")
        if given is not None:
            return parse_robot_grasp(given) if isinstance(given, str) else given
        if self.default is not None:
            return self.default
        raise MACFGError(f"no grasp type for {word} ({hand} on {obj}): give grasp_types or default_grasp")

    # commands ----------------------------------------------------------
    def phrase_command(self, phrase: Tree, agent: Tree | None) -> Command:
        first, second = phrase.children
        patient = self.head(second)
        if self.is_grasp(phrase):
            hand = self.hand(agent)
            return _command(GRASP, (hand, patient), self.grasp_of(phrase, hand, patient))
        return _command(action_name(first.children[0]), (self.head(agent), patient))

    def commands(self, t: Tree, agent: Tree | None = None) -> list[Command]:
        return list(self._commands(t, agent))

    def _commands(self, t: Tree, agent: Tree | None) -> tuple[Command, ...]:
        kids = t.children
        if not kids or (len(kids) == 1 and isinstance(kids[0], str)):   # a leaf or preterminal
            return ()
        key = (id(t), id(agent))
        hit = self._done.get(key)
        if hit is not None and hit[0] is t and hit[1] is agent:
            return hit[2]
        if len(kids) != 2 or not (isinstance(kids[0], Tree) and isinstance(kids[1], Tree)):
            raise MACFGError(f"cannot reverse-parse {t.label} with children {[str(c) for c in t.children]}")
        first, second = kids
        if self.is_action_leaf(first):  # an action phrase (A X) / (G O)
            out = self._commands(second, None) + (self.phrase_command(t, agent),)
        else:   # a hand phrase (Y AP)
            out = self._commands(first, None) + self._commands(second, first)
        if len(self._done) >= _MEMO:
            self._done.clear()
        self._done[key] = (t, agent, out)
        return out


def reverse_parse(tree: Tree | Forest, *, grasp_types: GraspSource = None,
                  default_grasp: RobotGrasp | str | None = None, grammar=None) -> list[Command]:
    """The ordered commands a tree (or every tree of a forest) stands for.

    Grasp types come from the tree (``(G1 PoS)``), else ``grasp_types`` (keyed by action leaf
    ``Grasp1`` or ``"LeftHand:Knife"``), else ``default_grasp``; otherwise ``MACFGError``.
    """
    labels = action_labels(grammar) if grammar is not None else None
    rev = _Reverse(grasp_types, default_grasp, labels) if grasp_types else _shared_reverse(labels, default_grasp)
    trees = tree.trees if isinstance(tree, Forest) else (tree,)
    return [c for t in trees for c in rev._commands(t, None)]


def reverse_parser(grammar=None, default_grasp: RobotGrasp | str | None = None):
    """``lambda tree: reverse_parse(tree, grammar=grammar, default_grasp=default_grasp)`` with the
    grammar's action labels and the shared reverse parser looked up once (for a stream of trees:
    ``mirror commands``)."""
    labels = action_labels(grammar) if grammar is not None else None
    commands = _shared_reverse(labels, default_grasp)._commands

    def parse(tree: Tree | Forest) -> list[Command]:
        if isinstance(tree, Forest):
            return [c for t in tree.trees for c in commands(t, None)]
        return list(commands(tree, None))
    return parse


@lru_cache(maxsize=32)
def _shared_reverse(labels: frozenset[str] | None, default_grasp: RobotGrasp | str | None) -> _Reverse:
    """One reverse parser per (action labels, default grasp) without grasp types (a mapping the
    caller could change between calls), its memo of subtrees kept from call to call."""
    return _Reverse(None, default_grasp, labels)


def _action_phrases(rev: _Reverse, tree: Tree, agent: Tree | None = None):
    """(action word, its phrase, the phrase's agent) for every action leaf of a tree."""
    if tree.is_preterminal or len(tree.children) != 2:
        return
    first, second = tree.children
    if rev.is_action_leaf(first):
        yield first.children[0], tree, agent
        yield from _action_phrases(rev, second)
    elif isinstance(first, Tree) and isinstance(second, Tree):
        yield from _action_phrases(rev, first)
        yield from _action_phrases(rev, second, agent=first)


def _default_action_labels() -> frozenset[str]:
    from .grammar import MACFG, PMACFG
    return action_labels(MACFG()) | action_labels(PMACFG())


def action_labels(grammar) -> frozenset[str]:
    """Preterminals that head action phrases: those of ``@action`` and of ``@…grasp`` slots
    (computed once per grammar, an immutable value: reverse parsing asks for every tree)."""
    hit = _LABELS.get(id(grammar))
    if hit is not None and hit[0] is grammar:
        return hit[1]
    labels = frozenset(r.lhs for r in grammar.lexical
                       if r.rhs[0].kind == "slot" and (r.rhs[0].name == "action" or r.rhs[0].name.endswith("grasp")))
    if len(_LABELS) >= 64:
        _LABELS.clear()
    _LABELS[id(grammar)] = (grammar, labels)   # the grammar held, so its id is not reused meanwhile
    return labels


_LABELS: dict[int, tuple[object, frozenset[str]]] = {}


def commands_from_forests(forests: Sequence[Forest], *, grasp_types: GraspSource = None,
                          default_grasp: RobotGrasp | str | None = None, grammar=None) -> list[Command]:
    """The full command sequence of an on-line forest sequence, ungrasps included.

    A new action leaf between two forests is a command (reverse-parsed in its phrase); a
    grasp leaf that disappears is an ``Ungrasp(hand, object)``; the end of any other action
    (``FinishedCut`` …) is part of that action's command and adds none.
    """
    rev = _Reverse(grasp_types, default_grasp, action_labels(grammar) if grammar is not None else None)
    out: list[Command] = []
    previous: dict[str, tuple[Tree, Tree | None]] = {}
    for forest in forests:
        current = {w: (ph, ag) for t in forest for w, ph, ag in _action_phrases(rev, t)}
        for word, (phrase, agent) in previous.items():
            if word not in current and rev.is_grasp(phrase):
                out.append(_command(UNGRASP, (rev.hand(agent), rev.head(phrase.children[1]))))
        for word, (phrase, agent) in current.items():
            if word not in previous:
                out.append(rev.phrase_command(phrase, agent))
        previous = current
    return out


def triplets_from_commands(commands: Iterable[Command | str], *, table: ActionTable | None = None,
                           finish: bool = True) -> list[Triplet]:
    """The triplets a person would be observed doing for these commands.

    ``Grasp_PoS(LH, Knife)`` → ``LeftHand Grasp Knife`` (its grasp type kept as the triplet's
    ``grasp`` belief); ``Cut(Knife, Tofu)`` → ``Knife Cut Tofu`` followed, when ``finish`` and
    the table has one, by its destructive partner ``Knife FinishedCut Tofu``.
    """
    table = table or default_action_table()
    out: list[Triplet] = []
    for c in commands:
        cmd = Command.parse(c) if isinstance(c, str) else c
        if len(cmd.args) != 2:
            raise MACFGError(f"{cmd}: only two-argument commands become triplets")
        s, p = cmd.args
        if cmd.action == GRASP:
            out.append(Triplet(subject=s, action=GRASP, patient=p,
                               beliefs={"grasp": Belief.certain(cmd.grasp.code)}))
            continue
        out.append(Triplet(subject=s, action=cmd.action, patient=p))
        end = table.destructive_of(cmd.action) if cmd.action != UNGRASP else None
        if finish and end is not None and end != UNGRASP:
            out.append(Triplet(subject=s, action=end, patient=p))
    return [t.model_copy(update={"start": i, "end": i}) for i, t in enumerate(out)]


def forests_from_commands(commands: Iterable[Command | str], *, grammar=None, table: ActionTable | None = None,
                          finish: bool = True) -> list[Forest]:
    """The on-line forest sequence a person carrying out these commands would produce."""
    from .online import OnlineParser
    parser = OnlineParser(grammar, table)
    return parser.feed_all(triplets_from_commands(commands, table=table, finish=finish))


def commands_from_triplets(triplets: Iterable[Triplet], *, grammar=None, table: ActionTable | None = None,
                           default_grasp: RobotGrasp | str | None = None, lenient: bool = False) -> list[Command]:
    """Parse the triplets on-line and reverse-parse the forest sequence into commands."""
    from .online import OnlineParser
    parser = OnlineParser(grammar, table, lenient=lenient)
    parser.feed_all(triplets)
    return commands_from_forests(parser.forests(), grasp_types=parser.grasp_types, default_grasp=default_grasp,
                                 grammar=parser.grammar)
