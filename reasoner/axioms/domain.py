"""A reasoning domain: the action schemas of a lexicon plus the axioms, as one ASP program."""
from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import MirrorError, ReasoningError
from ..fileio import read_text
from ..kinds import Kinds
from .asp import asp_string, check_program, encoding
from .compiler import ActionSchema, AxiomRule, compile_action, compile_axiom

__all__ = ["Domain", "ReasoningWarning", "actions_from_lexicon", "is_action_category", "lexicon_entries", "read_axioms"]

_NAMED = re.compile(r"^\s*([A-Za-z][A-Za-z0-9_\-]*)\s*:\s*(?!=)(.*)$")
# `[static|causal] [NAME] [when TRIGGER, ...]: FORMULA` (the kind keyword needs a space after it)
_KIND = re.compile(r"^\s*(static|causal)\s+(.*)$")
_TRIGGERED = re.compile(r"^\s*(?:([A-Za-z][A-Za-z0-9_\-]*)\s+)?when\s+([^:]+?)\s*:(?!=)\s*(.*)$")
_DECLARED = re.compile(r'^axiom\("((?:[^"\\]|\\.)*)",(static|causal)\)\.', re.MULTILINE)


class ReasoningWarning(UserWarning):
    """Input the reasoner uses but that probably does not do what was meant (an ``.lp`` part
    that is never grounded, rules that see no state)."""


@dataclass(frozen=True)
class Domain:
    """Actions (from a lexicon) and axioms (shipped, and the user's in either notation).

    ``thesis`` switches the four axioms A1–A4 on, ``commonsense`` the added common sense of
    ``commonsense.lp``; ``asp`` holds user rules written directly in ASP as (source, text).
    """
    actions: tuple[ActionSchema, ...] = ()
    axioms: tuple[AxiomRule, ...] = ()
    asp: tuple[tuple[str, str], ...] = ()
    thesis: bool = True
    commonsense: bool = True
    skipped: tuple[str, ...] = field(default=(), compare=False)
    kinds: Kinds = field(default_factory=Kinds)   # affordances (reasoner/kinds.py)

    @classmethod
    def from_lexicon(cls, lexicon, observed=(), **kw) -> "Domain":
        """The actions of a lexicon, with its kinds (``kind``/``argkinds`` statements) and the
        argument kinds learned from ``observed`` training pairs for actions it declares none for."""
        from .affordances import domain_kinds
        actions, skipped = actions_from_lexicon(lexicon)
        kw.setdefault("kinds", domain_kinds(lexicon, actions, observed))
        return cls(actions=actions, skipped=skipped, **kw)

    def kinds_of(self, obj: str) -> tuple[str, ...]:
        """The kinds of an object (sorted; empty when unknown): see ``reasoner.kinds``."""
        return tuple(sorted(self.kinds.kinds_of(obj) or ()))

    def with_axioms(self, *paths_or_texts) -> "Domain":
        """This domain plus the axioms of files (``.lp``: ASP; otherwise logic notation)."""
        rules, asp = list(self.axioms), list(self.asp)
        for item in paths_or_texts:
            path = Path(item)
            text = read_text(path)
            if path.suffix == ".lp":
                check_program(text, source=str(path))
                from .diagnose import lp_warnings  # late: diagnose reads Domain
                for message in lp_warnings(text, source=str(path)):
                    warnings.warn(f"mirror: warning: {message}", ReasoningWarning, stacklevel=2)
                asp.append((str(path), text))
            else:
                rules.extend(read_axioms(text, source=str(path)))
        return replace(self, axioms=tuple(rules), asp=tuple(asp))

    def action(self, name: str) -> ActionSchema:
        for a in self.actions:
            if a.name == name:
                return a
        raise ReasoningError(f"no action {name!r} in the domain (known: {', '.join(a.name for a in self.actions)})")

    def axiom_program(self) -> str:
        """The time layer and every axiom: the program deduction grounds."""
        parts = [encoding("time.lp")]
        if self.thesis:
            parts.append(encoding("thesis.lp"))
        if self.commonsense:
            parts.append(encoding("commonsense.lp"))
        if self.axioms:
            text = ["% ---- user axioms (compiled from logic notation)\n#program base.\n"]
            text += [f"axiom({asp_string(r.name)},{r.kind}).\n" for r in self.axioms]
            for program in ("state", "step"):
                rules = [r.asp() for r in self.axioms if r.program == program]
                if rules:
                    text.append(f"#program {program}(t).\n" + "".join(rules))
            parts.append("".join(text))
        for source, text in self.asp:
            parts.append(f"% ---- user axioms from {source}\n#program base.\n{text}\n")
        return "\n".join(parts)

    def laws(self) -> tuple[tuple[str, str], ...]:
        """(name, kind) of every axiom in force, shipped and the user's in logic notation; the kind
        is ``static`` or ``causal`` (the shipped files declare theirs as ``axiom(Name,Kind)``)."""
        out = []
        for flag, name in ((self.thesis, "thesis.lp"), (self.commonsense, "commonsense.lp")):
            if flag:
                out += _DECLARED.findall(encoding(name))
        return tuple(out) + tuple((r.name, r.kind) for r in self.axioms)

    def planning_program(self, actions: tuple[ActionSchema, ...] | None = None) -> str:
        """Deduction's program plus the body, the action schemas and the planning layer."""
        actions = self.actions if actions is None else actions
        from .affordances import kinded_positions
        schemas = "".join(a.asp(kinded_positions(self.kinds, a.name)) for a in actions)
        if any(kinded_positions(self.kinds, a.name) for a in actions):
            schemas += encoding("kinds.lp")
        from .body import asp_program as body_program   # the body model (body.toml) and body.lp
        return "\n".join([self.axiom_program(), body_program(actions),
                          "% ---- action schemas (compiled from the lexicon)\n#program base.\n" + schemas,
                          encoding("planning.lp")])


def read_axioms(text: str, source: str = "<axioms>") -> list[AxiomRule]:
    """Axioms in logic notation, one per line; ``#``/``%`` start comments::

        [static|causal] [name] [when trigger, ...]: formula      (or just: [static|causal] formula)

    ``static`` (the default) holds in every state; ``causal`` fires at a step that initiates a
    trigger (an atom of the body, in the formula's variables; default: any positive body atom).
    """
    rules = []
    for lineno, line in enumerate(text.splitlines(), 1):
        body = line.split("#", 1)[0].split("%", 1)[0].strip()
        if not body:
            continue
        try:
            kind, name, triggers, formula = _axiom_line(body)
            rules.append(compile_axiom(formula, name or f"{Path(source).stem}:{lineno}", kind, triggers))
        except MirrorError as exc:
            raise ReasoningError(exc.message, source=source, line=lineno, column=exc.column,
                                 text=text if exc.column else None) from None
    return rules


def _axiom_line(body: str) -> tuple[str, str | None, list[str], str]:
    """(kind, name or None, trigger texts, formula) of one axiom line."""
    kind, rest = "static", body
    m = _KIND.match(body)
    if m and not m.group(2).startswith(":"):
        kind, rest = m.group(1), m.group(2)
    else:
        word = re.match(r"^([A-Za-z]+)\s+(?:[A-Za-z][A-Za-z0-9_\-]*\s*(?:when\b[^:]*)?):(?!=)", body)
        if word:
            from .diagnose import suggest  # late: diagnose reads Domain
            raise ReasoningError(f"unknown axiom kind {word.group(1)!r} (static or causal)"
                                 f"{suggest(word.group(1), ('static', 'causal'))}", column=1)
    m = _TRIGGERED.match(rest)
    if m:
        return kind, m.group(1), _split_atoms(m.group(2)), m.group(3)
    m = _NAMED.match(rest)
    if m:
        return kind, m.group(1), [], m.group(2)
    return kind, None, [], rest


def _split_atoms(text: str) -> list[str]:
    """``divided(y), on_top(x,y)`` (or with ``&``) -> the atoms' texts (commas inside brackets kept)."""
    out, depth, start = [], 0, 0
    for i, c in enumerate(text + ","):
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
        elif c in ",&" and depth == 0:
            if text[start:i].strip():
                out.append(text[start:i].strip())
            start = i + 1
    if not out:
        raise ReasoningError("'when' names no trigger atom")
    return out


def lexicon_entries(lexicon) -> list:
    """The entries of a CCG lexicon (whatever container it keeps them in), in a stable order."""
    entries = getattr(lexicon, "entries", None)
    if callable(entries):
        entries = entries()
    if entries is None:
        entries = list(lexicon)
    if isinstance(entries, dict):
        entries = [e for v in entries.values() for e in (v if isinstance(v, (list, tuple)) else [v])]
    return sorted(entries, key=lambda e: (e.word, str(e.category), str(e.semantics)))


def is_action_category(category) -> bool:
    """True for categories of actions: ``AP`` after taking noun phrases (``(AP\\NP)/NP``, ``AP\\NP``)."""
    cat, args = category, 0
    while hasattr(cat, "result") and hasattr(cat, "arg"):
        if getattr(cat.arg, "name", None) not in ("NP", "N"):
            return False
        cat, args = cat.result, args + 1
    return args > 0 and getattr(cat, "name", None) == "AP"


def actions_from_lexicon(lexicon) -> tuple[tuple[ActionSchema, ...], tuple[str, ...]]:
    """Every λ-entry of the lexicon that compiles to an action, one schema per predicate.

    Several entries for one predicate with different effects: the highest weight wins (ties:
    the alphabetically first meaning); the others are listed as skipped.
    """
    from ..logic.terms import Lam
    best: dict[str, tuple[float, str, ActionSchema]] = {}
    skipped = []
    for entry in lexicon_entries(lexicon):
        if not isinstance(entry.semantics, Lam) or not is_action_category(entry.category):
            continue  # objects, nouns, connectives: not actions
        try:
            schema = compile_action(entry.semantics, word=entry.word)
        except ReasoningError as exc:
            skipped.append(f"{entry.word} := {entry.category} : {entry.semantics}  ({exc.message})")
            continue
        weight = float(getattr(entry, "weight", 0.0) or 0.0)
        key = (-weight, str(entry.semantics))
        old = best.get(schema.name)
        if old is None or key < old[:2]:
            if old is not None and old[2].signature != schema.signature:
                skipped.append(f"{old[2].word} : {old[2].source}  (outweighed by {entry.word})")
            best[schema.name] = (key[0], key[1], schema)
        elif old[2].signature != schema.signature:
            skipped.append(f"{entry.word} : {entry.semantics}  (outweighed by {old[2].word})")
    return tuple(best[n][2] for n in sorted(best)), tuple(skipped)
