"""The λ → ASP compiler: action meanings become action schemas, axioms become ASP rules.

Supported fragment (anything else is refused with a ``ReasoningError`` naming the subterm):

* **Action meanings** ``\\y.\\x.act(x,y) -> eff1 & -eff2 & ...`` (or just ``\\y.\\x.act(x,y)``):
  a λ-prefix, an action atom whose arguments are distinct λ-bound variables, and a conjunction
  of (possibly negated) atoms over those variables and constants. Positive literals are added
  effects, negated ones deleted effects. The tool is the first argument.
* **Axioms** ``all x y z.(body -> head)``: a ∀-prefix (free variables are read universally
  too; ``exists`` in the body is read as a body variable), a body that is a conjunction of
  literals (atoms, negated atoms, ``=`` and ``!=``), a head that is a conjunction of atoms
  (split into one rule per conjunct) or negated atoms (each becomes a constraint: the body and
  the atom together are reported as a violation). Refused: disjunctive or existential heads
  (no choice of which disjunct or which witness is made for the user), nested quantifiers,
  λ-terms or connectives inside arguments, and unsafe rules (a head, negated or compared
  variable that no positive body atom binds).
  An axiom is ``static`` (the default: it holds in every state) or ``causal`` (it fires at a
  step that initiates one of its trigger atoms, the rest of the body read in the state before
  the step, and its result persists by inertia); see ``AxiomRule``.
* **Goals and queries**: any combination of ``&``, ``|``, ``-``, ``->``, ``<->`` and ``exists``
  over atoms and (in)equalities. Small formulas become one rule per disjunct of their disjunctive
  normal form; larger ones get an auxiliary atom per disjunctive subformula (Tseitin-style, each
  subformula compiled once), so the program grows linearly with the formula and clingo does the
  case analysis. Free variables are existential in goals and answer variables in queries.

Names (the ASP boundary, see ``asp.py``): predicates and constants must pass ``check_name`` (an
error names the item and the formula); bound variables become fresh ASP variables (``_x`` ->
``V_x``), each binder its own; ``@``-names are refused (reserved for the reasoner's context
functions).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import ReasoningError
from ..logic.ops import free_names, uncurry
from ..logic.terms import (
    All,
    And,
    Const,
    Eq,
    Exists,
    Iff,
    Imp,
    Lam,
    Not,
    Or,
    Term,
    Var,
)
from .asp import asp_string, asp_variable, check_name, comment, name_problem

__all__ = [
    "MAX_GOAL_DEPTH",
    "MAX_GOAL_SIZE",
    "ActionSchema",
    "Atom",
    "AxiomRule",
    "Literal",
    "check_atom",
    "compile_action",
    "compile_axiom",
    "compile_goal",
    "compile_query",
    "goal_literals",
    "ground_atom",
    "ground_effects",
    "term_text",
    "to_dnf",
]

# The most literals a compiled goal or query (or a DNF) may have: bigger ones are refused.
MAX_GOAL_SIZE = 20_000
# The deepest nesting of different connectives (->, <->, -, & within |, ...) a goal may have
# (chains of one connective, a & b & c ..., count once).
MAX_GOAL_DEPTH = 250
# Up to this many disjuncts an AND of disjunctions is expanded in place (readable rules);
# beyond it the disjunctions get auxiliary atoms.
_INLINE_DISJUNCTS = 16


def _parse(text: str) -> Term:
    try:  # late: the λ-calculus package is the one place terms are read
        from ..logic import parse
    except ImportError:
        from ..logic.parser import parse
    return parse(text, scope="wide")  # axioms and goals: a binder's body extends to the right


def term_text(term: Term | str) -> Term:
    """A Term from a Term or its text."""
    return _parse(term) if isinstance(term, str) else term


@dataclass(frozen=True)
class Atom:
    """A first-order atom: a predicate over ASP constants and variables (``on_top(X,bowl)``)."""
    pred: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.pred}({','.join(self.args)})" if self.args else self.pred

    @property
    def variables(self) -> frozenset[str]:
        return frozenset(a for a in self.args if a[:1].isupper())


@dataclass(frozen=True)
class Literal:
    """An atom or its negation, or a comparison ``X != Y`` / ``X = Y`` (``atom`` is then None)."""
    positive: bool
    atom: Atom | None = None
    compare: tuple[str, str] | None = None

    @property
    def variables(self) -> frozenset[str]:
        if self.atom is not None:
            return self.atom.variables
        return frozenset(a for a in self.compare if a[:1].isupper())

    def asp(self, time: str = "t") -> str:
        if self.atom is None:
            return f"{self.compare[0]} {'=' if self.positive else '!='} {self.compare[1]}"
        return f"{'' if self.positive else 'not '}holds({self.atom},{time})"

    def __str__(self) -> str:
        if self.atom is None:
            return f"{self.compare[0]} {'=' if self.positive else '!='} {self.compare[1]}"
        return f"{'' if self.positive else '-'}{self.atom}"


@dataclass(frozen=True)
class ActionSchema:
    """A lifted action: ``cut(X,Y)`` adding ``divided(Y)``; its tool is the first argument."""
    name: str
    params: tuple[str, ...]
    adds: tuple[Atom, ...]
    dels: tuple[Atom, ...]
    word: str
    source: str

    @property
    def atom(self) -> Atom:
        return Atom(self.name, self.params)

    @property
    def signature(self) -> tuple:
        """What the action does, independent of its name (used to merge synonyms)."""
        rename = {p: f"V{i}" for i, p in enumerate(self.params)}
        norm = lambda atoms: tuple(sorted(str(Atom(a.pred, tuple(rename.get(x, x) for x in a.args))) for a in atoms))
        return (len(self.params), norm(self.adds), norm(self.dels))

    def asp(self, kinded: tuple[int, ...] = ()) -> str:
        """The schema's rules for the planner (which ground actions exist, their tool and effects).
        ``kinded``: the 1-based arguments that need a kind; they take only objects that fit
        (``fits/3`` of kinds.lp, reasoner/axioms/affordances.py)."""
        head = str(self.atom)
        objs = ", ".join(f"object({p})" for p in self.params)
        distinct = "".join(f", {a} != {b}" for i, a in enumerate(self.params) for b in self.params[i + 1:])
        distinct += "".join(f", fits({self.name},{i},{self.params[i - 1]})" for i in kinded)
        lines = [comment(f"{self.word} := {self.source}"),
                 f"act({head}) :- {objs}{distinct}." if self.params else f"act({head})."]
        if self.params:
            lines.append(f"tool({head},{self.params[0]}) :- act({head}).")
        lines += [f"schema_effect({head},add,{a}) :- act({head})." for a in self.adds]
        lines += [f"schema_effect({head},del,{a}) :- act({head})." for a in self.dels]
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class AxiomRule:
    """A compiled axiom: body literals with the heads it derives and the atoms it forbids.

    ``kind`` is ``static`` (a state constraint: the heads hold in every state whose facts satisfy
    the body, recomputed at each time, like A1) or ``causal`` (a law that fires at a step that
    initiates one of its ``triggers`` while the rest of the body held before the step; its heads
    are then made true, its negated heads false, and they persist by inertia, like A3).
    """
    name: str
    body: tuple[Literal, ...]
    heads: tuple[Atom, ...]
    forbids: tuple[Atom, ...]
    source: str
    kind: str = "static"
    triggers: tuple[Atom, ...] = ()

    @property
    def program(self) -> str:
        """The program part the rules belong to: ``state`` (static) or ``step`` (causal)."""
        return "step" if self.kind == "causal" else "state"

    def _reason(self) -> str:
        positives = [lit.atom for lit in self.body if lit.positive and lit.atom is not None]
        return "(" + ",".join(str(a) for a in positives) + ("," if len(positives) == 1 else "") + ")"

    def asp(self) -> str:
        """ASP rules for the ``state(t)`` program (static: reified ``derive`` atoms and violations)
        or the ``step(t)`` program (causal: reified ``cause`` atoms, one rule per trigger)."""
        reason = self._reason()
        name = asp_string(self.name)
        if self.kind == "causal":
            lines = [comment(f"{self.name} (causal, when {', '.join(map(str, self.triggers))}): {self.source}")]
            for trigger in self.triggers:
                rest = [lit.asp("t-1") for lit in self.body if lit.atom != trigger or not lit.positive]
                body = ", ".join([f"initiated({trigger},t)"] + rest)
                lines += [f"cause({name},add,{h},{reason},t) :- {body}." for h in self.heads]
                lines += [f"cause({name},del,{f},{reason},t) :- {body}." for f in self.forbids]
            return "\n".join(lines) + "\n"
        body = ", ".join(lit.asp() for lit in self.body)
        sep = " :- " if body else ""
        lines = [comment(f"{self.name}: {self.source}")]
        lines += [f"derive({name},{h},{reason},t){sep}{body}." for h in self.heads]
        lines += [f"violation({name},{f},t) :- {body + ', ' if body else ''}holds({f},t)." for f in self.forbids]
        return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- atoms and variables

class _Vars:
    """Maps λ/quantifier variable names to distinct ASP variable names (``x`` -> ``X``, ``_x`` ->
    ``V_x``); ``bind``/``unbind`` give a binder its own fresh variable inside its scope."""

    def __init__(self):
        self.names: dict[str, str] = {}
        self.scopes: dict[str, list[str]] = {}
        self.used: set[str] = set()

    def get(self, name: str) -> str:
        scoped = self.scopes.get(name)
        if scoped:
            return scoped[-1]
        if name not in self.names:
            self.names[name] = self._fresh(name)
        return self.names[name]

    def _fresh(self, name: str) -> str:
        cand = asp_variable(name, self.used)
        self.used.add(cand)
        return cand

    def bind(self, name: str) -> str:
        cand = self._fresh(name)
        self.scopes.setdefault(name, []).append(cand)
        return cand

    def unbind(self, name: str) -> None:
        self.scopes[name].pop()


def _variable_problem(name: str) -> str | None:
    if name.startswith("@"):
        return "starts with '@': @-names are reserved for the reasoner's own context functions"
    if not name.isascii():
        return "is not ASCII"
    return None


def _argument(term: Term, variables: _Vars, whole: Term) -> str:
    if isinstance(term, Var):
        problem = _variable_problem(term.name)
        if problem:
            raise ReasoningError(f"variable {term.name!r} in {whole} is not allowed: it {problem}")
        return variables.get(term.name)
    if isinstance(term, Const):
        problem = name_problem(term.name)
        if problem is None:
            return term.name
        raise ReasoningError(f"constant {term.name!r} in {whole} is not an ASP name: it {problem}")
    raise ReasoningError(f"argument {term} of {whole} is not a constant or a variable "
                         "(only first-order atoms compile to ASP)")


def _atom(term: Term, variables: _Vars, whole: Term | None = None) -> Atom:
    whole = term if whole is None else whole
    head, args = uncurry(term)
    if not isinstance(head, Const):
        raise ReasoningError(f"{term} is not an atom (a predicate applied to arguments)")
    if isinstance(head, Const) and name_problem(head.name, numbers=False):
        raise ReasoningError(f"predicate {head.name!r} in {whole} is not an ASP name: it "
                             f"{name_problem(head.name, numbers=False)}")
    return Atom(head.name, tuple(_argument(a, variables, whole) for a in args))


def _is_atom(term: Term) -> bool:
    return isinstance(uncurry(term)[0], Const)


def _conjuncts(term: Term) -> list[Term]:
    out, stack = [], [term]
    while stack:
        t = stack.pop()
        if isinstance(t, And):
            stack += [t.right, t.left]
        else:
            out.append(t)
    return out


def _body_literal(term: Term, variables: _Vars, whole: Term) -> Literal:
    positive = True
    if isinstance(term, Not):
        positive, term = False, term.body
    if isinstance(term, Eq):
        return Literal(positive, compare=(_argument(term.left, variables, whole), _argument(term.right, variables, whole)))
    if _is_atom(term):
        return Literal(positive, _atom(term, variables, whole))
    raise ReasoningError(f"{term} in {whole} is not a literal (an atom, its negation or an (in)equality)")


# --------------------------------------------------------------------------- actions

def compile_action(meaning: Term | str, word: str | None = None) -> ActionSchema:
    """An action schema from a lexicon meaning ``\\y.\\x.act(x,y) -> effects``."""
    meaning = term_text(meaning)
    bound: list[str] = []
    body = meaning
    if isinstance(meaning, Imp) and isinstance(meaning.left, Lam):
        # NLTK precedence reads `\y.\x.act(x,y) -> eff(y)` as `(\y x.act(x,y)) -> eff(y)`; the
        # lexicon means the λ-prefix to cover the effects, so read it that way.
        lam, prefix = meaning.left, []
        while isinstance(lam, Lam):
            prefix.append(lam.var)
            lam = lam.body
        body = Imp(lam, meaning.right)
        bound = [v.name for v in prefix]
        return _action(meaning, body, bound, word)
    while isinstance(body, Lam):
        bound.append(body.var.name)
        body = body.body
    return _action(meaning, body, bound, word)


def _action(meaning: Term, body: Term, bound: list[str], word: str | None) -> ActionSchema:
    variables = _Vars()
    while isinstance(body, Lam):
        bound.append(body.var.name)
        body = body.body
    antecedent, consequent = (body.left, body.right) if isinstance(body, Imp) else (body, None)
    if not _is_atom(antecedent):
        raise ReasoningError(f"{antecedent} in {meaning} is not an action atom (expected e.g. cut(x,y))")
    action = _atom(antecedent, variables, meaning)
    args = uncurry(antecedent)[1]
    names = [a.name for a in args]
    if any(not isinstance(a, Var) for a in args) or len(set(names)) != len(names) \
            or set(names) != set(bound):
        raise ReasoningError(f"the action atom {antecedent} of {meaning} must take each λ-bound "
                             f"variable ({', '.join(bound) or 'none'}) exactly once as its arguments")
    adds, dels = [], []
    for part in (_conjuncts(consequent) if consequent is not None else []):
        lit = _body_literal(part, variables, meaning)
        if lit.atom is None:
            raise ReasoningError(f"effect {part} of {meaning} is an (in)equality, not a fluent")
        unbound = lit.atom.variables - set(action.args)
        if unbound:
            raise ReasoningError(f"effect {part} of {meaning} uses a variable the action does not bind")
        (adds if lit.positive else dels).append(lit.atom)
    return ActionSchema(action.pred, action.args, tuple(adds), tuple(dels),
                        word or action.pred, str(meaning))


def ground_effects(semantics: Term | str) -> tuple[Atom, tuple[Atom, ...], tuple[Atom, ...]]:
    """The action atom and added/deleted fluents of one observed, ground meaning."""
    semantics = term_text(semantics)
    if isinstance(semantics, Lam):
        raise ReasoningError(f"observed meaning {semantics} is not ground (it still takes an argument)")
    antecedent, consequent = (semantics.left, semantics.right) if isinstance(semantics, Imp) else (semantics, None)
    if not _is_atom(antecedent):
        raise ReasoningError(f"observed meaning {semantics} does not start with an action atom "
                             "(expected e.g. cut(knife,cucumber) -> divided(cucumber))")
    variables = _Vars()
    action = _atom(antecedent, variables, semantics)
    adds, dels = [], []
    for part in (_conjuncts(consequent) if consequent is not None else []):
        lit = _body_literal(part, variables, semantics)
        if lit.atom is None:
            raise ReasoningError(f"effect {part} of {semantics} is an (in)equality, not a fluent")
        (adds if lit.positive else dels).append(lit.atom)
    if action.variables or any(a.variables for a in adds + dels):
        raise ReasoningError(f"observed meaning {semantics} has free variables")
    return action, tuple(adds), tuple(dels)


def ground_atom(term: Term | str) -> Atom:
    """A ground fluent (``on_top(cup,bowl)``) from its term or text."""
    term = term_text(term)
    atom = _atom(term, _Vars())
    if atom.variables:
        raise ReasoningError(f"fact {term} is not ground")
    return atom


# --------------------------------------------------------------------------- axioms

AXIOM_KINDS = ("static", "causal")


def compile_axiom(formula: Term | str, name: str, kind: str = "static",
                  triggers: Sequence[Term | str] = ()) -> AxiomRule:
    """An axiom ``all x y.(body -> head)``: static (a rule of the ``state(t)`` program) or causal
    (a rule of the ``step(t)`` program that fires when a step initiates one of ``triggers``,
    atoms of the body written with the formula's variables; default: any positive body atom)."""
    if kind not in AXIOM_KINDS:
        raise ReasoningError(f"axiom {name}: unknown kind {kind!r} (static or causal)")
    if triggers and kind != "causal":
        raise ReasoningError(f"axiom {name}: only a causal axiom has triggers ('when …')")
    formula = term_text(formula)
    body = formula
    while isinstance(body, All):
        body = body.body
    if isinstance(body, Imp):
        antecedent, consequent = body.left, body.right
    elif isinstance(body, Iff):
        raise ReasoningError(f"{formula}: '<->' is not supported in axioms; write both directions as two axioms")
    else:
        antecedent, consequent = None, body
    variables = _Vars()
    lits: list[Literal] = []
    if antecedent is not None:
        while isinstance(antecedent, Exists):
            antecedent = antecedent.body
        lits = [_body_literal(p, variables, formula) for p in _conjuncts(antecedent)]
    heads, forbids = [], []
    for part in _conjuncts(consequent):
        if isinstance(part, (Or, Imp)):
            raise ReasoningError(f"head {part} of {formula} is disjunctive; disjunctive heads are not "
                                 "supported (the reasoner would have to guess which disjunct holds)")
        if isinstance(part, (Exists, All)):
            raise ReasoningError(f"head {part} of {formula} is quantified; heads must be atoms")
        lit = _body_literal(part, variables, formula)
        if lit.atom is None:
            raise ReasoningError(f"head {part} of {formula} is an (in)equality; heads must be atoms")
        (heads if lit.positive else forbids).append(lit.atom)
    bound = frozenset().union(*[l.variables for l in lits if l.positive and l.atom is not None])
    for lit in lits:
        if not (lit.positive and lit.atom is not None) and not lit.variables <= bound:
            raise ReasoningError(f"unsafe axiom {formula}: {lit} uses a variable no positive body atom binds")
    for atom in heads + forbids:
        if not atom.variables <= bound:
            raise ReasoningError(f"unsafe axiom {formula}: head {atom} uses a variable the body does not bind")
    if kind == "static":
        return AxiomRule(name, tuple(lits), tuple(heads), tuple(forbids), str(formula))
    positives = [l.atom for l in lits if l.positive and l.atom is not None]
    if not positives:
        raise ReasoningError(f"causal axiom {name} ({formula}) has no positive body atom to fire on")
    chosen: list[Atom] = []
    for trigger in triggers:
        term = term_text(trigger)
        if not _is_atom(term):
            raise ReasoningError(f"trigger {term} of causal axiom {name} is not an atom")
        atom = _atom(term, variables, term)
        if atom not in positives:
            raise ReasoningError(f"trigger {term} of causal axiom {name} is not a positive atom of its body "
                                 f"({', '.join(map(str, lits))}); write it with the formula's variables")
        if atom not in chosen:
            chosen.append(atom)
    return AxiomRule(name, tuple(lits), tuple(heads), tuple(forbids), str(formula), "causal",
                     tuple(chosen or dict.fromkeys(positives)))


# --------------------------------------------------------------------------- goals and queries

def to_dnf(term: Term, limit: int = MAX_GOAL_SIZE) -> list[list[Term]]:
    """Disjunctive normal form over literals (atoms, negated atoms, (in)equalities); refused with
    a ``ReasoningError`` when it would have more than ``limit`` literals (DNF can be exponential:
    the planner and queries compile formulas without it, see ``compile_goal``)."""
    budget = [limit]

    def spend(n: int) -> None:
        budget[0] -= n
        if budget[0] < 0:
            raise ReasoningError(f"{_short(term)} is too large in disjunctive normal form (more than {limit} literals)")

    def dnf(t: Term, positive: bool, depth: int = 0) -> list[list[Term]]:
        spend(1)
        if depth > MAX_GOAL_DEPTH:
            raise ReasoningError(f"{_short(term)} is nested more than {MAX_GOAL_DEPTH} connectives deep")
        kind, parts = _connective(t, positive)
        if kind == "lit":
            return [[parts]]
        if kind == "or":
            out = []
            for p, pos in parts:
                out += dnf(p, pos, depth + 1)
            return out
        if kind == "iff":
            return dnf_and(parts[:2], depth) + dnf_and(parts[2:], depth)
        return dnf_and(parts, depth)

    def dnf_and(parts, depth: int) -> list[list[Term]]:
        acc: list[list[Term]] = [[]]
        for p, pos in parts:
            d = dnf(p, pos, depth + 1)
            spend(len(acc) * len(d))
            acc = [x + y for x in acc for y in d]
        return acc

    return dnf(term, True)


def _short(term: Term, width: int = 120) -> str:
    text = str(term)
    return text if len(text) <= width else text[:width] + "…"


def _connective(t: Term, positive: bool):
    """One step of negation normal form: ("lit", literal term) or ("and"/"or", [(sub, polarity)])
    (``exists`` is passed through as ("exists", (var, body)) only by ``_Compiler``)."""
    while isinstance(t, Not):
        t, positive = t.body, not positive
    if isinstance(t, Exists):
        if not positive:
            raise ReasoningError(f"-({t}) is a universal statement; not supported here")
        return "or", [(t.body, True)]
    if isinstance(t, All):
        if positive:
            raise ReasoningError(f"{t}: universal quantifiers are not supported in goals and queries")
        return "or", [(t.body, False)]
    if isinstance(t, Imp):   # a -> (b -> c) is -a | -b | c; -(a -> (b -> c)) is a & b & -c
        parts = []
        while isinstance(t, Imp):
            parts.append((t.left, not positive))
            t = t.right
        return ("or" if positive else "and"), parts + [(t, positive)]
    if isinstance(t, Iff):
        if positive:   # (l & r) | (-l & -r)
            return "iff", [(t.left, True), (t.right, True), (t.left, False), (t.right, False)]
        return "iff", [(t.left, True), (t.right, False), (t.left, False), (t.right, True)]
    if isinstance(t, (And, Or)):
        cls = type(t)
        parts, stack = [], [t]
        while stack:   # a chain of one connective as one n-ary node (no deep recursion)
            x = stack.pop()
            if type(x) is cls:
                stack += [x.right, x.left]
            else:
                parts.append((x, positive))
        return ("and" if (cls is And) == positive else "or"), parts
    if _is_atom(t) or isinstance(t, Eq):
        return "lit", (t if positive else Not(t))
    raise ReasoningError(f"{t} cannot be a goal or query (expected atoms combined with & | - -> <->)")


# A compiled disjunct: body items (text, variables it binds positively, all its variables).
_Item = tuple[str, frozenset, frozenset]


class _Compiler:
    """A goal or query formula as ASP rule bodies, without exponential blow-up.

    ``compile`` returns disjuncts (lists of body items). An AND whose expansion would have more
    than ``_INLINE_DISJUNCTS`` disjuncts gives each safe disjunctive child an auxiliary atom
    ``_<prefix><k>(V...,time)`` with one rule per disjunct of the child; the parameters are the
    child's variables shared with the rest of the formula. Each (subformula, polarity, variables)
    is compiled once, so ``<->`` chains and shared subterms stay linear."""

    def __init__(self, whole: Term, variables: _Vars, time: str, prefix: str):
        self.whole, self.variables, self.time, self.prefix = whole, variables, time, prefix
        self.rules: list[str] = []
        self.aux = 0
        self.depth = 0
        self.size = 0
        self.memo: dict = {}
        self.free_memo: dict[int, frozenset[str]] = {}
        self._keep: list[Term] = []   # memo keys are ids: keep their terms alive

    def spend(self, n: int) -> None:
        self.size += n
        if self.size > MAX_GOAL_SIZE:
            raise ReasoningError(f"{_short(self.whole)} is too large to compile (more than {MAX_GOAL_SIZE} literals)")

    def literal(self, term: Term) -> _Item:
        lit = _body_literal(term, self.variables, self.whole)
        binds = lit.variables if lit.positive and lit.atom is not None else frozenset()
        return lit.asp(self.time), binds, lit.variables

    def compile(self, t: Term, positive: bool) -> list[list[_Item]]:
        self.spend(1)
        self.depth += 1
        try:
            return self._compile(t, positive)
        finally:
            self.depth -= 1

    def _compile(self, t: Term, positive: bool) -> list[list[_Item]]:
        if self.depth > MAX_GOAL_DEPTH:
            raise ReasoningError(f"{_short(self.whole)} is nested more than {MAX_GOAL_DEPTH} connectives deep")
        if isinstance(t, Exists) and positive or isinstance(t, All) and not positive:
            problem = _variable_problem(t.var.name)
            if problem:
                raise ReasoningError(f"variable {t.var.name!r} in {self.whole} is not allowed: it {problem}")
            self.variables.bind(t.var.name)
            try:
                return self.compile(t.body, positive)
            finally:
                self.variables.unbind(t.var.name)
        key = (id(t), positive, tuple(sorted((n, v[-1]) for n, v in self.variables.scopes.items() if v)))
        if key in self.memo:
            return self.memo[key]
        self._keep.append(t)
        kind, parts = _connective(t, positive)
        if kind == "lit":
            out = [[self.literal(parts)]]
        elif kind == "or":
            out = [d for p, pos in parts for d in self.compile(p, pos)]
        elif kind == "and":
            out = self.conjunction([self.compile(p, pos) for p, pos in parts])
        else:  # iff: (a & b) | (c & d)
            a, b, c, d = (self.compile(p, pos) for p, pos in parts)
            out = self.conjunction([a, b]) + self.conjunction([c, d])
        self.spend(sum(len(d) for d in out))
        self.memo[key] = out
        return out

    def conjunction(self, children: list[list[list[_Item]]]) -> list[list[_Item]]:
        def product(lists):
            n = 1
            for x in lists:
                n *= len(x)
            return n
        children = list(children)
        while product(children) > _INLINE_DISJUNCTS:
            candidates = [i for i, c in enumerate(children) if len(c) > 1]
            replaced = False
            for i in sorted(candidates, key=lambda i: -len(children[i])):
                shared = frozenset().union(*[_vars_of(c) for j, c in enumerate(children) if j != i])
                aux = self.auxiliary(children[i], shared)
                if aux is not None:
                    children[i] = [[aux]]
                    replaced = True
                    break
            if not replaced:
                break
        acc: list[list[_Item]] = [[]]
        for c in children:
            self.spend(len(acc) * len(c))
            acc = [x + y for x in acc for y in c]
        return acc

    def auxiliary(self, disjuncts: list[list[_Item]], shared: frozenset[str]) -> _Item | None:
        """An atom standing for the disjunction, or None when a disjunct needs its variables bound
        by the rest of the formula (then it is expanded in place)."""
        params = sorted(_vars_of(disjuncts) & shared)
        for d in disjuncts:
            if not _safe(d, frozenset(params)):
                return None
        name = f"_{self.prefix}{self.aux}"
        self.aux += 1
        head = f"{name}({','.join(params + [self.time])})"
        for d in disjuncts:
            self.rules.append(f"{head} :- {', '.join(x[0] for x in d)}." if d else f"{head}.")
        self.spend(sum(len(d) + 1 for d in disjuncts))
        return head, frozenset(params), frozenset(params)

    def body(self, disjunct: list[_Item], must_bind: frozenset[str] = frozenset()) -> str:
        bound = frozenset().union(*[x[1] for x in disjunct])
        for text, binds, names in disjunct:
            if not names <= bound:
                raise ReasoningError(f"{self.whole}: {text} uses a variable that no positive atom binds, so "
                                     "its meaning would depend on which objects exist")
        return ", ".join(x[0] for x in disjunct)


def _vars_of(disjuncts) -> frozenset[str]:
    return frozenset().union(*[x[2] for d in disjuncts for x in d])


def _safe(disjunct: list[_Item], params: frozenset[str]) -> bool:
    bound = frozenset().union(*[x[1] for x in disjunct])
    return params <= bound and all(x[2] <= bound for x in disjunct)


def compile_goal(goal: Term | str, head: str = "goal(t)", time: str = "t") -> str:
    """Rules ``goal(t) :- ...`` (one per disjunct, with auxiliary rules for large formulas); free
    variables are existential."""
    goal = term_text(goal)
    comp = _Compiler(goal, _Vars(), time, "goal")
    rules = []
    for disjunct in comp.compile(goal, True):
        body = comp.body(disjunct)
        rules.append(f"{head} :- {body}." if body else f"{head}.")
    return "\n".join(comp.rules + rules) + "\n"


def compile_query(query: Term | str, time: str = "0") -> tuple[str, list[str]]:
    """Rules ``answer(V1,...)`` for a query; returns the rules and the answer variables' names."""
    query = term_text(query)
    free = sorted(free_names(query))
    variables = _Vars()
    for n in free:
        problem = _variable_problem(n)
        if problem:
            raise ReasoningError(f"variable {n!r} in {query} is not allowed: it {problem}")
    asp_names = [variables.get(n) for n in free]
    head = f"answer({','.join(asp_names)})" if asp_names else "answer"
    comp = _Compiler(query, variables, time, "query")
    rules = []
    for disjunct in comp.compile(query, True):
        body = comp.body(disjunct)
        bound = frozenset().union(*[x[1] for x in disjunct])
        missing = [n for n, a in zip(free, asp_names) if a not in bound]
        if missing:
            raise ReasoningError(f"query {query}: variable {missing[0]} is not bound in every disjunct")
        rules.append(f"{head} :- {body}." if body else f"{head}.")
    return "\n".join(comp.rules + rules) + "\n", free


def goal_literals(goal: Term | str) -> list[Literal]:
    """Every literal of a goal formula (each subterm once, no normal form), with its constants
    checked: what the planner needs to know which objects and predicates a goal mentions."""
    goal = term_text(goal)
    variables = _Vars()
    out: list[Literal] = []
    seen: set[int] = set()
    stack: list[Term] = [goal]
    while stack:
        t = stack.pop()
        if id(t) in seen:
            continue
        seen.add(id(t))
        while isinstance(t, Not):
            t = t.body
        if _is_atom(t) or isinstance(t, Eq):
            out.append(_body_literal(t, variables, goal))
        elif isinstance(t, (And, Or, Imp, Iff)):
            stack += [t.right, t.left]
        elif isinstance(t, (Exists, All)):
            problem = _variable_problem(t.var.name)
            if problem:
                raise ReasoningError(f"variable {t.var.name!r} in {goal} is not allowed: it {problem}")
            stack.append(t.body)
        else:
            _connective(t, True)   # raises the goal error for anything else
    return out


def check_atom(atom: Atom, what: str = "fact") -> Atom:
    """``atom`` when it is ground and its predicate and arguments are ASP names: the check of
    ``Atom`` values callers build themselves (facts, observed actions and effects)."""
    if not isinstance(atom, Atom):
        raise ReasoningError(f"{what} {atom!r} is not an atom")
    if not isinstance(atom.args, tuple):
        raise ReasoningError(f"{what} {atom}: its arguments are not a tuple")
    check_name(atom.pred, "predicate", f"of {what} {atom}", numbers=False)
    for a in atom.args:
        check_name(a, "argument", f"of {what} {atom}")
    return atom
