"""PDDL export of a planning problem, so that any classical planner can check or replace ours.

Two flavours:

* ``adl`` (default) keeps the axioms as **PDDL derived predicates**: each fluent ``f`` has a
  primitive part ``p_f`` that actions change and a derived ``f`` (``p_f`` or an axiom); the
  ramifications become effects (a lost ``connected`` also deletes ``p_on_top``; what a container
  holds is moved by a conditional effect; what moves leaves its support, by another); the
  constraints (irreflexive, acyclic, no effect contradicted by the axioms) define a derived ``bad`` that every action's precondition and the
  goal forbid. Needs ``:derived-predicates`` and ``:conditional-effects`` (Fast Downward).
* ``strips`` for planners without those (pyperplan): only for domains without axioms; negative
  preconditions are compiled away with complementary predicates (``free``, ``unheld``) and
  argument distinctness with a static ``different``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

from ..errors import ReasoningError
from ..fileio import atomic_write
from .affordances import pddl_kind_preconditions, pddl_kinds
from .asp import HANDS
from .compiler import Atom, AxiomRule, Literal, _body_literal, _Vars, ground_atom, term_text, to_dnf
from .domain import Domain
from .planner import planning_actions, problem_objects

__all__ = ["to_pddl", "write_pddl"]

# Fluent predicates the shipped axioms use, with their arities.
_AXIOM_PREDICATES = {"contained": 2, "on_top": 2, "divided": 1, "connected": 2, "moved": 1}


def _v(name: str) -> str:
    return "?" + name.lower()


def _arg(a: str) -> str:
    return _v(a) if a[:1].isupper() else a


def _atom(a: Atom, prefix: str = "") -> str:
    return f"({prefix}{a.pred}{''.join(' ' + _arg(x) for x in a.args)})"


def _fluent_predicates(domain: Domain, schemas, init: list[Atom], goal_atoms: list[Atom]) -> dict[str, int]:
    preds: dict[str, int] = {}

    def note(a: Atom):
        if a.pred == "holding":
            return
        if preds.setdefault(a.pred, len(a.args)) != len(a.args):
            raise ReasoningError(f"predicate {a.pred} is used with {preds[a.pred]} and {len(a.args)} arguments")

    if domain.thesis or domain.commonsense:
        for p, n in _AXIOM_PREDICATES.items():
            preds.setdefault(p, n)
    for s in schemas:
        for a in s.adds + s.dels:
            note(a)
    for r in domain.axioms:
        for a in list(r.heads) + list(r.forbids) + [l.atom for l in r.body if l.atom is not None]:
            note(a)
    for a in init + goal_atoms:
        note(a)
    return dict(sorted(preds.items()))


def _params(n: int, typ: str = "thing", base: str = "a") -> tuple[list[str], str]:
    names = [f"?{base}{i}" for i in range(n)]
    return names, " ".join(f"{x} - {typ}" for x in names)


def _rule(head: Atom, lits: Sequence[Literal], preds) -> str:
    # PDDL derived heads take distinct variables: constants and repeats become equalities.
    names, params = _params(len(head.args), base="h")
    sub: dict[str, str] = {}
    eqs: list[Literal] = []
    for name, a in zip(names, head.args):
        if a[:1].isupper() and a not in sub:
            sub[a] = name
        else:
            eqs.append(Literal(True, compare=(name, sub.get(a, a))))
    ren = lambda x: sub.get(x, x)
    body = [Literal(l.positive, Atom(l.atom.pred, tuple(ren(x) for x in l.atom.args)) if l.atom else None,
                    tuple(ren(x) for x in l.compare) if l.compare else None) for l in lits]
    text = _body_q(body + eqs, frozenset(names))
    return f"  (:derived ({head.pred}{''.join(' ' + n + ' - thing' for n in names)}) {text})"


def _body_q(lits, head_vars) -> str:
    parts, used = [], set()
    for lit in lits:
        if lit.atom is not None:
            args = lit.atom.args
            text = f"({lit.atom.pred}{''.join(' ' + _q(x) for x in args)})"
            used.update(x for x in args if _isvar(x))
        else:
            text = f"(= {_q(lit.compare[0])} {_q(lit.compare[1])})"
            used.update(x for x in lit.compare if _isvar(x))
        parts.append(text if lit.positive else f"(not {text})")
    inner = parts[0] if len(parts) == 1 else f"(and {' '.join(parts)})"
    extra = sorted(v for v in used if v not in head_vars)
    if extra:
        inner = f"(exists ({' '.join(_q(x) + ' - thing' for x in extra)}) {inner})"
    return inner


def _isvar(x: str) -> bool:
    return x.startswith("?") or x[:1].isupper()


def _q(x: str) -> str:
    return x if x.startswith("?") else (_v(x) if x[:1].isupper() else x)


def _shipped_axioms(domain: Domain) -> list[AxiomRule]:
    """The shipped state axioms, re-stated through the compiler (same content as the .lp files)."""
    from .compiler import compile_axiom
    out = []
    if domain.thesis:
        out += [compile_axiom("all x y z.(contained(y,x) & on_top(z,y) -> on_top(z,x))", "A1"),
                compile_axiom("all x y z.(contained(y,x) & contained(z,y) -> contained(z,x))", "A2"),
                compile_axiom("all x y.(contained(y,x) & divided(y) -> divided(x))", "A3", "causal", ["divided(y)"]),
                compile_axiom("all x y z.(contained(y,x) & on_top(y,z) -> on_top(x,z))", "A4")]
    if domain.commonsense:
        out.append(compile_axiom("all x y.(on_top(x,y) -> connected(x,y))", "on_top_connects"))
    return out


def to_pddl(domain: Domain, goal, init: Iterable[str | Atom] = (), objects: Iterable[str] = (), *,
            actions: Sequence[str] | None = None, flavour: str = "adl",
            name: str = "mirror") -> tuple[str, str]:
    """The (domain, problem) PDDL texts of a planning problem."""
    if flavour not in ("adl", "strips"):
        raise ReasoningError(f"unknown PDDL flavour {flavour!r} (adl or strips)")
    if domain.asp:
        raise ReasoningError("axioms written in ASP cannot be exported to PDDL; write them in logic notation")
    causal = [r.name for r in domain.axioms if r.kind == "causal"]
    if causal:
        raise ReasoningError(f"causal axioms ({', '.join(causal)}) cannot be exported to PDDL yet; "
                             "only static axioms (derived predicates) and the shipped causal A3 are")
    goal_term = term_text(goal)
    init_atoms = [a if isinstance(a, Atom) else ground_atom(a) for a in init]
    objs = problem_objects(objects, init_atoms, goal_term)
    schemas = planning_actions(domain, actions)
    dnf = [[_body_literal(l, _Vars(), goal_term) for l in d] for d in to_dnf(goal_term)]
    goal_atoms = [l.atom for d in dnf for l in d if l.atom is not None]
    preds = _fluent_predicates(domain, schemas, init_atoms, goal_atoms)
    has_axioms = domain.thesis or domain.commonsense or bool(domain.axioms)
    for s in schemas:
        if {a.pred for a in s.adds} & {d.pred for d in s.dels}:
            raise ReasoningError(f"action {s.name} adds and deletes the same predicate; PDDL cannot "
                                 "express the planner's conflict check for it")
    if flavour == "strips":
        if has_axioms:
            raise ReasoningError("the strips flavour has no derived predicates: use a domain without axioms "
                                 "(--no-thesis --no-commonsense) or the adl flavour")
        return _strips(schemas, preds, objs, init_atoms, dnf, name, domain.kinds)
    return _adl(domain, schemas, preds, objs, init_atoms, dnf, name)


def _decl(pred: str, n: int, prefix: str = "") -> str:
    _, params = _params(n)
    return f"({prefix}{pred}{(' ' + params) if params else ''})"


def _goal_text(dnf, prefix: str = "") -> str:
    disjuncts = []
    for lits in dnf:
        parts = []
        for lit in lits:
            if lit.atom is not None:
                text = _atom(lit.atom, prefix)
            else:
                text = f"(= {_arg(lit.compare[0])} {_arg(lit.compare[1])})"
            parts.append(text if lit.positive else f"(not {text})")
        inner = parts[0] if len(parts) == 1 else f"(and {' '.join(parts)})"
        variables = sorted(frozenset().union(*[l.variables for l in lits]))
        if variables:
            inner = f"(exists ({' '.join(_v(x) + ' - thing' for x in variables)}) {inner})"
        disjuncts.append(inner)
    return disjuncts[0] if len(disjuncts) == 1 else f"(or {' '.join(disjuncts)})"


def _problem(name, objs, init_lines, goal, requirements_note="") -> str:
    hands = " ".join(sorted(HANDS))
    things = " ".join(objs)
    return (f"; mirror planning problem{requirements_note}\n"
            f"(define (problem {name}-problem) (:domain {name})\n"
            f"  (:objects {hands} - hand {things} - thing)\n"
            f"  (:init\n" + "".join(f"    {l}\n" for l in init_lines) + "  )\n"
            f"  (:goal {goal}))\n")


def _body_state(init_atoms) -> tuple[list[str], set[str], set[str]]:
    held, busy, lines = set(), set(), []
    for a in init_atoms:
        if a.pred == "holding":
            held.add(a.args[1])
            busy.add(a.args[0])
            lines.append(f"(holding {a.args[0]} {a.args[1]})")
    return lines, held, busy


def _strips(schemas, preds, objs, init_atoms, dnf, name, kinds=None) -> tuple[str, str]:
    for lits in dnf:
        for lit in lits:
            if not lit.positive or lit.atom is None or lit.atom.variables:
                raise ReasoningError("the strips flavour needs a goal of ground positive atoms")
    if len(dnf) != 1:
        raise ReasoningError("the strips flavour needs a conjunctive goal")
    decls = ["(holding ?h - hand ?o - thing)", "(free ?h - hand)", "(held ?o - thing)", "(unheld ?o - thing)",
             "(different ?a - thing ?b - thing)"] + [_decl(p, n) for p, n in preds.items()]
    kind_decls, kind_init = pddl_kinds(kinds, schemas, objs)   # affordances: static kind_K predicates
    decls += kind_decls
    acts = [
        "  (:action grasp :parameters (?h - hand ?o - thing)\n"
        "    :precondition (and (free ?h) (unheld ?o))\n"
        "    :effect (and (holding ?h ?o) (held ?o) (not (free ?h)) (not (unheld ?o))))",
        "  (:action ungrasp :parameters (?h - hand ?o - thing)\n"
        "    :precondition (holding ?h ?o)\n"
        "    :effect (and (not (holding ?h ?o)) (not (held ?o)) (free ?h) (unheld ?o)))"]
    for s in schemas:
        params = " ".join(f"{_v(p)} - thing" for p in s.params)
        pre = [f"(held {_v(s.params[0])})"] if s.params else []
        pre += [f"(unheld {_v(s.params[1])})"] if _pinned(s) else []   # body.toml: patient_unheld
        pre += [f"(different {_v(a)} {_v(b)})" for i, a in enumerate(s.params) for b in s.params[i + 1:]]
        pre += pddl_kind_preconditions(kinds, s, _v)
        eff = [_atom(a) for a in s.adds] + [f"(not {_atom(d)})" for d in s.dels]
        acts.append(f"  (:action {s.name} :parameters ({params})\n"
                    f"    :precondition (and {' '.join(pre)})\n"
                    f"    :effect (and {' '.join(eff)}))")
    dom = (f"; mirror planning domain (strips flavour, no axioms)\n(define (domain {name})\n"
           f"  (:requirements :strips :typing)\n  (:types hand thing)\n"
           f"  (:predicates {' '.join(decls)})\n" + "\n".join(acts) + ")\n")
    lines, held, busy = _body_state(init_atoms)
    lines += [f"(free {h})" for h in sorted(HANDS) if h not in busy]
    lines += [f"(held {o})" for o in sorted(held)] + [f"(unheld {o})" for o in objs if o not in held]
    lines += [f"(different {a} {b})" for a in objs for b in objs if a != b]
    lines += [_atom(a) for a in init_atoms if a.pred != "holding"] + kind_init
    return dom, _problem(name, objs, lines, _goal_text(dnf))


def _adl(domain, schemas, preds, objs, init_atoms, dnf, name) -> tuple[str, str]:
    deletable = sorted({d.pred for s in schemas for d in s.dels})
    if "connected" in deletable and domain.commonsense and "on_top" not in deletable:
        deletable = sorted(set(deletable) | {"on_top"})
    if domain.commonsense and any(a.pred == "moved" for s in schemas for a in s.adds):   # move_ends_support
        deletable = sorted(set(deletable) | {"on_top", "contained"})
    decls = ["(holding ?h - hand ?o - thing)", "(free ?h - hand)", "(held ?o - thing)", "(bad)",
             "(inside ?a - thing ?b - thing)", "(above ?a - thing ?b - thing)",
             "(rides ?a - thing ?b - thing)", "(carried ?a - thing)"]
    decls += [_decl(p, n, "p_") for p, n in preds.items()] + [_decl(p, n) for p, n in preds.items()]
    decls += [_decl(p, preds[p], "del_") for p in deletable]
    kind_decls, kind_init = pddl_kinds(domain.kinds, schemas, objs)   # affordances: static kind_K predicates
    decls += kind_decls
    derived = []
    for p, n in preds.items():
        names, params = _params(n, base="h")
        derived.append(f"  (:derived ({p}{''.join(' ' + x + ' - thing' for x in names)}) ({'p_' + p}{''.join(' ' + x for x in names)}))")
    for rule in _shipped_axioms(domain) + list(domain.axioms):
        if rule.kind == "causal":  # an effect of the actions that trigger it (A3: below)
            continue
        for h in rule.heads:
            derived.append(_rule(h, rule.body, preds))
        for f in rule.forbids:
            derived.append(_rule(Atom("bad"), list(rule.body) + [Literal(True, f)], preds))
    if domain.commonsense:
        derived += [
            "  (:derived (inside ?a - thing ?b - thing) (contained ?a ?b))",
            "  (:derived (inside ?a - thing ?b - thing) (exists (?c - thing) (and (inside ?a ?c) (contained ?c ?b))))",
            "  (:derived (above ?a - thing ?b - thing) (on_top ?a ?b))",
            "  (:derived (above ?a - thing ?b - thing) (exists (?c - thing) (and (above ?a ?c) (on_top ?c ?b))))",
            "  (:derived (bad) (exists (?a - thing) (inside ?a ?a)))",
            "  (:derived (bad) (exists (?a - thing) (above ?a ?a)))"]
    riders = _riders(preds)
    derived += riders
    for p in deletable:  # an effect the axioms contradict: deleted at this step, yet derived
        names, params = _params(preds[p])
        args = "".join(" " + x for x in names)
        derived.append(f"  (:derived (bad) (exists ({params}) (and (del_{p}{args}) ({p}{args}))))")
    clear = []
    for p in deletable:
        names, params = _params(preds[p], base="z")
        clear.append(f"(forall ({params}) (not (del_{p}{''.join(' ' + x for x in names)})))")
    acts = [
        "  (:action grasp :parameters (?h - hand ?o - thing)\n"
        "    :precondition (and (not (bad)) (free ?h) (not (held ?o))"
        + (" (not (carried ?o))" if riders else "") + ")\n"   # body.toml: object_uncarried
        f"    :effect (and (holding ?h ?o) (held ?o) (not (free ?h)) {' '.join(clear)}))",
        "  (:action ungrasp :parameters (?h - hand ?o - thing)\n"
        "    :precondition (and (not (bad)) (holding ?h ?o))\n"
        f"    :effect (and (not (holding ?h ?o)) (not (held ?o)) (free ?h) {' '.join(clear)}))"]
    for s in schemas:
        params = " ".join(f"{_v(p)} - thing" for p in s.params)
        pre = ["(not (bad))"] + ([f"(held {_v(s.params[0])})"] if s.params else [])
        pre += [f"(not (held {_v(s.params[1])}))"] if _pinned(s) else []   # body.toml: patient_unheld
        pre += [f"(not (= {_v(a)} {_v(b)}))" for i, a in enumerate(s.params) for b in s.params[i + 1:]]
        pre += pddl_kind_preconditions(domain.kinds, s, _v)
        pre += _rider_preconditions(s) if riders else []
        eff = list(clear)
        eff += [_atom(a, "p_") for a in s.adds]
        for d in s.dels:
            eff += [f"(not {_atom(d, 'p_')})", _atom(d, "del_")]
            if domain.commonsense and d.pred == "connected":  # disconnect_ends_on_top
                on = Atom("on_top", d.args)
                eff += [f"(not {_atom(on, 'p_')})", f"(when {_atom(on, 'p_')} {_atom(on, 'del_')})"]
        if domain.thesis:
            for a in s.adds:
                if a.pred == "divided":  # A3 (causal): what the cut thing holds (contained is transitive)
                    x = _arg(a.args[0])
                    eff.append(f"(forall (?m - thing) (when (contained {x} ?m) (p_divided ?m)))")
        if domain.commonsense:
            for a in s.adds:
                if a.pred == "moved":  # content_moves_with_container (nested: contained is transitive)
                    x = _arg(a.args[0])
                    eff.append(f"(forall (?m - thing) (when (contained {x} ?m) (p_moved ?m)))")
            eff += _support_ends(s)
        acts.append(f"  (:action {s.name} :parameters ({params})\n"
                    f"    :precondition (and {' '.join(pre)})\n"
                    f"    :effect (and {' '.join(eff)}))")
    dom = (f"; mirror planning domain (adl flavour: axioms as derived predicates)\n(define (domain {name})\n"
           "  (:requirements :strips :typing :negative-preconditions :equality :existential-preconditions\n"
           "                 :universal-preconditions :conditional-effects :derived-predicates)\n"
           "  (:types hand thing)\n"
           f"  (:predicates {' '.join(decls)})\n" + "\n".join(derived) + "\n" + "\n".join(acts) + ")\n")
    lines, held, busy = _body_state(init_atoms)
    lines += [f"(free {h})" for h in sorted(HANDS) if h not in busy]
    lines += [f"(held {o})" for o in sorted(held)]
    lines += [_atom(a, "p_") for a in init_atoms if a.pred != "holding"] + kind_init
    goal = _goal_text(dnf)
    goal = f"(and {goal} (not (bad)))"
    return dom, _problem(name, objs, lines, goal)


def write_pddl(out_dir, domain: Domain, goal, **kw) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` into ``out_dir`` (created if missing)."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReasoningError(f"cannot create {out}: {exc.strerror or exc}") from None
    dom, prob = to_pddl(domain, goal, **kw)
    return atomic_write(out / "domain.pddl", dom), atomic_write(out / "problem.pddl", prob)


def _support_ends(schema) -> list[str]:
    """move_ends_support as conditional effects: what the action moves (its moved arguments and,
    content_moves_with_container, what they hold) leaves what it stood on and what held it,
    unless that moves too or the action puts it there again (read in the state before)."""
    movers = [_arg(a.args[0]) for a in schema.adds if a.pred == "moved"]
    if not movers:
        return []

    def moves(v: str) -> str:
        return "(or " + " ".join(f"(= {v} {m}) (contained {m} {v})" for m in movers) + ")"

    def kept(pred: str, first: str, second: str) -> str:
        again = [a for a in schema.adds if a.pred == pred]
        return "".join(f" (not (and (= {first} {_arg(a.args[0])}) (= {second} {_arg(a.args[1])})))" for a in again)

    on_top = (f"(forall (?sa ?sb - thing) (when (and (p_on_top ?sa ?sb) {moves('?sa')} (not {moves('?sb')})"
              f"{kept('on_top', '?sa', '?sb')}) (and (not (p_on_top ?sa ?sb)) (del_on_top ?sa ?sb))))")
    contained = (f"(forall (?sa ?sb - thing) (when (and (p_contained ?sb ?sa) {moves('?sa')} (not {moves('?sb')})"
                 f"{kept('contained', '?sb', '?sa')}) (and (not (p_contained ?sb ?sa)) (del_contained ?sb ?sa))))")
    return [on_top, contained]


def _riders(preds) -> list[str]:
    """Lifting carries what stands on or in a thing (body.toml: object_uncarried,
    patient_off_tool, patient_uncarried) as derived predicates: ``rides a b`` (a stands on or in
    b, up a stack: on_top(a,b) or contained(b,a), transitively) and ``carried a`` (a rides on
    something a hand holds). None when the domain has neither on_top nor contained."""
    base = (["(on_top ?a ?b)"] if "on_top" in preds else []) + (["(contained ?b ?a)"] if "contained" in preds else [])
    if not base:
        return []
    return [f"  (:derived (rides ?a - thing ?b - thing) {b})" for b in base] + [
        "  (:derived (rides ?a - thing ?b - thing) (exists (?c - thing) (and (rides ?a ?c) (rides ?c ?b))))",
        "  (:derived (carried ?a - thing) (exists (?c - thing) (and (held ?c) (rides ?a ?c))))"]


def _rider_preconditions(schema) -> list[str]:
    """The body model's rider conditions of an action ``A(tool, patient)``."""
    from .body import body_model
    if len(schema.params) != 2:
        return []
    needs = body_model().for_action(schema.name).needs
    tool, patient = _v(schema.params[0]), _v(schema.params[1])
    return ([f"(not (rides {patient} {tool}))"] if "patient_off_tool" in needs else []) + \
           ([f"(not (carried {patient}))"] if "patient_uncarried" in needs else [])


def _pinned(schema) -> bool:
    """Whether the body model (body.toml) wants the action's patient to rest (held by no hand)."""
    from .body import body_model
    return len(schema.params) == 2 and "patient_unheld" in body_model().for_action(schema.name).needs
