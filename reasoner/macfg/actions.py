"""The constructive/destructive action look-up table of SPEC §2, read from a TSV data file."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

from ..errors import MACFGError, ParseError
from ..fileio import atomic_write, read_text

__all__ = ["ActionTable", "load_action_table", "default_action_table", "action_name"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")
_NUMBERED = re.compile(r"^(.*?[^0-9])([0-9]+)$")


@lru_cache(maxsize=65536)
def action_name(word: str) -> str:
    """The action of a numbered action leaf: ``Grasp2`` → ``Grasp`` (unnumbered words pass through)."""
    m = _NUMBERED.match(word)
    return m.group(1) if m else word


@dataclass(frozen=True)
class ActionTable:
    """Which actions are constructive, and the constructive partner of each destructive action."""
    constructive: frozenset[str] = frozenset()
    partner: tuple[tuple[str, str], ...] = ()   # (destructive, constructive), in file order
    _by_destructive: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "_by_destructive", dict(self.partner))

    def kind(self, action: str) -> str | None:
        """``constructive``, ``destructive`` or ``None`` for an action the table does not know."""
        if action in self._by_destructive:
            return "destructive"
        if action in self.constructive:
            return "constructive"
        return None

    def constructive_of(self, destructive: str) -> str:
        try:
            return self._by_destructive[destructive]
        except KeyError:
            raise MACFGError(f"{destructive!r} is not a destructive action of the table") from None

    def destructive_of(self, constructive: str) -> str | None:
        for d, c in self.partner:
            if c == constructive:
                return d
        return None

    def with_pair(self, constructive: str, destructive: str) -> "ActionTable":
        """A new table with ``destructive`` ending ``constructive`` (run-time extension)."""
        for name in (constructive, destructive):
            if not _NAME.match(name):
                raise MACFGError(f"{name!r} is not an action name")
        if destructive in self.constructive or constructive in self._by_destructive:
            raise MACFGError(f"{constructive}/{destructive}: an action cannot be both constructive and destructive")
        pairs = tuple(p for p in self.partner if p[0] != destructive) + ((destructive, constructive),)
        return ActionTable(self.constructive | {constructive}, pairs)

    def with_constructive(self, constructive: str) -> "ActionTable":
        if not _NAME.match(constructive):
            raise MACFGError(f"{constructive!r} is not an action name")
        if constructive in self._by_destructive:
            raise MACFGError(f"{constructive!r} is already a destructive action")
        return ActionTable(self.constructive | {constructive}, self.partner)

    def to_text(self) -> str:
        lines = ["constructive\tdestructive"]
        paired = set()
        for d, c in self.partner:
            lines.append(f"{c}\t{d}")
            paired.add(c)
        lines.extend(sorted(self.constructive - paired))
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path) -> Path:
        return atomic_write(path, self.to_text())


def parse_action_table(text: str, source: str = "<actions>") -> ActionTable:
    """Parse the TSV table: optional header, ``Constructive<TAB>Destructive`` or ``Constructive``."""
    table = ActionTable()
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split("\t") if c.strip()] if "\t" in line else line.split()
        if cells == ["constructive", "destructive"]:
            continue
        if len(cells) not in (1, 2):
            raise ParseError(f"expected 'constructive<TAB>destructive', got {len(cells)} fields",
                             source=source, line=lineno)
        try:
            table = table.with_pair(cells[0], cells[1]) if len(cells) == 2 else table.with_constructive(cells[0])
        except MACFGError as exc:
            raise ParseError(exc.message, source=source, line=lineno) from None
    return table


def load_action_table(path: str | Path) -> ActionTable:
    return parse_action_table(read_text(path), source=str(path))


@lru_cache(maxsize=1)
def default_action_table() -> ActionTable:
    """The shipped table (``actions.tsv``)."""
    text = resources.files(__package__).joinpath("actions.tsv").read_text(encoding="utf-8")
    return parse_action_table(text, source="actions.tsv")
