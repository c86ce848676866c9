"""Recipes to action trees (issue 27, item 2): a recipe read sentence by sentence becomes the
MACFG trees a person carrying it out would produce, stored in the tree bank as observed episodes are.

A recipe is a text file::

    # Tomato in a bowl          (lines starting with '#' are comments)
    Title: tomato in a bowl
    Equipment: knife, bowl
    Ingredients: tomato

    1. Cut the tomato with the knife.
    2. Put it in the bowl.

``Equipment:`` and ``Ingredients:`` (optional; either declares the kitchen) list the objects
present. Every other line is the method: sentences ending in a full stop, each one step (a leading
step number "1." or "2)" is skipped), read with the instruction grammar (:mod:`reasoner.instruct`)
with pronouns resolved across sentences ("Put it in the bowl." puts the tomato). Each step's goals
are planned in turn from the state the previous ones reached; the whole plan becomes triplets
(``macfg.triplets_from_commands``: what a person is observed doing) and the on-line MACFG parser's
forests, one tree-bank episode (``kind recipe``, one ``stepN`` meta line a step).

With a declared kitchen, a step naming an object the kitchen lacks, or needing a tool of a kind
none of its objects is (cutting needs an edge tool), is refused with the step, its line and the
missing kind; without one, the objects are those the recipe names plus a default tool where a step
needs one (reported in ``Recipe.notes``). Nothing is stored when any step fails.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import MirrorError, PlanningError
from .fileio import read_text

if TYPE_CHECKING:
    from .observations import Triplet

__all__ = ["NextAction", "Recipe", "RecipeError", "RecipeStep", "next_actions", "read_recipe", "recipe_from_text",
           "store_recipes"]

_HEADER = re.compile(r"^\s*(title|equipment|ingredients)\s*:(.*)$", re.IGNORECASE)
_STEP_NUMBER = re.compile(r"^(\s*)(\d+\s*[.)])")


class RecipeError(MirrorError):
    """A recipe that cannot be carried out as written (a step, its line and why)."""


@dataclass(frozen=True)
class RecipeStep:
    number: int
    line: int
    text: str
    instruction: object          # reasoner.instruct.Instruction
    commands: tuple[str, ...]

    def to_json(self) -> dict:
        return {"step": self.number, "line": self.line, "text": self.text,
                "meaning": str(self.instruction.meaning), "goals": list(self.instruction.goals),
                "referents": list(self.instruction.referents), "commands": list(self.commands)}


@dataclass(frozen=True)
class Recipe:
    name: str
    source: str
    title: str | None
    kitchen: tuple[str, ...] | None      # declared objects, or None (open kitchen)
    objects: tuple[str, ...]             # present while planning
    steps: tuple[RecipeStep, ...]
    plan: object                         # reasoner.observations.Plan
    episode: object                      # reasoner.macfg.TreebankEpisode
    notes: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"recipe": self.name, "source": self.source, "title": self.title,
                "kitchen": None if self.kitchen is None else list(self.kitchen), "objects": list(self.objects),
                "steps": [s.to_json() for s in self.steps], "commands": [str(c) for c in self.plan.commands],
                "trees": [e.forest.to_penn() for e in self.episode.entries][-1:], "notes": list(self.notes)}


def _position(text: str, column: int) -> tuple[int, int]:
    """(line, column) of a 1-based column counted over the whole text."""
    offset = column - 1
    return text.count("\n", 0, offset) + 1, offset - (text.rfind("\n", 0, offset) + 1) + 1


def _relocated(exc: MirrorError, source: str, original: str) -> MirrorError:
    if exc.column is None or exc.line != 1:
        return type(exc)(exc.message, source=source)
    line, column = _position(original, exc.column)
    return type(exc)(exc.message, source=source, line=line, column=column, text=original)


def _split(text: str, source: str):
    """(title, kitchen or None, the method with every other line blanked to spaces)."""
    title, kitchen, method = None, None, []
    for lineno, line in enumerate(text.split("\n"), 1):
        m = _HEADER.match(line)
        if line.lstrip().startswith("#") or m:
            method.append(" " * len(line))
            if m and m.group(1).lower() == "title":
                title = m.group(2).strip() or None
            elif m:
                names = [n.strip().lower() for n in m.group(2).split(",") if n.strip()]
                bad = [n for n in names if not re.fullmatch(r"[a-z_][a-z0-9_]*", n)]
                if bad:
                    raise RecipeError(f"{m.group(1)}: {bad[0]!r} is not an object name (one word a name, "
                                      "names separated by commas)", source=source, line=lineno)
                kitchen = (kitchen or []) + names
            continue
        n = _STEP_NUMBER.match(line)
        method.append(line if n is None else n.group(1) + " " * len(n.group(2)) + line[n.end():])
    return title, None if kitchen is None else tuple(dict.fromkeys(kitchen)), "\n".join(method)


def _sentences(prep, method: str) -> list[list]:
    """The prepared tokens cut at each full stop (which the tokeniser reads as "then")."""
    out, current = [], []
    for t in prep.tokens:
        if t.word == "then" and method[t.column - 1] in ".;":
            if current:
                out.append(current)
            current = []
        else:
            current.append(t)
    if current:
        out.append(current)
    return out


def recipe_from_text(mind, text: str, source: str = "<recipe>", name: str | None = None,
                     objects=(), grammar=None, time_limit: float | None = 60.0, horizon: int = 30) -> Recipe:
    """Read, plan and parse a recipe (see the module's doc); ``objects``: present besides the
    declared kitchen (or, without one, besides those the recipe names)."""
    from .instruct import plan_goals, prepare, read_prepared
    from .macfg import (
        OnlineParser,
        episode_from_parser,
        episode_name,
        triplets_from_commands,
    )
    from .observations import Plan
    title, kitchen, method = _split(text, source)
    if not method.strip():
        raise RecipeError("the recipe has no method: write its steps as sentences ending in a full stop",
                          source=source)
    declared = tuple(dict.fromkeys([*(kitchen or ()), *objects]))
    try:
        prep = prepare(mind, method, declared, grammar)
        steps = []
        for group in _sentences(prep, method):
            start = group[0].column - 1
            end = method.find(".", group[-1].column - 1)
            sentence = method[start:end + 1 if end >= 0 else len(method)].strip()
            ins = read_prepared(mind, prep, group, sentence)
            where = [re.sub(r"\(column (\d+)\)", lambda m: "(line {}, column {})".format(
                *_position(method, int(m.group(1)))), r) for r in ins.referents]
            steps.append((group, sentence, replace(ins, referents=tuple(where))))
    except MirrorError as exc:
        raise _relocated(exc, source, text) from None
    notes = []
    for n, (group, sentence, ins) in enumerate(steps, 1):
        line = _position(method, group[0].column)[0]
        where = f"step {n} (line {line}) {sentence!r}"
        if kitchen is not None:
            for t in group:
                if t.word in ins.objects and t.word not in declared:
                    col = _position(method, t.column)[1]
                    raise RecipeError(f"{where} names the {t.word}, which the kitchen lacks (it has "
                                      f"{', '.join(declared)})", source=source, line=line, column=col, text=text)
            for d in ins.defaults:
                tool, _, why = d.partition(": ")
                raise RecipeError(f"{where} needs a tool that is not present: {why.split(';')[0]}, and the "
                                  f"kitchen ({', '.join(declared)}) has none (a {tool} would do)",
                                  source=source, line=line)
        notes += [f"step {n}: {d}" for d in ins.defaults]
    present = declared if kitchen is not None else tuple(dict.fromkeys(
        [*declared, *(o for _, _, ins in steps for o in ins.objects)]))
    state: tuple[str, ...] = ()
    done, commands = [], []
    for n, (group, sentence, ins) in enumerate(steps, 1):
        line = _position(method, group[0].column)[0]
        try:
            results, state = plan_goals(mind, ins, state, present, time_limit=time_limit, horizon=horizon)
        except PlanningError as exc:
            raise PlanningError(f"step {n} (line {line}) {sentence!r}: {exc.message}", source=source,
                                line=line) from None
        mine = [c for r in results for c in r.plan.commands]
        commands += mine
        done.append(RecipeStep(n, line, sentence, ins, tuple(str(c) for c in mine)))
    plan = Plan(commands=tuple(commands), source="planned", goal=" & ".join(g for s in done for g in s.instruction.goals))
    import warnings

    from .macfg import MACFGWarning
    parser = OnlineParser(lenient=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MACFGWarning)
        for t in triplets_from_commands(plan.commands):
            parser.feed(t)
    name = episode_name(name or Path(source).stem)
    meta = {"kind": "recipe", "source": Path(source).name}
    if title:
        meta["title"] = title
    for s in done:
        meta[f"step{s.number}"] = f"{s.text} => {' ; '.join(s.instruction.goals)}"
    episode = episode_from_parser(name, parser, meta)
    return Recipe(name, source, title, kitchen, present, tuple(done), plan, episode, tuple(notes))


def read_recipe(mind, path, **options) -> Recipe:
    """:func:`recipe_from_text` of a recipe file."""
    return recipe_from_text(mind, read_text(path), str(path), **options)


def store_recipes(bank_path, recipes) -> Path:
    """Add the recipes' episodes to a tree bank file (created when missing; an episode of the
    same name is replaced), atomically."""
    from .macfg import Treebank, read_treebank, write_treebank
    path = Path(bank_path)
    old = read_treebank(path).episodes if path.exists() else ()
    new = [r.episode for r in recipes]
    names = {e.name for e in new}
    return write_treebank(path, Treebank(tuple(e for e in old if e.name not in names) + tuple(new)))


@dataclass(frozen=True)
class NextAction:
    """What followed a sequence of observations in the tree bank: the triplet, how often, its
    share of all continuations, and the episodes it came from (``str(triplet)`` is
    ``"Subject Action Patient"``)."""
    triplet: Triplet
    count: int
    probability: float
    episodes: tuple[str, ...]


def next_actions(bank, done) -> tuple[NextAction, ...]:
    """What the tree bank's episodes (observed or read from recipes alike) did next after the
    observations ``done`` (triplets, or ``"Subject Action Patient"`` strings; compared without
    case), most frequent first. Empty ``done``: how episodes begin."""
    from .observations import Triplet
    from .streams import parse_triplet_line

    def key(t: Triplet) -> tuple[str, str, str]:
        return t.subject.lower(), t.action.lower(), t.patient.lower()

    def triplet(t) -> Triplet:
        if isinstance(t, Triplet):
            return t
        try:
            return parse_triplet_line(str(t))
        except MirrorError as exc:
            raise RecipeError(f"{t!r} is not a triplet 'Subject Action Patient': {exc.message}") from None

    want = [key(triplet(t)) for t in done]
    counts: dict = {}
    for ep in bank.episodes:
        seq = ep.triplets()
        keys = [key(t) for t in seq]
        for i in (range(len(want), len(seq)) if want else range(min(1, len(seq)))):
            if keys[i - len(want):i] == want:
                nxt = seq[i]
                row = counts.setdefault(Triplet(subject=nxt.subject, action=nxt.action, patient=nxt.patient), [0, []])
                row[0] += 1
                if ep.name not in row[1]:
                    row[1].append(ep.name)
    total = sum(c for c, _ in counts.values())
    return tuple(NextAction(t, c, c / total, tuple(eps))
                 for t, (c, eps) in sorted(counts.items(), key=lambda kv: (-kv[1][0], str(kv[0]))))
