"""The constructive/destructive action look-up table (thesis §5.3.1–5.3.2), read from a TSV data file:
the one action vocabulary of the MACFG, the lexicon's verbs and the planner's commands."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

from ..errors import MACFGError, ParseError
from ..fileio import atomic_write, read_text

__all__ = ["ActionTable", "action_name", "default_action_table", "load_action_table"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")
_NUMBERED = re.compile(r"^(.*?[^0-9])([0-9]+)$")


def action_name(word: str) -> str:
    """The action of a numbered action leaf: ``Grasp2`` → ``Grasp`` (unnumbered words pass through).

    ``_NUMBERED``'s reading, without a cache: the on-line parser numbers every action, so the
    words of a long stream are nearly all new (a cache of them grew to its bound, 65,536 words
    and ~12 MiB, over 10^5 observations, and hit little)."""
    if "\n" in word:   # the pattern's own reading ('.' stops at a line break, '$' before a last one)
        m = _NUMBERED.match(word)
        return m.group(1) if m else word
    stem = word.rstrip("0123456789")
    return stem if stem else word


def _key(name: str) -> str:
    return name.casefold()


@dataclass(frozen=True)
class ActionTable:
    """Which actions are constructive, and the constructive partner of each destructive action.

    One table for every part (the on-line MACFG parser, ``mirror trees``, Mind, the planner's
    commands turned back into triplets): look-ups are case-insensitive (``cut``, ``Cut`` and
    ``CUT`` are one action) and an action may have other forms (``Cut|cutting``: the lexicon's
    verbs for it), each answered as the action's name (its first spelling). A destructive partner
    either *ends* its constructive action (``FinishedCut``: added after a planned ``Cut`` by
    :func:`~reasoner.macfg.commands.triplets_from_commands`, no meaning of its own) or *undoes* it
    (``take_down`` undoes ``put_on_top``: an action of its own, observed or planned, never added).
    """
    constructive: frozenset[str] = frozenset()
    partner: tuple[tuple[str, str], ...] = ()   # (destructive, constructive), in file order
    aliases: tuple[tuple[str, str], ...] = ()   # (other form, action name), in file order
    undo: frozenset[str] = frozenset()          # destructive actions that undo (not end) their partner
    _by_destructive: dict = field(default_factory=dict, compare=False, hash=False, repr=False)
    _names: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    def __post_init__(self):
        names = {_key(n): n for n in self.constructive}
        names.update((_key(d), d) for d, _ in self.partner)
        names.update((_key(form), name) for form, name in self.aliases)
        object.__setattr__(self, "_names", names)
        object.__setattr__(self, "_by_destructive", {_key(d): c for d, c in self.partner})

    def name_of(self, action: str) -> str | None:
        """The table's name of ``action`` (any case, any form), or None when it is not in the table."""
        return self._names.get(_key(action))

    def kind(self, action: str) -> str | None:
        """``constructive``, ``destructive`` or ``None`` for an action the table does not know."""
        name = self.name_of(action)
        if name is None:
            return None
        return "destructive" if _key(name) in self._by_destructive else "constructive"

    def same(self, a: str, b: str) -> bool:
        """Whether ``a`` and ``b`` name one action (case and forms aside)."""
        return _key(self.name_of(a) or a) == _key(self.name_of(b) or b)

    def constructive_of(self, destructive: str) -> str:
        try:
            return self._by_destructive[_key(self.name_of(destructive) or destructive)]
        except KeyError:
            raise MACFGError(f"{destructive!r} is not a destructive action of the table") from None

    def destructive_of(self, constructive: str) -> str | None:
        """The destructive action that *ends* ``constructive`` (``Cut`` → ``FinishedCut``); None
        when it has none or only one that undoes it (``put_on_top``: ``take_down`` is an action
        of its own)."""
        name = self.name_of(constructive)
        for d, c in self.partner:
            if name is not None and c == name and d not in self.undo:
                return d
        return None

    def undoes(self, action: str) -> bool:
        """Whether ``action`` is a destructive action of its own that undoes its partner
        (``take_down``), not a mere end marker (``FinishedCut``)."""
        name = self.name_of(action)
        return name is not None and name in self.undo

    def end_marker(self, action: str) -> bool:
        """Whether ``action`` only ends its partner's contact (``FinishedCut``): destructive,
        neither undoing its partner nor ``Ungrasp``; it carries no meaning of its own."""
        return self.kind(action) == "destructive" and action != "Ungrasp" and not self.undoes(action)

    def _check_new(self, *names: str) -> None:
        for name in names:
            if not _NAME.match(name):
                raise MACFGError(f"{name!r} is not an action name")
            if sum(_key(name) == _key(n) for n in names) > 1:
                raise MACFGError(f"{name!r} is given twice")

    def with_pair(self, constructive: str, destructive: str, *, undo: bool = False,
                  forms: tuple[str, ...] = ()) -> ActionTable:
        """A new table with ``destructive`` ending (``undo``: undoing) ``constructive``, which may
        have other ``forms`` (run-time extension)."""
        self._check_new(constructive, destructive, *forms)
        kinds = {self.kind(n) for n in (constructive, *forms)}
        if self.kind(destructive) == "constructive" or "destructive" in kinds:
            raise MACFGError(f"{constructive}/{destructive}: an action cannot be both constructive and destructive")
        name = self.name_of(constructive) or constructive
        pairs = tuple(p for p in self.partner if _key(p[0]) != _key(destructive)) + ((destructive, name),)
        undo_set = (self.undo - {destructive}) | ({destructive} if undo else set())
        return ActionTable(self.constructive | {name}, pairs, self._more_forms(name, forms), frozenset(undo_set))

    def with_constructive(self, constructive: str, *, forms: tuple[str, ...] = ()) -> ActionTable:
        self._check_new(constructive, *forms)
        if "destructive" in {self.kind(n) for n in (constructive, *forms)}:
            raise MACFGError(f"{constructive!r} is already a destructive action")
        name = self.name_of(constructive) or constructive
        return ActionTable(self.constructive | {name}, self.partner, self._more_forms(name, forms), self.undo)

    def _more_forms(self, name: str, forms: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
        for form in forms:
            other = self.name_of(form)
            if other is not None and other != name:
                raise MACFGError(f"{form!r} is already a form of {other!r}")
        known = {_key(f) for f, _ in self.aliases}
        return self.aliases + tuple((f, name) for f in forms if _key(f) not in known and _key(f) != _key(name))

    def _cell(self, name: str) -> str:
        return "|".join([name] + [f for f, n in self.aliases if n == name])

    def to_text(self) -> str:
        lines = ["constructive\tdestructive"]
        paired = set()
        for d, c in self.partner:
            lines.append(f"{self._cell(c)}\t{d}" + ("\tundo" if d in self.undo else ""))
            paired.add(c)
        lines.extend(self._cell(c) for c in sorted(self.constructive - paired))
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path) -> Path:
        return atomic_write(path, self.to_text())


def parse_action_table(text: str, source: str = "<actions>") -> ActionTable:
    """Parse the TSV table: optional header; per line ``Constructive<TAB>Destructive[<TAB>undo]``
    or ``Constructive`` alone; a constructive cell may list other forms (``Cut|cutting``)."""
    table = ActionTable()
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split("\t") if c.strip()] if "\t" in line else line.split()
        if cells == ["constructive", "destructive"]:
            continue
        undo = len(cells) == 3 and cells[2] == "undo"
        if len(cells) not in (1, 2) and not undo:
            raise ParseError(f"expected 'constructive<TAB>destructive[<TAB>undo]', got {len(cells)} fields"
                             + (f" (the third may only be 'undo', not {cells[2]!r})" if len(cells) == 3 else ""),
                             source=source, line=lineno)
        name, *forms = [f.strip() for f in cells[0].split("|")]
        try:
            table = (table.with_pair(name, cells[1], undo=undo, forms=tuple(forms)) if len(cells) >= 2
                     else table.with_constructive(name, forms=tuple(forms)))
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
