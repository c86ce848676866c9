"""The manipulation-action tree bank (SPEC §2): episodes of observations and their forests.

The text format (``treebank.lark``) holds one block per episode and one line per observation;
``format_treebank`` and ``parse_treebank`` are inverse: a tree bank reads back equal, and its
text is reproduced exactly.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

from lark import Lark
from lark.exceptions import UnexpectedInput

from ..errors import ParseError, ValidationError, lark_unexpected
from ..fileio import atomic_write, read_text
from ..observations import Belief, Triplet
from .tree import Forest, Tree

__all__ = ["TreebankEntry", "TreebankEpisode", "Treebank", "parse_treebank", "format_treebank",
           "read_treebank", "write_treebank", "episode_from_parser", "episode_name"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")
HEADER = "# mirror MACFG tree bank v1: per episode, each observation and the forest after it (thesis §5.3.1–5.3.2)"


@dataclass(frozen=True)
class TreebankEntry:
    """One observation: its index, the triplet (span and grasp kept), an error, the forest after it."""
    index: int
    observation: Triplet
    forest: Forest
    error: str | None = None

    def attributes(self) -> list[tuple[str, str]]:
        t, out = self.observation, []
        if t.start is not None:
            out.append(("start", str(t.start)))
        if t.end is not None:
            out.append(("end", str(t.end)))
        if t.beliefs and "grasp" in t.beliefs:
            out.append(("grasp", t.beliefs["grasp"].argmax()))
        return out


@dataclass(frozen=True)
class TreebankEpisode:
    name: str
    entries: tuple[TreebankEntry, ...] = ()
    meta: tuple[tuple[str, str], ...] = ()

    def __post_init__(self):
        for what, value in [("episode name", self.name)] + [("meta key", k) for k, _ in self.meta]:
            if not _NAME.match(value):
                raise ValidationError(f"{what} {value!r} is not a name (letters, digits, _ or -, not starting with a digit)")

    def forests(self) -> list[Forest]:
        return [e.forest for e in self.entries]

    def triplets(self) -> list[Triplet]:
        return [e.observation for e in self.entries]


@dataclass(frozen=True)
class Treebank:
    episodes: tuple[TreebankEpisode, ...] = ()

    def __getitem__(self, name: str) -> TreebankEpisode:
        for e in self.episodes:
            if e.name == name:
                return e
        raise KeyError(name)

    def names(self) -> list[str]:
        return [e.name for e in self.episodes]


def _canonical(t: Triplet) -> Triplet:
    """The part of a triplet a tree bank keeps: names, span and the most likely grasp."""
    beliefs = None
    if t.beliefs and "grasp" in t.beliefs:
        beliefs = {"grasp": Belief.certain(t.beliefs["grasp"].argmax())}
    return Triplet(subject=t.subject, action=t.action, patient=t.patient, start=t.start, end=t.end, beliefs=beliefs)


def episode_name(text: str) -> str:
    """A valid episode name from any text (a file stem): other characters become ``_``."""
    name = re.sub(r"[^A-Za-z0-9_\-]", "_", text) or "episode"
    return name if _NAME.match(name) else f"e_{name}"


def episode_from_parser(name: str, parser, meta: dict[str, str] | None = None) -> TreebankEpisode:
    """A tree-bank episode from an ``OnlineParser``'s history."""
    entries = tuple(TreebankEntry(s.index, _canonical(s.observation), s.forest,
                                  s.error.message if s.error is not None else None) for s in parser.history)
    return TreebankEpisode(name, entries, tuple((meta or {}).items()))


def format_treebank(bank: Treebank) -> str:
    lines = [HEADER]
    for ep in bank.episodes:
        lines.append(f"episode {ep.name}")
        for key, value in ep.meta:
            lines.append(f"meta {key} {json.dumps(value, ensure_ascii=False)}")
        for e in ep.entries:
            t = e.observation
            parts = [str(e.index), t.subject, t.action, t.patient]
            parts += [f"{k}={v}" for k, v in e.attributes()]
            if e.error is not None:
                parts += ["!", json.dumps(e.error, ensure_ascii=False)]
            parts.append("=>")
            forest = e.forest.to_penn(ids=True)
            lines.append(" ".join(parts) + (" " + forest if forest else ""))
        lines.append("end")
    return "\n".join(lines) + "\n"


@lru_cache(maxsize=1)
def _parser() -> Lark:
    text = resources.files(__package__).joinpath("treebank.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", propagate_positions=True)


def _tree(node) -> Tree:
    from .tree import _ID_LABEL
    head = str(node.children[0])
    m = _ID_LABEL.match(head)
    label, node_id = (m.group(1), int(m.group(2))) if m else (head, None)
    return Tree(label, tuple(str(c.children[0]) if c.data == "word" else _tree(c) for c in node.children[1:]), node_id)


# treebank.lark's regex terminals in the format's words (error messages)
_TERMINAL_WORDS = {"NAME": "a name", "VALUE": "a value", "INT": "an observation index",
                   "STRING": "a quoted string", "SYMBOL": "a label or a word"}


def parse_treebank(text: str, source: str = "<treebank>") -> Treebank:
    try:
        parsed = _parser().parse(text)
    except UnexpectedInput as exc:
        raise ParseError("not a tree bank line: " + lark_unexpected(exc, text, _parser(), _TERMINAL_WORDS),
                         source=source, line=exc.line if exc.line and exc.line > 0 else None,
                         column=exc.column if exc.column and exc.column > 0 else None, text=text) from None
    episodes = []
    for ep in parsed.children:
        name = str(ep.children[0])
        meta, entries = [], []
        for item in ep.children[1:]:
            if item.data == "meta":
                meta.append((str(item.children[0]), json.loads(str(item.children[1]))))
                continue
            kids = item.children
            index, subject, action, patient = int(kids[0]), str(kids[1]), str(kids[2]), str(kids[3])
            attrs, error, trees = {}, None, []
            for k in kids[4:]:
                if k.data == "attribute":
                    attrs[str(k.children[0])] = str(k.children[1])
                elif k.data == "error":
                    error = json.loads(str(k.children[0]))
                else:
                    trees.append(_tree(k))
            unknown = set(attrs) - {"start", "end", "grasp"}
            if unknown:
                raise ParseError(f"unknown attribute(s) {', '.join(sorted(unknown))}", source=source, line=item.meta.line)
            try:
                triplet = Triplet(subject=subject, action=action, patient=patient,
                                  start=int(attrs["start"]) if "start" in attrs else None,
                                  end=int(attrs["end"]) if "end" in attrs else None,
                                  beliefs={"grasp": Belief.certain(attrs["grasp"])} if "grasp" in attrs else None)
            except (ValidationError, ValueError) as exc:
                raise ValidationError(getattr(exc, "message", str(exc)), source=source, line=item.meta.line) from None
            entries.append(TreebankEntry(index, triplet, Forest(tuple(trees)), error))
        episodes.append(TreebankEpisode(name, tuple(entries), tuple(meta)))
    names = [e.name for e in episodes]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ParseError(f"episode name(s) {', '.join(sorted(dup))} used twice", source=source)
    return Treebank(tuple(episodes))


def read_treebank(path: str | Path) -> Treebank:
    return parse_treebank(read_text(path), source=str(path))


def write_treebank(path: str | Path, bank: Treebank) -> Path:
    return atomic_write(path, format_treebank(bank))
