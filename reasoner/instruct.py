"""Told in words: an English instruction becomes goals, a plan and a robot run (issue 27, item 1).

``read_instruction`` parses an imperative with the instruction grammar
(``corpora/instructions/english.ccg``, whose objects are the Mind lexicon's entity entries) into
a goal of the planner's typed λ-calculus (``divided(tomato) & on_top(tomato,plate)``) or, when
the sentence says "then" (or a full stop separates sentences), an ordered sequence of goals
(``then(p, q)``). ``instruct`` plans each goal in turn from the state the previous plan reached
(its hands included) and runs the whole plan on an executor when asked.

Unseen verbs: when the grammar says ``generalize wordnet`` (both ``english.ccg`` and a lexicon
learned from ``corpora/instructions/pairs.jsonl``, :mod:`reasoner.instruct_learn`), a word with no
entry borrows the entry of its nearest known verb by WordNet (``dice`` reads as ``cut``:
``reasoner.ccg.generalize.generalise_word`` with the grammar's verbs as templates; an instruction
verb's meaning is a goal, not its own predicate, so the borrowed entry is used unchanged), reported
in ``Instruction.generalised``. A word with no relative stays an unknown word.

Ambiguity: every reading the grammar finds is kept (``Instruction.alternatives``: meaning,
probability, and why the objects cannot afford it, e.g. "to the tray" read as "into the tray"
when the tray is no container); the most probable reading the objects afford is taken.

Pronouns: "it" (and "them") refers to the last mentioned patient — the first object named after
the most recent verb (a simple antecedent rule: "put the tomato on the plate and hide it" hides
the tomato, not the plate). It is resolved before parsing; with no antecedent, an error.

Objects present: those the sentence names, ``objects`` given, and, for a goal only actions that
need a tool reach (``divided`` needs an edge tool: reasoner/kinds.py), a default tool of that
kind when none is present (``knife`` for an edge tool), reported in ``Instruction.defaults``.
An instrument ("with the knife") is made present and does not change the goal; the plan uses it
rather than another tool of its kind present (a feasibility check given to the planner).

>>> from reasoner import Mind
>>> str(Mind().instruct("cut the tomato and put it on the plate").instruction.meaning)
'divided(tomato) & on_top(tomato,plate)'
"""
from __future__ import annotations

import difflib
import json
import re
import sys
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

from .errors import MirrorError, ParseError, PlanningError, PluginError, ValidationError

ROOT = Path(__file__).resolve().parent.parent
INSTRUCTION_LEXICON = ROOT / "corpora" / "instructions" / "english.ccg"

#: The object a goal gets when it needs a tool of a kind no object present has (else the first
#: object of the lexicon of that kind, alphabetically).
DEFAULT_TOOLS = {"edge_tool": "knife", "stirrer": "spoon"}
PRONOUNS = frozenset({"it", "them"})
_TOKEN = re.compile(r"[^\W\d][\w'-]*|[,.;]|\S+")     # a word is letters (café too), digits, _ ' -

__all__ = [
    "Instruction",
    "InstructionError",
    "InstructionOutcome",
    "Prepared",
    "Reading",
    "describe",
    "instruct",
    "instruction_lexicon",
    "plan_goals",
    "prepare",
    "read_instruction",
    "read_prepared",
    "register",
    "run",
]


class InstructionError(ParseError):
    """An instruction the grammar cannot read, or a reference with nothing to refer to."""


@dataclass(frozen=True)
class Token:
    word: str       # lower-cased
    column: int     # 1-based column in the instruction's text


@dataclass(frozen=True)
class Instruction:
    """What an instruction means: its goals in order, and the objects it needs present."""
    text: str
    tokens: tuple[str, ...]                  # as parsed (pronouns resolved)
    meaning: object                          # the λ-term (a Term)
    goals: tuple[str, ...]                   # in the order asked for (one unless "then")
    objects: tuple[str, ...]                 # present: named, given and default tools
    referents: tuple[str, ...] = ()          # "it (column 31) -> tomato"
    defaults: tuple[str, ...] = ()           # "knife: divided(tomato) needs an edge tool; none named"
    probability: float = 1.0                 # of the reading taken (P(meaning | words))
    readings: int = 1                        # how many meanings the grammar found
    instruments: tuple[str, ...] = ()        # named with "with"/"using": the plan uses these
    alternatives: tuple[Reading, ...] = ()    # every reading, most probable first (the one taken marked)
    generalised: tuple[str, ...] = ()        # "dice := S/NP : ... (generalised from cut via WordNet ...)"

    def to_json(self) -> dict:
        return {"instruction": self.text, "tokens": list(self.tokens), "meaning": str(self.meaning),
                "goals": list(self.goals), "objects": list(self.objects), "referents": list(self.referents),
                "defaults": list(self.defaults), "instruments": list(self.instruments),
                "probability": self.probability, "readings": self.readings,
                "alternatives": [r.to_json() for r in self.alternatives],
                "generalised": list(self.generalised)}


@dataclass(frozen=True)
class Reading:
    """One meaning the grammar gives an instruction: its probability, whether it is the one
    taken, and, when the objects present cannot afford it, why (the planner's kinds)."""
    meaning: str
    probability: float
    taken: bool = False
    unafforded: str | None = None

    def __str__(self):
        mark = "*" if self.taken else " "
        why = f"  (not taken: {self.unafforded})" if self.unafforded else ""
        return f"{mark} P={self.probability:.3f}  {self.meaning}{why}"

    def to_json(self) -> dict:
        return {"meaning": self.meaning, "probability": self.probability, "taken": self.taken,
                "unafforded": self.unafforded}


@dataclass(frozen=True)
class InstructionOutcome:
    """An instruction, the plan of each of its goals in turn, the whole plan, and the run."""
    instruction: Instruction
    steps: tuple                              # reasoner.axioms.PlanResult per goal
    plan: object                              # the whole reasoner.observations.Plan
    report: object = field(default=None)      # ExecutionReport when executed

    def to_json(self) -> dict:
        out = self.instruction.to_json()
        out["plans"] = [{"goal": g, "commands": [str(c) for c in r.plan.commands], "optimal": r.optimal}
                        for g, r in zip(self.instruction.goals, self.steps)]
        out["commands"] = [str(c) for c in self.plan.commands]
        out["source"] = "planned"
        out["goal"] = " & ".join(self.instruction.goals) if len(self.instruction.goals) > 1 else self.instruction.goals[0]
        if self.report is not None:
            out["execution"] = self.report.to_json()
        return out


# --------------------------------------------------------------------------- the grammar

def _entities(lexicon) -> tuple:
    """The lexicon's object entries ``word := N : word``."""
    from .axioms.domain import lexicon_entries
    from .logic.terms import Const
    return tuple(e for e in lexicon_entries(lexicon)
                 if getattr(e.category, "name", None) == "N" and isinstance(e.semantics, Const))


@lru_cache(maxsize=8)
def _instruction_lexicon(entities: tuple, grammar):
    from .ccg import Lexicon
    lexicon = grammar if isinstance(grammar, Lexicon) else Lexicon.load(grammar)
    return lexicon.with_entries(*entities)


def instruction_lexicon(objects_lexicon, grammar=INSTRUCTION_LEXICON):
    """The instruction grammar (a ``.ccg`` path or a ``Lexicon``, e.g. a learned one) with
    ``objects_lexicon``'s objects as its nouns."""
    from .ccg import Lexicon
    return _instruction_lexicon(_entities(objects_lexicon),
                                grammar if isinstance(grammar, Lexicon) else str(grammar))


def _tokens(text: str) -> list[Token]:
    """Words with their columns; a final full stop is dropped, one between sentences reads "then"
    (and a "Then" starting the next sentence is that same "then")."""
    toks = [Token(m.group().lower(), m.start() + 1) for m in _TOKEN.finditer(text)]
    while toks and toks[-1].word == ".":
        toks.pop()
    out: list[Token] = []
    for t in toks:
        if t.word in (".", ";"):
            t = Token("then", t.column)
        elif t.word == "then" and out and out[-1].word == "then" and text[out[-1].column - 1] in ".;":
            continue
        out.append(t)
    return out


def _is_verb(entry) -> bool:
    """An entry taking its patient NP first and making an instruction (S/NP, (S/PP)/NP)."""
    cat = str(entry.category)
    return cat.endswith("/NP") and cat.startswith(("S", "(S")) and "\\" not in cat[:-3]


def _entries(lexicon, word: str) -> tuple:
    """A word's written entries, else those its generators make (a seed's verb categories)."""
    return lexicon.entries_for(word) or lexicon.generated(word)


def _is_object(entry) -> bool:
    return str(entry.category) == "N"


def _is_instrumental(entry) -> bool:
    """The words "with", "using": an instruction modifier taking the instrument NP ((S\\S)/NP)."""
    return str(entry.category) == "(S\\S)/NP"


def _instruments(tokens: list[Token], lexicon) -> list[str]:
    """The first object after each instrumental word."""
    out, expecting = [], False
    for t in tokens:
        entries = lexicon.entries_for(t.word)
        if any(_is_instrumental(e) for e in entries):
            expecting = True
        elif expecting and any(_is_object(e) for e in entries):
            out.append(t.word)
            expecting = False
    return list(dict.fromkeys(out))


@dataclass(frozen=True)
class _UseInstruments:
    """A planner feasibility check: no action uses, as its tool, another object of a named
    instrument's own kind of tool ("cut it with the knife" with a cleaver present uses the knife)."""
    others: frozenset

    def __call__(self, command) -> bool:
        return not command.args or command.args[0] not in self.others


def _instrument_check(mind, ins: Instruction):
    kinds = mind.domain.kinds
    tool_kinds = set()
    for i in ins.instruments:
        own = {k for k in mind.domain.kinds_of(i) if kinds.is_subkind(k, "tool")}
        tool_kinds |= (own - {"tool"}) or own
    others = frozenset(o for o in ins.objects if o not in ins.instruments
                       and any(kinds.is_a(o, k) for k in tool_kinds))
    return _UseInstruments(others) if others else None


def _resolve(tokens: list[Token], lexicon, text: str) -> tuple[list[Token], list[tuple[int, str]]]:
    """Pronouns replaced by the last mentioned patient: the first object after the latest verb
    ("it"), or with "them" all the objects coordinated with it ("cut the tomato and the cucumber,
    then put them on the plate")."""
    out, notes = [], []
    patients: list[str] = []
    phase = None   # "verb": a verb seen, its patient not yet; "phrase"/"and": in the patient's phrase
    for t in tokens:
        entries = _entries(lexicon, t.word)
        if t.word in PRONOUNS and not any(_is_object(e) for e in entries):
            if not patients:
                raise InstructionError(f"'{t.word}' refers to nothing: no object was acted on before it "
                                       "(it means the last mentioned patient)",
                                       source="<instruction>", line=1, column=t.column, text=text)
            these = patients if t.word == "them" else patients[:1]
            notes.append((t.column, f"{t.word} (column {t.column}) -> {' and '.join(these)}"))
            for n, word in enumerate(these):
                out += [Token("and", t.column), Token("the", t.column)] if n else []
                out.append(Token(word, t.column))
            phase = None
            continue
        determiner = any(str(e.category) == "NP/N" for e in entries)
        if any(_is_verb(e) for e in entries):
            phase = "verb"
        elif phase in ("verb", "and") and any(_is_object(e) for e in entries):
            patients = [t.word] if phase == "verb" else patients + [t.word]
            phase = "phrase"
        elif phase == "phrase":
            phase = "and" if t.word == "and" else None
        elif phase == "and" and not determiner:
            phase = None
        out.append(t)
    return out, notes


def _fill_ellipsis(tokens: list[Token], lexicon) -> tuple[list[Token], list[tuple[int, str]]]:
    """A clause after "then" that starts with its object ("Put the apple in the bowl. Then the
    lemon.") gets the verb of the latest clause with a verb and, when it says no more, that clause's
    words after its object ("put the lemon in the bowl"); a note per clause filled."""
    def kind(t: Token) -> str:
        entries = _entries(lexicon, t.word)
        if any(_is_verb(e) for e in entries):
            return "verb"
        if any(_is_object(e) for e in entries) or t.word in PRONOUNS:
            return "object"
        return "det" if any(str(e.category) == "NP/N" for e in entries) else "other"

    def object_end(seg: list[Token], j: int) -> int:
        """The index after the object phrase starting at j (det? object (and det? object)*), or j."""
        k, end = j, j
        while True:
            k += k < len(seg) and kind(seg[k]) == "det"
            if k >= len(seg) or kind(seg[k]) != "object":
                return end
            end = k = k + 1
            if k < len(seg) and seg[k].word == "and" and k + 1 < len(seg) and kind(seg[k + 1]) in ("det", "object"):
                k += 1
                continue
            return end

    segments: list[list[Token]] = [[]]
    for t in tokens:
        if t.word == "then":
            segments.append([t])
        else:
            segments[-1].append(t)
    out, notes = [], []
    verb, rest = None, []
    for seg in segments:
        head = 1 if seg and seg[0].word == "then" else 0
        body = seg[head:]
        verbs = [i for i, t in enumerate(body) if kind(t) == "verb"]
        if verbs:
            v = verbs[-1]
            end = object_end(body, v + 1)
            stop = next((i for i in range(end, len(body)) if body[i].word in ("and", ",")), len(body))
            verb, rest = body[v].word, [t.word for t in body[end:stop]]
        elif head and verb is not None and body and kind(body[0]) in ("det", "object"):
            end = object_end(body, 0)
            if end:
                tail = body[end:]
                own = [t for t in tail if t.word not in ("and", ",")]
                col = body[0].column
                filled = [Token(verb, col), *body[:end], *([] if own else [Token(w, col) for w in rest]), *tail]
                words = [t.word for t in filled]
                while words and words[-1] in ("and", ","):
                    words.pop()
                notes.append((col, f"ellipsis (column {col}) -> {' '.join(words)}"))
                body = filled
        out += seg[:head] + body
    return out, notes


def resolve(tokens: list[Token], lexicon, text: str) -> tuple[list[Token], tuple[tuple[int, str], ...]]:
    """Elided verbs filled in, then pronouns resolved (:func:`_fill_ellipsis`, :func:`_resolve`):
    the words the grammar parses, and a (column, note) for each word supplied."""
    tokens, elided = _fill_ellipsis(tokens, lexicon)
    tokens, referents = _resolve(tokens, lexicon, text)
    return tokens, tuple(sorted(elided + referents))


def _verb_templates(lexicon) -> dict:
    """Verb → {category: its best entry}: what an unseen verb may borrow."""
    out: dict = {}
    for e in lexicon.entries:
        if _is_verb(e) and e.semantics is not None:
            best = out.setdefault(e.word, {}).get(e.category)
            if best is None or e.weight > best.weight:
                out[e.word][e.category] = e
    return out


def _generalise(lexicon, words: list[str]):
    """The lexicon with entries for the words it lacks that WordNet relates to one of its verbs
    (see the module's doc), and whether it made any."""
    from .logic.terms import NAME
    # a word no constant can be named after ('!', ':', '&', 'café') is no verb to borrow a meaning
    # for: it stays unknown, and the unknown word's error names it with its column
    unknown = [w for w in dict.fromkeys(words) if w not in PRONOUNS and not _entries(lexicon, w)
               and NAME.match(w.lower())]
    if not unknown or lexicon.generalize != "wordnet":
        return lexicon, False
    from .ccg.generalize import generalise_word, resource
    wordnet = resource("wordnet", "the instruction grammar's 'generalize wordnet'",
                       "an unseen verb stays unknown")
    if wordnet is None:      # warned once; the unknown word's error says the rest
        return lexicon, False
    templates = _verb_templates(lexicon)
    made = [g for w in unknown for g in generalise_word(lexicon, w, wordnet, templates=templates)
            if g.source is not None]   # a relative's entry; not the bare template or a noun guess
    return lexicon.with_entries(*(g.entry for g in made)), bool(made)


def _error_at(message: str, tok: Token, text: str) -> InstructionError:
    return InstructionError(message, source="<instruction>", line=1, column=tok.column, text=text)


def _parses(lexicon, words: list[str]) -> list:
    from .ccg import parse
    from .errors import CCGParseError
    try:
        return parse(lexicon, words, k=5, generalize=False)
    except CCGParseError:
        return []


def _unreadable(lexicon, tokens: list[Token], text: str) -> InstructionError:
    """The tokens no reading places: between the longest prefix and the longest suffix that parse."""
    words = [t.word for t in tokens]
    n = len(words)
    start = next((k for k in range(n - 1, 0, -1) if _parses(lexicon, words[:k])), 0)
    end = next((m for m in range(start + 1, n) if _parses(lexicon, words[m:])), n)
    if start == 0 and end == n:   # no part reads on its own
        return _error_at(f"cannot read the instruction {' '.join(words)!r}: no reading of the grammar covers "
                         "it (an unfinished instruction, or words out of order)", tokens[0], text)
    left = " ".join(words[start:end])
    where = f"after {' '.join(words[:start])!r}" if start else f"before {' '.join(words[end:])!r}"
    message = f"cannot place {left!r} {where} (the grammar reads no instruction with it there)"
    if end == n and start:
        message = f"cannot place {left!r} after {' '.join(words[:start])!r} (incomplete, or not an instruction)"
    return _error_at(message, tokens[start], text)


def _tidy(term):
    """A meaning with repeated conjuncts said once ("chop the carrot until it is divided" is
    ``divided(carrot)``), inside ``then`` too."""
    from .logic import conjuncts
    from .logic.ops import app, conj, uncurry
    from .logic.terms import Const
    head, args = uncurry(term)
    if isinstance(head, Const) and head.name == "then" and len(args) == 2:
        return app(head, _tidy(args[0]), _tidy(args[1]))
    parts = conjuncts(term)
    once = list(dict.fromkeys(parts))
    return term if len(once) == len(parts) else conj(*once)


def _goals(term) -> list:
    """The goals of a meaning in order: ``then(p, q)`` is p, then q's."""
    from .logic.ops import uncurry
    from .logic.terms import Const
    head, args = uncurry(term)
    if isinstance(head, Const) and head.name == "then" and len(args) == 2:
        return _goals(args[0]) + _goals(args[1])
    return [term]


def _known_objects(mind) -> tuple[str, ...]:
    from .axioms.affordances import lexicon_objects
    return lexicon_objects(mind.lexicon)


def _default_tools(mind, goals: list, objects: list[str]) -> list[tuple[str, str]]:
    """(tool, why) for each goal atom that only actions needing a tool reach, when no object
    present is of that kind."""
    from .axioms.planner import planning_actions
    from .kinds import kind_phrase
    from .logic import literals
    kinds = mind.domain.kinds
    actions = planning_actions(mind.domain)
    known = _known_objects(mind)
    out = []
    for goal in goals:
        for positive, atom in literals(goal):
            pred = str(atom).split("(", 1)[0]
            makers = sorted(a.name for a in actions if positive and any(x.pred == pred for x in a.adds))
            needs = [kinds.needs(a) for a in makers]
            tools = {n[0] for n in needs if n and (n[0] == "tool" or kinds.is_subkind(n[0], "tool"))}
            if not makers or len(tools) != 1 or not all(n and n[0] in tools for n in needs):
                continue
            kind = tools.pop()
            if any(kinds.is_a(o, kind) for o in objects + [t for t, _ in out]):
                continue
            tool = DEFAULT_TOOLS.get(kind)
            if tool is None or tool not in known:
                tool = next((o for o in known if kinds.is_a(o, kind)), None)
            if tool is None:
                continue   # the planner will say that nothing can reach the goal
            out.append((tool, f"{atom} needs {kind_phrase(kind)}; none named"))
    return out


def _unafforded(mind, goals: list) -> str | None:
    """Why no action the planner has could make some goal atom with these arguments, by their
    kinds ("tray is a surface, not a container"), or None. Only the arguments the atom names
    are judged: a reading is kept unless the kinds rule it out."""
    from .axioms.planner import planning_actions
    from .kinds import kind_phrase
    from .logic import literals
    from .logic.ops import uncurry
    kinds = mind.domain.kinds
    actions = planning_actions(mind.domain)
    for goal in goals:
        for positive, atom in literals(goal):
            if not positive:
                continue
            head, args = uncurry(atom)
            names = [str(a) for a in args]
            verdicts = []   # per action making the atom: what its kinds rule out (empty: nothing)
            for a in actions:
                for eff in a.adds:
                    if eff.pred == str(head) and len(eff.args) == len(names):
                        bound = dict(zip(eff.args, names))
                        verdicts.append([f"{bound[p]} is {kinds.describe(bound[p])}, not {kind_phrase(k)}"
                                         for p, k in zip(a.params, kinds.needs(a.name) or ())
                                         if p in bound and not kinds.is_a(bound[p], k)])
            if verdicts and all(verdicts):
                return f"{atom}: {'; '.join(dict.fromkeys(x for v in verdicts for x in v))}"
    return None


@dataclass(frozen=True)
class Prepared:
    """An instruction text made ready to parse: the grammar with the objects and any verbs
    borrowed from WordNet, the tokens with pronouns resolved, and what "it" referred to."""
    text: str
    lexicon: object
    tokens: tuple[Token, ...]
    referents: tuple[tuple[int, str], ...]   # (column, "it (column 31) -> tomato")
    objects: tuple[str, ...]
    generalised: bool


def prepare(mind, text: str, objects=(), grammar=None) -> Prepared:
    """Check the objects and words of ``text``, borrow entries for unseen verbs and resolve its
    pronouns (the first half of :func:`read_instruction`; a recipe reads its sentences from one)."""
    if isinstance(objects, str):
        raise ValidationError("objects is a list of names, not one string")
    if not isinstance(text, str) or not text.strip():
        raise InstructionError("empty instruction: say what to do, e.g. \"cut the tomato\"")
    lexicon = instruction_lexicon(mind.lexicon, INSTRUCTION_LEXICON if grammar is None else grammar)
    known = _known_objects(mind)
    for name in objects:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=3)
            hint = f"; did you mean {' or '.join(close)}?" if close else ""
            raise ValidationError(f"unknown object {name!r}: not an object of the lexicon{hint}")
    tokens = _tokens(text)
    lexicon, generalised = _generalise(lexicon, [t.word for t in tokens])
    for t in tokens:
        if t.word not in PRONOUNS and not lexicon.entries_for(t.word):
            close = difflib.get_close_matches(t.word, lexicon.words, n=3)
            hint = f"; did you mean {' or '.join(close)}?" if close else ""
            unseen = " (and WordNet relates it to none of the grammar's verbs)" if lexicon.generalize else ""
            raise _error_at(f"unknown word {t.word!r}: neither an object the mind knows nor a word of the "
                            f"instruction grammar{unseen}{hint}", t, text)
    tokens, referents = resolve(tokens, lexicon, text)
    return Prepared(text, lexicon, tuple(tokens), referents, tuple(objects), generalised)


def read_prepared(mind, prep: Prepared, tokens=None, text: str | None = None) -> Instruction:
    """Parse prepared tokens (all of ``prep``'s, or a part such as one sentence of a recipe, whose
    ``text`` it then is) into an :class:`Instruction` (the second half of :func:`read_instruction`)."""
    tokens = list(prep.tokens if tokens is None else tokens)
    text = prep.text if text is None else text
    lexicon = prep.lexicon
    words = [t.word for t in tokens]
    parses = _parses(lexicon, words)
    if not parses:
        raise _unreadable(lexicon, tokens, prep.text)
    named = [w for w in dict.fromkeys(words) if any(_is_object(e) for e in lexicon.entries_for(w))]
    present = list(dict.fromkeys([*named, *prep.objects]))
    readings = []   # (parse, goals, default tools, why not afforded)
    merged: dict = {}   # tidied meanings that coincide are one reading (their probabilities summed)
    for p in parses:
        p = replace(p, semantics=_tidy(p.semantics))
        first = merged.setdefault(str(p.semantics), p)
        if first is not p:
            merged[str(p.semantics)] = replace(first, probability=first.probability + p.probability)
    parses = list(merged.values())
    for p in parses:
        goals = _goals(p.semantics)
        tools = _default_tools(mind, goals, present)
        why = _unafforded(mind, goals) if len(parses) > 1 else None
        readings.append((p, goals, tools, why))
    taken = next((r for r in readings if r[3] is None), readings[0])
    best, goals, tools, _ = taken
    from .ccg.generalize import generalised as borrowed
    notes = tuple(f"{e.word} := {e.category} : {e.semantics}  ({e.provenance})"
                  for e in dict.fromkeys(borrowed(best.derivation))) if prep.generalised else ()
    alternatives = tuple(Reading(str(p.semantics), p.probability, r is taken, why)
                         for r in readings for p, _, _, why in [r])
    columns = {t.column for t in tokens}
    referents = tuple(note for column, note in prep.referents if column in columns)
    return Instruction(text, tuple(words), best.semantics, tuple(str(g) for g in goals),
                       tuple(present + [t for t, _ in tools]), referents,
                       tuple(f"{t}: {why}" for t, why in tools), best.probability, len(parses),
                       tuple(_instruments(tokens, lexicon)), alternatives, notes)


def read_instruction(mind, text: str, objects=(), grammar=None) -> Instruction:
    """Parse ``text`` into its goals and the objects it needs (see the module's doc).
    ``grammar``: the instruction lexicon (a ``.ccg`` path or a ``Lexicon``; default
    ``corpora/instructions/english.ccg``)."""
    return read_prepared(mind, prepare(mind, text, objects, grammar))


# --------------------------------------------------------------------------- planning and running

def plan_goals(mind, ins: Instruction, state, objects, time_limit: float | None = 60.0,
               horizon: int = 30) -> tuple[list, tuple[str, ...]]:
    """Plan an instruction's goals in order, each from the state the previous plan reached (the
    robot's hands included), the named instruments the tools used: the planner's result per
    goal, and the state reached."""
    from .axioms import plan as asp_plan
    from .axioms.planner import replay
    state = tuple(state)
    results = []
    feasible = _instrument_check(mind, ins)
    for goal in ins.goals:
        result = asp_plan(mind.domain, goal, init=state, objects=tuple(objects), time_limit=time_limit,
                          horizon=horizon, feasible=feasible)
        results.append(result)
        state = replay(mind.domain, [a for step in result.actions for a in step], state).final.all
    return results, state


def instruct(mind, text: str, objects=(), execute: str | None = None, time_limit: float | None = 60.0,
             horizon: int = 30, stream=None, grammar=None, **executor_options) -> InstructionOutcome:
    """Read ``text``, plan its goals in order (each from the state the previous plan reached,
    the robot's hands included) and, with ``execute`` (``baxter``, ``log``), run the whole plan.
    Every goal is planned before anything runs: a bad or impossible request runs nothing.
    ``grammar``: the instruction lexicon, as for :func:`read_instruction`."""
    from .observations import Plan
    if execute is not None:   # an unknown executor is refused before planning
        from . import plugins
        plugins.get_executor(execute)
    ins = read_instruction(mind, text, objects, grammar)
    steps, _ = plan_goals(mind, ins, (), ins.objects, time_limit=time_limit, horizon=horizon)
    whole = Plan(commands=tuple(c for r in steps for c in r.plan.commands), source="planned",
                 goal=" & ".join(ins.goals))
    outcome = InstructionOutcome(ins, tuple(steps), whole)
    return outcome if execute is None else run(outcome, execute, stream=stream, **executor_options)


def run(outcome: InstructionOutcome, executor: str, stream=None, **options) -> InstructionOutcome:
    """The outcome with its whole plan run on ``executor`` (``stream``: where ``log`` writes)."""
    from . import plugins
    plugin = plugins.get_executor(executor)
    if executor == "log" and stream is not None:
        options.setdefault("stream", stream)
    try:
        report = plugin.execute(outcome.plan, **options)
    except MirrorError:
        raise
    except Exception as exc:
        raise PluginError(f"executor {executor!r} crashed: {type(exc).__name__}: {exc}") from exc
    return replace(outcome, report=report)


# --------------------------------------------------------------------------- command line

def describe(ins: Instruction) -> str:
    """An instruction's reading as text: meaning, readings when more than one, words borrowed
    from WordNet, referents, default tools, instruments and objects."""
    lines = [f"meaning: {ins.meaning}"]
    if len(ins.alternatives) > 1:
        lines.append(f"ambiguous: {len(ins.alternatives)} readings (* the one taken)")
        lines += [f"  {r}" for r in ins.alternatives]
    lines += [f"generalised: {g}" for g in ins.generalised]
    lines += [f"referent: {r}" for r in ins.referents]
    lines += [f"default: {d}" for d in ins.defaults]
    if ins.instruments:
        lines.append(f"instruments: {', '.join(ins.instruments)}")
    lines.append(f"objects: {', '.join(ins.objects)}")
    return "\n".join(lines)


def register(subparsers) -> None:
    p = subparsers.add_parser("instruct", help="read an English instruction, plan it and (optionally) run it",
                              description="Parses an imperative with the instruction grammar "
                                          "(corpora/instructions/english.ccg), shows its meaning (goals; "
                                          "'then' orders them), plans each goal in turn and runs the plan.")
    p.add_argument("instruction", nargs="?", help='e.g. "cut the tomato with the knife and put it on the plate"')
    p.add_argument("--recipe", metavar="FILE", help="read a recipe file instead (reasoner/recipes.py): its steps, "
                                                    "their plans and the MACFG trees of carrying it out")
    p.add_argument("--treebank", metavar="BANK", help="with --recipe: add the recipe's episode to this tree bank "
                                                      "(created when missing)")
    p.add_argument("--objects", default="", help="comma-separated objects present besides those named")
    p.add_argument("--lexicon", help="the objects' and actions' lexicon (default corpora/maniac/seed.ccg)")
    p.add_argument("--grammar", help="the instruction lexicon (default corpora/instructions/english.ccg; "
                                     "e.g. one learned by 'python -m reasoner.instruct_learn')")
    p.add_argument("--execute", metavar="EXECUTOR", help="run the plan on this executor (baxter, log)")
    p.add_argument("--time-limit", type=float, default=60.0, metavar="S", help="planning time limit per goal")
    p.add_argument("--json", action="store_true", help="meaning, goals, objects, plans and the run as JSON")
    p.set_defaults(func=cmd_instruct)


def _cmd_recipe(args, mind, objects, grammar) -> int:
    from .fileio import check_writable
    from .recipes import read_recipe, store_recipes
    if args.treebank:
        check_writable(args.treebank)
    try:
        recipe = read_recipe(mind, args.recipe, objects=objects, grammar=grammar, time_limit=args.time_limit)
    except PlanningError as exc:
        return _no_plan(args, exc)
    report = None
    if args.execute:
        from . import plugins
        plugin = plugins.get_executor(args.execute)
        report = plugin.execute(recipe.plan, **(
            {"stream": sys.stderr} if args.execute == "log" else _shown(args, recipe.plan, plugin)))
    if args.treebank:
        store_recipes(args.treebank, [recipe])
    if args.json:
        out = recipe.to_json()
        if report is not None:
            out["execution"] = report.to_json()
        print(json.dumps(out, indent=2))
    else:
        print(f"recipe {recipe.name}" + (f": {recipe.title}" if recipe.title else ""))
        print(f"objects: {', '.join(recipe.objects)}")
        for step in recipe.steps:
            print(f"step {step.number} (line {step.line}): {step.text}")
            print(f"  meaning: {step.instruction.meaning}")
            for r in step.instruction.referents:
                print(f"  referent: {r}")
            for c in step.commands:
                print(f"    {c}")
        for n in recipe.notes:
            print(f"default: {n}")
        forest = recipe.episode.entries[-1].forest.to_penn() if recipe.episode.entries else ""
        print(f"trees: {forest}")
        if args.treebank:
            print(f"stored episode {recipe.name} ({len(recipe.episode.entries)} observations) in {args.treebank}")
        if report is not None:
            from .cli_core import _summary
            print(_summary(report))
    return 0 if report is None or report.success else 1


def _no_plan(args, exc: PlanningError) -> int:
    """A goal no plan reaches is a failed result, said as ``mirror plan`` says it: one line
    ``mirror: no plan ...`` on stderr (with ``--json`` also ``{"plan": null, "reason": ...}``),
    exit 1 (docs/cli.md), not a bad-input error (exit 2)."""
    if args.json:
        print(json.dumps({"plan": None, "steps": None, "reason": str(exc)}))
    print(f"mirror: {exc}", file=sys.stderr)
    return 1


def _shown(args, plan, plugin=None) -> dict:
    """The executor options that make the run say each command as it starts and ends, on stderr
    (``cli_core.CommandLines``; stdout keeps the plan and the summary): for an executor taking
    ``progress`` (baxter), nothing for the others (the log executor prints its own lines)."""
    from . import plugins
    from .cli_core import CommandLines
    plugin = plugin if plugin is not None else plugins.get_executor(args.execute)
    return CommandLines(args.execute, len(plan.commands), sys.stderr,
                        quiet=getattr(args, "quiet", False)).options(plugin)


def cmd_instruct(args) -> int:
    from .mind import Mind
    mind = Mind(args.lexicon) if args.lexicon else Mind()
    objects = [o.strip() for o in args.objects.split(",") if o.strip()]
    if args.execute:   # an unknown executor is bad input: refused before anything is printed
        from . import plugins
        plugins.get_executor(args.execute)
    grammar = None
    if args.grammar:
        from .ccg import Lexicon
        grammar = Lexicon.load(args.grammar)
    if (args.instruction is None) == (args.recipe is None):
        raise ValidationError("give an instruction or --recipe FILE (one of them)")
    if args.treebank and not args.recipe:
        raise ValidationError("--treebank goes with --recipe")
    if args.recipe:
        return _cmd_recipe(args, mind, objects, grammar)
    try:
        out = instruct(mind, args.instruction, objects, time_limit=args.time_limit, grammar=grammar)
    except PlanningError as exc:
        return _no_plan(args, exc)
    if args.json:
        if args.execute:
            out = run(out, args.execute, stream=sys.stderr, **_shown(args, out.plan))
        print(json.dumps(out.to_json(), indent=2))
    else:
        ins = out.instruction
        print(describe(ins))
        for i, (goal, r) in enumerate(zip(ins.goals, out.steps), 1):
            label = f"goal {i}: " if len(ins.goals) > 1 else "goal: "
            print(f"{label}{goal}")
            for c in r.plan.commands:
                print(f"  {c}")
        if args.execute:
            sys.stdout.flush()
            out = run(out, args.execute, **_shown(args, out.plan))
            from .cli_core import _summary
            print(_summary(out.report))
    return 0 if out.report is None or out.report.success else 1
