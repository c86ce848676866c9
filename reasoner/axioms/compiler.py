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
* **Goals and queries**: any combination of ``&``, ``|``, ``-``, ``->`` and ``exists`` over
  atoms and (in)equalities, turned into disjunctive normal form; free variables are existential
  in goals and answer variables in queries.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import ReasoningError
from ..logic.terms import All, And, App, Const, Eq, Exists, Iff, Imp, Lam, Not, Or, Term, Var
from .asp import is_identifier

__all__ = ["Atom", "Literal", "ActionSchema", "AxiomRule", "compile_action", "compile_axiom",
           "compile_goal", "compile_query", "ground_atom", "ground_effects", "to_dnf", "term_text"]

_NUMBER_TEXT = str.isdigit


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

    def asp(self) -> str:
        """The schema's rules for the planner (which ground actions exist, their tool and effects)."""
        head = str(self.atom)
        objs = ", ".join(f"object({p})" for p in self.params)
        distinct = "".join(f", {a} != {b}" for i, a in enumerate(self.params) for b in self.params[i + 1:])
        lines = [f"% {self.word} := {self.source}",
                 f"act({head}) :- {objs}{distinct}." if self.params else f"act({head})."]
        if self.params:
            lines.append(f"tool({head},{self.params[0]}) :- act({head}).")
        lines += [f"schema_effect({head},add,{a}) :- act({head})." for a in self.adds]
        lines += [f"schema_effect({head},del,{a}) :- act({head})." for a in self.dels]
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class AxiomRule:
    """A compiled axiom: body literals with the heads it derives and the atoms it forbids."""
    name: str
    body: tuple[Literal, ...]
    heads: tuple[Atom, ...]
    forbids: tuple[Atom, ...]
    source: str

    def asp(self) -> str:
        """ASP rules for the ``state(t)`` program: reified ``derive`` atoms and violations."""
        positives = [lit.atom for lit in self.body if lit.positive and lit.atom is not None]
        reason = "(" + ",".join(str(a) for a in positives) + ("," if len(positives) == 1 else "") + ")"
        body = ", ".join(lit.asp() for lit in self.body)
        sep = " :- " if body else ""
        name = _asp_string(self.name)
        lines = [f"% {self.name}: {self.source}"]
        lines += [f"derive({name},{h},{reason},t){sep}{body}." for h in self.heads]
        lines += [f"violation({name},{f},t) :- {body + ', ' if body else ''}holds({f},t)." for f in self.forbids]
        return "\n".join(lines) + "\n"


def _asp_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


# --------------------------------------------------------------------------- atoms and variables

class _Vars:
    """Maps λ/quantifier variable names to distinct ASP variable names (``x`` -> ``X``)."""

    def __init__(self):
        self.names: dict[str, str] = {}

    def get(self, name: str) -> str:
        if name not in self.names:
            base = name[:1].upper() + name[1:].replace("'", "_")
            cand, i = base, 1
            while cand in self.names.values():
                cand, i = f"{base}_{i}", i + 1
            self.names[name] = cand
        return self.names[name]


def _argument(term: Term, variables: _Vars, whole: Term) -> str:
    if isinstance(term, Var):
        return variables.get(term.name)
    if isinstance(term, Const):
        if is_identifier(term.name) or _NUMBER_TEXT(term.name):
            return term.name
        raise ReasoningError(f"constant {term.name!r} in {whole} is not an ASP constant "
                             "(names must start with a lower-case letter)")
    raise ReasoningError(f"argument {term} of {whole} is not a constant or a variable "
                         "(only first-order atoms compile to ASP)")


def _atom(term: Term, variables: _Vars, whole: Term | None = None) -> Atom:
    whole = term if whole is None else whole
    args: list[Term] = []
    head = term
    while isinstance(head, App):
        args.append(head.arg)
        head = head.fn
    if not isinstance(head, Const):
        raise ReasoningError(f"{term} is not an atom (a predicate applied to arguments)")
    if not is_identifier(head.name):
        raise ReasoningError(f"predicate {head.name!r} in {whole} is not an ASP name "
                             "(names must start with a lower-case letter)")
    return Atom(head.name, tuple(_argument(a, variables, whole) for a in reversed(args)))


def _is_atom(term: Term) -> bool:
    while isinstance(term, App):
        term = term.fn
    return isinstance(term, Const)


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
    variables, bound = _Vars(), []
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
    names = [a.name for a in _atom_args(antecedent)]
    if any(not isinstance(a, Var) for a in _atom_args(antecedent)) or len(set(names)) != len(names) \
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


def _atom_args(term: Term) -> list[Term]:
    args = []
    while isinstance(term, App):
        args.append(term.arg)
        term = term.fn
    return args[::-1]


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

def compile_axiom(formula: Term | str, name: str) -> AxiomRule:
    """An axiom ``all x y.(body -> head)`` as a rule of the ``state(t)`` program."""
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
    return AxiomRule(name, tuple(lits), tuple(heads), tuple(forbids), str(formula))


# --------------------------------------------------------------------------- goals and queries

def to_dnf(term: Term) -> list[list[Term]]:
    """Disjunctive normal form over literals (atoms, negated atoms, (in)equalities)."""
    def nnf(t: Term, positive: bool) -> Term | tuple:
        if isinstance(t, Not):
            return nnf(t.body, not positive)
        if isinstance(t, Exists):
            if not positive:
                raise ReasoningError(f"-({t}) is a universal statement; not supported here")
            return nnf(t.body, True)
        if isinstance(t, All):
            if positive:
                raise ReasoningError(f"{t}: universal quantifiers are not supported in goals and queries")
            return nnf(t.body, False)
        if isinstance(t, Imp):
            return nnf(Or(Not(t.left), t.right), positive)
        if isinstance(t, Iff):
            return nnf(Or(And(t.left, t.right), And(Not(t.left), Not(t.right))), positive)
        if isinstance(t, (And, Or)):
            op = "and" if isinstance(t, And) == positive else "or"
            return (op, nnf(t.left, positive), nnf(t.right, positive))
        if _is_atom(t) or isinstance(t, Eq):
            return t if positive else Not(t)
        raise ReasoningError(f"{t} cannot be a goal or query (expected atoms combined with & | - ->)")

    def dnf(t) -> list[list[Term]]:
        if isinstance(t, tuple):
            op, left, right = t
            a, b = dnf(left), dnf(right)
            if op == "or":
                return a + b
            return [x + y for x in a for y in b]
        return [[t]]

    return dnf(nnf(term, True))


def _disjunct_body(lits: list[Term], variables: _Vars, whole: Term, time: str) -> tuple[str, frozenset[str]]:
    compiled = [_body_literal(l, variables, whole) for l in lits]
    bound = frozenset().union(*[l.variables for l in compiled if l.positive and l.atom is not None])
    for lit in compiled:
        if not lit.variables <= bound:
            raise ReasoningError(f"{whole}: {lit} uses a variable that no positive atom binds, so its "
                                 "meaning would depend on which objects exist")
    return ", ".join(l.asp(time) for l in compiled), bound


def compile_goal(goal: Term | str, head: str = "goal(t)", time: str = "t") -> str:
    """Rules ``goal(t) :- ...`` (one per disjunct); free variables are existential."""
    goal = term_text(goal)
    rules = []
    for disjunct in to_dnf(goal):
        body, _ = _disjunct_body(disjunct, _Vars(), goal, time)
        rules.append(f"{head} :- {body}." if body else f"{head}.")
    return "\n".join(rules) + "\n"


def compile_query(query: Term | str, time: str = "0") -> tuple[str, list[str]]:
    """Rules ``answer(V1,...)`` for a query; returns the rules and the answer variables' names."""
    query = term_text(query)
    free = sorted(_free_names(query))
    variables = _Vars()
    asp_names = [variables.get(n) for n in free]
    head = f"answer({','.join(asp_names)})" if asp_names else "answer"
    rules = []
    for disjunct in to_dnf(query):
        body, bound = _disjunct_body(disjunct, variables, query, time)
        missing = [n for n, a in zip(free, asp_names) if a not in bound]
        if missing:
            raise ReasoningError(f"query {query}: variable {missing[0]} is not bound in every disjunct")
        rules.append(f"{head} :- {body}." if body else f"{head}.")
    return "\n".join(rules) + "\n", free


def _free_names(term: Term) -> set[str]:
    out: set[str] = set()
    stack: list[tuple[Term, frozenset[str]]] = [(term, frozenset())]
    while stack:
        t, bound = stack.pop()
        if isinstance(t, Var):
            if t.name not in bound:
                out.add(t.name)
        elif isinstance(t, (Lam, All, Exists)):
            stack.append((t.body, bound | {t.var.name}))
        else:
            stack.extend((c, bound) for c in t.children())
    return out
