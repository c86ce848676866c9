"""A reasoning domain: the action schemas of a lexicon plus the axioms, as one ASP program."""
from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import clingo
from clingo import ast

from ..ccg.category import is_action_category
from ..errors import MirrorError, ReasoningError
from ..fileio import read_text
from ..kinds import Kinds
from .asp import asp_string, check_program, encoding
from .compiler import ActionSchema, AxiomRule, compile_action, compile_axiom

__all__ = ["Domain", "Law", "ReasoningWarning", "actions_from_lexicon", "derivable", "is_action_category",
           "lexicon_entries", "program_laws", "read_axioms"]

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
    def from_lexicon(cls, lexicon, observed=(), **kw) -> Domain:
        """The actions of a lexicon, with its kinds (``kind``/``argkinds`` statements) and the
        argument kinds learned from ``observed`` training pairs for actions it declares none for."""
        from .affordances import domain_kinds
        actions, skipped = actions_from_lexicon(lexicon)
        kw.setdefault("kinds", domain_kinds(lexicon, actions, observed))
        return cls(actions=actions, skipped=skipped, **kw)

    def kinds_of(self, obj: str) -> tuple[str, ...]:
        """The kinds of an object (sorted; empty when unknown): see ``reasoner.kinds``."""
        return tuple(sorted(self.kinds.kinds_of(obj) or ()))

    def with_axioms(self, *paths_or_texts) -> Domain:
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
        why = [s for s in self.skipped if s.split(" ", 1)[0].lower() == name.lower() and " := " in s]
        note = f"; its entry {why[0]} was skipped" if why else ""
        raise ReasoningError(f"no action {name!r} in the domain{note} (known: "
                             f"{', '.join(a.name for a in self.actions)})")

    def axiom_program(self) -> str:
        """The time layer and every axiom: the program deduction grounds."""
        parts = [encoding("time.lp")] + [text for _, text in self._axiom_parts()]
        return "\n".join(parts)

    def _axiom_parts(self) -> list[tuple[str, str]]:
        """(source, ASP text) of every axiom program in force: the shipped files, the user's
        axioms in logic notation (compiled), the user's ``.lp`` files."""
        parts = [(name, encoding(name)) for flag, name in ((self.thesis, "thesis.lp"),
                                                           (self.commonsense, "commonsense.lp")) if flag]
        if self.axioms:
            text = ["% ---- user axioms (compiled from logic notation)\n#program base.\n"]
            text += [f"axiom({asp_string(r.name)},{r.kind}).\n" for r in self.axioms]
            for program in ("state", "step"):
                rules = [r.asp() for r in self.axioms if r.program == program]
                if rules:
                    text.append(f"#program {program}(t).\n" + "".join(rules))
            parts.append(("<axioms>", "".join(text)))
        for source, text in self.asp:
            parts.append((source, f"% ---- user axioms from {source}\n#program base.\n{text}\n"))
        return parts

    def dependencies(self) -> tuple[Law, ...] | None:
        """What every axiom in force makes true or false, and from what: one ``Law`` per rule of
        the axiom programs (shipped, compiled or the user's ``.lp``), read from the programs
        themselves (``program_laws``). None when a user ``.lp`` rule cannot be analysed (it
        defines actions or effects, or reads a fluent it does not name): then nothing may be
        concluded from the table."""
        out: list[Law] = []
        for source, text in self._axiom_parts():
            laws = program_laws(text, source)
            if laws is None:
                return None
            out += laws
        return tuple(out)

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
        from .body import (
            asp_program as body_program,  # the body model (body.toml) and body.lp
        )
        return "\n".join([self.axiom_program(), body_program(actions),
                          "% ---- action schemas (compiled from the lexicon)\n#program base.\n" + schemas,
                          encoding("planning.lp")])


# --------------------------------------------------------------------------- the axioms' table

@dataclass(frozen=True)
class Law:
    """One rule of an axiom program as the planner's analyses read it (relevance, what a goal can
    be reached through, the vocabulary).

    ``does``: ``derive`` (a static axiom's ``derive/4``, or a ``holds/2`` head), ``add``/``del``
    (a causal law's ``cause/5``, or a ``p``/``initiated``/``terminated`` head), ``forbid`` (a
    ``violation/3`` or an integrity constraint) or ``aux`` (any other head: an auxiliary
    predicate such as ``inside/3``). ``head`` is the fluent's predicate, or ``name/arity`` for an
    auxiliary predicate (empty for an integrity constraint). ``needs`` are the nodes (fluent
    predicates, ``name/arity``) of the body's positive literals (all must hold for the rule to
    fire); ``reads`` every node the body mentions (under ``not`` and in aggregates too);
    ``triggers`` the (add|del, predicate) of its ``initiated``/``terminated`` literals;
    ``fluents`` every (predicate, arity) it names."""
    name: str
    head: str
    arity: int
    does: str
    kind: str
    needs: frozenset[str]
    reads: frozenset[str]
    triggers: frozenset[tuple[str, str]]
    fluents: frozenset[tuple[str, int]]
    source: str
    line: int

    @property
    def positive(self) -> bool:
        """Whether the rule makes its head true (derive, add, aux)."""
        return self.does in ("derive", "add", "aux")


_PART_KIND = {"state": "static", "step": "causal"}
# heads of the time layer: (does, index of the fluent argument); cause/5's sign is its 2nd argument
_FLUENT_HEADS = {"derive": ("derive", 1), "cause": (None, 2), "violation": ("forbid", 1),
                 "holds": ("derive", 0), "p": ("add", 0), "initiated": ("add", 0), "terminated": ("del", 0)}
_FLUENT_BODIES = {"holds": 0, "p": 0, "init": 0, "initiated": 0, "terminated": 0, "derive": 1, "cause": 2}
# what planning, actions and goals are made of: a user rule defining or reading these is not an axiom
_NOT_AXIOMS = frozenset({"occurs", "effect", "act", "feasible", "schema_effect", "goal", "query", "tool",
                         "kind", "commuting", "body_act", "pinned", "needs", "is_a", "fits", "violation"})


class _Opaque(Exception):
    """A rule the table cannot describe."""


def _fluent(term) -> tuple[str, int]:
    """(predicate, arity) of a fluent term (``on_top(X,Y)``, ``appear``); a variable: opaque."""
    if term.ast_type == ast.ASTType.Function and term.name and not term.external:
        return term.name, len(term.arguments)
    if term.ast_type == ast.ASTType.SymbolicTerm and term.symbol.type == clingo.SymbolType.Function \
            and term.symbol.name:
        return term.symbol.name, len(term.symbol.arguments)
    raise _Opaque


def _atom_parts(atom) -> tuple[str, list]:
    """(name, arguments) of a symbolic atom's term."""
    sym = atom.symbol
    if sym.ast_type == ast.ASTType.Function and not sym.external:
        return sym.name, list(sym.arguments)
    if sym.ast_type == ast.ASTType.SymbolicTerm and sym.symbol.type == clingo.SymbolType.Function:
        return sym.symbol.name, []   # a constant (``transitive_containment``)
    raise _Opaque


def _body_node(atom, fluents: set, triggers: set) -> str:
    """The node a body atom reads: a fluent predicate, or ``name/arity``."""
    name, args = _atom_parts(atom)
    if name in _FLUENT_BODIES and len(args) > _FLUENT_BODIES[name]:
        pred, n = _fluent(args[_FLUENT_BODIES[name]])
        fluents.add((pred, n))
        if name in ("initiated", "terminated"):
            triggers.add(("add" if name == "initiated" else "del", pred))
        return pred
    if name in _NOT_AXIOMS:
        raise _Opaque
    return f"{name}/{len(args)}"


def _symbolic_atoms(node):
    """Every symbolic atom under an AST node (conditional literals, aggregates)."""
    if node.ast_type == ast.ASTType.SymbolicAtom:
        yield node
        return
    for key in node.child_keys:
        child = getattr(node, key)
        for c in (child if isinstance(child, (list, tuple)) else [child]):
            if c is not None and hasattr(c, "ast_type"):
                yield from _symbolic_atoms(c)


def _law(rule, part: str, source: str) -> Law:
    needs, reads, fluents, triggers = set(), set(), set(), set()
    for lit in rule.body:
        if lit.ast_type == ast.ASTType.Literal and lit.atom.ast_type == ast.ASTType.SymbolicAtom:
            positive = lit.sign == ast.Sign.NoSign
            node = _body_node(lit.atom, fluents, triggers if positive else set())
            reads.add(node)
            if positive:
                needs.add(node)
            continue
        for atom in _symbolic_atoms(lit):
            reads.add(_body_node(atom, fluents, set()))
    head = rule.head
    kind = _PART_KIND.get(part, part)
    line = rule.location.begin.line
    if head.ast_type == ast.ASTType.Literal and head.atom.ast_type == ast.ASTType.BooleanConstant:
        if head.atom.value:
            raise _Opaque
        return Law("", "", 0, "forbid", kind, frozenset(needs), frozenset(reads), frozenset(triggers),
                   frozenset(fluents), source, line)
    if head.ast_type != ast.ASTType.Literal or head.sign != ast.Sign.NoSign \
            or head.atom.ast_type != ast.ASTType.SymbolicAtom:
        raise _Opaque   # choices, disjunctions, aggregates, negated heads: not an axiom's shape
    name, args = _atom_parts(head.atom)
    if name in _FLUENT_HEADS:
        does, at = _FLUENT_HEADS[name]
        if len(args) <= at:
            raise _Opaque
        if does is None:   # cause(Name, add|del, F, Reason, T)
            sign = args[1]
            if sign.ast_type != ast.ASTType.SymbolicTerm or str(sign.symbol) not in ("add", "del"):
                raise _Opaque
            does = str(sign.symbol)
        pred, n = _fluent(args[at])
        fluents.add((pred, n))
        label = ""
        if at > 0 and args[0].ast_type == ast.ASTType.SymbolicTerm:
            label = str(args[0].symbol).strip('"')
        return Law(label, pred, n, does, kind, frozenset(needs), frozenset(reads), frozenset(triggers),
                   frozenset(fluents), source, line)
    if name in _NOT_AXIOMS:
        raise _Opaque
    return Law(name, f"{name}/{len(args)}", len(args), "aux", kind, frozenset(needs), frozenset(reads),
               frozenset(triggers), frozenset(fluents), source, line)


@lru_cache(maxsize=128)
def program_laws(text: str, source: str = "<asp>") -> tuple[Law, ...] | None:
    """The ``Law`` of every rule of an axiom program (clingo's parser reads it: heads and
    bodies, part by part), or None when a rule is not of an axiom's shape (it defines or reads
    actions, effects or goals, reads a fluent through a variable, has a choice or disjunctive
    head). Read once per text."""
    from clingo import ast
    laws: list[Law] = []
    part = ["base"]
    opaque = []

    def visit(stmt) -> None:
        if opaque:
            return
        if stmt.ast_type == ast.ASTType.Program:
            part[0] = stmt.name
        elif stmt.ast_type == ast.ASTType.Rule:
            try:
                laws.append(_law(stmt, part[0], source))
            except _Opaque:
                opaque.append(stmt)
        elif stmt.ast_type not in (ast.ASTType.Comment, ast.ASTType.Defined, ast.ASTType.ShowSignature):
            opaque.append(stmt)   # #external, #heuristic, #minimize, ...: not axioms

    try:
        ast.parse_string(text, visit, logger=lambda code, msg: None)
    except RuntimeError:
        return None
    return None if opaque else tuple(laws)


def derivable(laws: Iterable[Law], made: Mapping[str, Iterable[int]]) -> dict[str, set[int]]:
    """The fluents (predicate -> arities) that can hold given those in ``made``: a rule that
    makes its head true fires when every node it needs can hold (a fixpoint; an auxiliary
    predicate no rule defines is a given fact). Auxiliary predicates are left out of the answer."""
    laws = [law for law in laws if law.positive]
    defined = {law.head for law in laws}
    out = {p: set(n) for p, n in made.items()}
    aux: set[str] = set()

    def holds(node: str) -> bool:
        if "/" in node:
            return node in aux or node not in defined
        return node in out

    changed = True
    while changed:
        changed = False
        for law in laws:
            if not all(holds(n) for n in law.needs):
                continue
            if law.does == "aux":
                if law.head not in aux:
                    aux.add(law.head)
                    changed = True
            elif law.arity not in out.get(law.head, ()):
                out.setdefault(law.head, set()).add(law.arity)
                changed = True
    return out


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
            where = getattr(entry, "location", None)
            skipped.append(f"{entry.word} := {entry.category} : {entry.semantics}"
                           + (f" at {where}" if where is not None else "") + f"  ({exc.message})")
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
