"""Checks a planner user needs before any search: a goal fluent nothing produces (a misspelt
``ontop``), a goal over objects no lexicon knows, an ``.lp`` file that contributes nothing.

Each check names the item, says why and, where a close name exists, suggests it (difflib).
Errors are ``ReasoningError`` (bad input: the CLI exits 2); ``lp_warnings`` returns messages to
warn with (the file is still used).
"""
from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence

from ..errors import ReasoningError
from .compiler import ActionSchema, Atom, goal_literals
from .domain import Domain, derivable, lexicon_entries

__all__ = [
    "check_goal",
    "check_goal_objects",
    "check_plan_objects",
    "check_query",
    "lexicon_objects",
    "lp_warnings",
    "producers",
    "suggest",
    "vocabulary",
]

# What the axioms can make true, and from what, is read from their programs
# (Domain.dependencies, domain.program_laws).
_BODY = {"holding": 2}   # grasp adds it, ungrasp deletes it (body.lp)


def suggest(name: str, known: Iterable[str]) -> str:
    """``; did you mean X?`` for the closest known name, or an empty string."""
    close = difflib.get_close_matches(name, sorted(set(known)), n=1, cutoff=0.6)
    return f"; did you mean {close[0]}?" if close else ""


def producers(domain: Domain, schemas: Sequence[ActionSchema], init: Iterable[Atom] = ()) -> dict[str, set[int]]:
    """predicate -> the arities it can hold with: initially, as an effect of one of ``schemas``
    (or the body's grasp), or as the head of an axiom whose premises can hold (a fixpoint)."""
    out: dict[str, set[int]] = {}
    for a in init:
        out.setdefault(a.pred, set()).add(len(a.args))
    for p, n in _BODY.items():
        out.setdefault(p, set()).add(n)
    for s in schemas:
        for a in s.adds:
            out.setdefault(a.pred, set()).add(len(a.args))
    return derivable(domain.dependencies() or (), out)


def vocabulary(domain: Domain, init: Iterable[Atom] = ()) -> dict[str, set[int]]:
    """Every predicate the domain mentions (actions' effects, axioms, the body, the initial
    state), with the arities it is used with."""
    out: dict[str, set[int]] = {}
    atoms: list[Atom] = list(init)
    for s in domain.actions:
        atoms += list(s.adds) + list(s.dels)
    for a in atoms:
        out.setdefault(a.pred, set()).add(len(a.args))
    for p, n in _BODY.items():
        out.setdefault(p, set()).add(n)
    for law in domain.dependencies() or ():
        for p, n in law.fluents:
            out.setdefault(p, set()).add(n)
    return out


def _check_arity(what: str, lit, known) -> None:
    """Refuse ``lit`` (its predicate in ``known``) written with a number of arguments ``known`` never
    gives its predicate: the one wording of that error for goals and queries."""
    pred, n = lit.atom.pred, len(lit.atom.args)
    if n not in known[pred]:
        arities = " or ".join(str(k) for k in sorted(known[pred]))
        raise ReasoningError(f"{what} {lit}: {pred} takes {arities} argument"
                             f"{'s' if arities != '1' else ''} in the domain, not {n}")


def check_goal(domain: Domain, goal, init: Sequence[Atom], schemas: Sequence[ActionSchema]) -> None:
    """Refuse a goal literal whose fluent nothing can make true (and that does not hold
    initially), or that is written with another number of arguments than the domain uses.

    Skipped for domains with ASP axioms the table cannot describe (``Domain.dependencies``)."""
    if domain.dependencies() is None:
        return
    made = producers(domain, schemas, init)
    known = vocabulary(domain, init)
    for lit in goal_literals(goal):
        if lit.atom is None:
            continue
        pred, n = lit.atom.pred, len(lit.atom.args)
        if pred not in known:
            raise ReasoningError(f"goal fluent '{pred}' ({lit}) is produced by no action or axiom and "
                                 f"mentioned nowhere in the domain{suggest(pred, known)}")
        _check_arity("goal fluent", lit, known)
        if lit.positive and n not in made.get(pred, ()):
            planned = {s.name for s in schemas}
            by = sorted(a.name for a in domain.actions if a.name not in planned
                        and n in producers(domain, (*schemas, a), init).get(pred, ()))
            left_out = f" (the actions planned with leave out {', '.join(by)}, which can lead to it)" if by else ""
            raise ReasoningError(f"goal fluent '{pred}' ({lit}) is produced by no action or axiom"
                                 f"{left_out} and does not hold initially{'' if by else suggest(pred, made)}")


def check_query(domain: Domain, query, atoms: Iterable[Atom] = ()) -> None:
    """Refuse a query literal whose predicate neither the domain nor ``atoms`` (the episode's
    facts) mentions (a typo: it could only answer 'no'), or that is written with another number
    of arguments than they use; as :func:`check_goal` does for goals, with did-you-mean.
    Skipped for a domain without actions (a world of hand-made observations: no vocabulary to
    hold a query to) and for domains with ASP axioms the table cannot describe."""
    if not domain.actions or domain.dependencies() is None:
        return
    known = vocabulary(domain, atoms)
    for lit in goal_literals(query):
        if lit.atom is None:
            continue
        pred = lit.atom.pred
        if pred not in known:
            raise ReasoningError(f"query predicate '{pred}' ({lit}) is mentioned nowhere in the domain or the "
                                 f"episode, so it can never hold{suggest(pred, known)} (known: "
                                 f"{', '.join(sorted(known))})")
        _check_arity("query", lit, known)


def lexicon_objects(lexicon) -> frozenset[str]:
    """The constants a lexicon gives objects (``bowl := N : bowl``)."""
    from ..logic.terms import Const
    out = set()
    for e in lexicon_entries(lexicon):
        if isinstance(e.semantics, Const) and str(e.category) in ("N", "NP"):
            out.add(e.semantics.name)
    return frozenset(out)


def check_goal_objects(goal, known: Iterable[str], declared: Iterable[str], source: str = "the lexicon",
                       declare: str = "--objects (or an initial fact)") -> None:
    """Refuse a goal naming an object that is neither known (to the lexicon) nor declared
    present (``--objects``, ``--init``): one error naming every such object. ``declare``: how the
    caller declares an object present (the REPL's 'plan GOAL with ...')."""
    known, declared = set(known), set(declared)
    unknown = []
    for lit in goal_literals(goal):
        args = lit.atom.args if lit.atom is not None else lit.compare
        unknown += [a for a in args if not a[:1].isupper() and not a.isdigit() and a not in known | declared]
    unknown = sorted(set(unknown))
    if unknown:
        names = ", ".join(u + suggest(u, known | declared).replace("; did you mean", " (did you mean")
                          .replace("?", "?)") for u in unknown)
        raise ReasoningError(f"the goal names {'an object' if len(unknown) == 1 else 'objects'} "
                             f"{source} does not know: {names}; declare an object that is present with "
                             f"{declare}")


def check_plan_objects(lexicon, goal: str, objects: Iterable[str], init: Iterable[str] = (), *,
                       source: str = "the lexicon", declare: str = "--objects (or an initial fact)",
                       what: str = "--objects") -> list[str]:
    """What a plan request is checked for, one home for ``mirror plan``, the REPL and
    ``Mind.plan``: a goal object neither the lexicon knows nor ``objects``/``init`` declares is
    refused (:func:`check_goal_objects`, one error naming each, with did-you-mean); a declared
    object the lexicon does not know is planned with: the warnings are returned (``what``: how
    the caller's objects are named). A lexicon naming no objects is not checked against."""
    from .compiler import ground_atom, term_text
    known = lexicon_objects(lexicon)
    if not known:  # a lexicon of actions only names no objects: nothing to check against
        return []
    objects = tuple(objects)
    declared = set(objects) | {x for f in init for x in ground_atom(f).args}
    check_goal_objects(term_text(goal), known, declared, source=source, declare=declare)
    return [f"object {o!r} ({what}) is not in {source}; planned as a plain object{suggest(o, known)}"
            for o in objects if o not in known]


# --------------------------------------------------------------------------- .lp files

_PARTS = {"base": 0, "state": 1, "step": 1, "plan": 1, "check": 1}
_TIMED = re.compile(r"\b(holds|p|occurs|initiated|terminated|effect|cause|derive|violation)\(")


def lp_warnings(text: str, source: str = "<asp>") -> list[str]:
    """Why parts of a user ``.lp`` file can contribute nothing: no rules at all, rules over the
    time-indexed atoms (holds/2, occurs/2, …) in the base part (grounded before any state
    exists), parts the reasoner never grounds (``#program foo.``, ``#program state.``)."""
    from clingo import ast
    part, params = "base", 0
    out: list[str] = []
    rules = 0
    lines = text.splitlines()

    def visit(stmt) -> None:
        nonlocal part, params, rules
        line = stmt.location.begin.line
        if stmt.ast_type == ast.ASTType.Program:
            part, params = stmt.name, len(stmt.parameters)
            if part not in _PARTS or _PARTS[part] != params:
                want = ", ".join(f"{n}(t)" if k else n for n, k in _PARTS.items())
                out.append(f"{source}:{line}: part '{stmt}' is never grounded by the reasoner "
                           f"(its parts are {want}){suggest(part, _PARTS)}")
            return
        if stmt.ast_type != ast.ASTType.Rule:
            return
        rules += 1
        used = _TIMED.search(str(stmt))
        if part == "base" and used:
            src = lines[line - 1].strip() if 0 < line <= len(lines) else str(stmt)
            out.append(f"{source}:{line}: '{src}' uses {used.group(1)}/… in the base part, where no "
                       "state exists yet, so it contributes nothing; put it after '#program state(t).' "
                       "(facts of a state) or '#program step(t).' (what a step does)")

    try:
        ast.parse_string(text, visit, logger=lambda code, msg: None)
    except RuntimeError:
        return out  # syntax errors are check_program's to report
    if rules == 0:
        out.append(f"{source}: contributes nothing: it has no rules or facts")
    return out
