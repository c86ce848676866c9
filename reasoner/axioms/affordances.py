"""Affordances in planning: which ground actions are well-kinded, as ASP facts, and why a goal
cannot be reached when kinds are the reason.

The knowledge (kind tree, objects' kinds, WordNet defaults, learning) is :mod:`reasoner.kinds`;
a :class:`~reasoner.axioms.domain.Domain` carries it (``Domain.kinds``). This module joins it to
the planner:

* :func:`domain_kinds` builds a domain's kinds from its lexicon (declared, learned from
  observations, shared by synonyms) and checks them against the actions (file:line errors);
* :func:`kind_facts` gives the planner ``needs(Action,I,Kind)`` and ``is_a(Object,Kind)``; with the
  rule of ``kinds.lp`` and the ``fits/3`` guard of each kinded schema (``ActionSchema.asp``), an
  ill-kinded action is never grounded;
* :func:`well_kinded_actions` is the same set in Python (for PDDL export and checks);
* :func:`explain_unreachable` says, before any search, why no well-kinded plan can reach a goal
  ("nothing here can cut tomato: no edge tool among bowl, plate, tomato").
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from itertools import product

from ..kinds import (
    THING,
    KindError,
    Kinds,
    KindStatement,
    _hint,
    kind_phrase,
    kind_text,
    learn_argkinds,
    observed_actions,
)
from .asp import fact
from .compiler import ActionSchema, Atom, _body_literal, _Vars, term_text, to_dnf
from .domain import derivable

__all__ = [
    "domain_kinds",
    "explain_unreachable",
    "kind_clash_hint",
    "kind_facts",
    "kinded_positions",
    "lexicon_objects",
    "pddl_kind_preconditions",
    "pddl_kinds",
    "well_kinded_actions",
]


def lexicon_objects(lexicon) -> tuple[str, ...]:
    """The objects a lexicon names: words with an entity entry ``word := N : word`` (sorted)."""
    from ..logic.terms import Const
    from .domain import lexicon_entries
    out = set()
    for e in lexicon_entries(lexicon):
        if getattr(e.category, "name", None) in ("N", "NP") and isinstance(e.semantics, Const):
            out.add(e.semantics.name)
    return tuple(sorted(out))


def domain_kinds(lexicon, actions: Sequence[ActionSchema], observed: Iterable = ()) -> Kinds:
    """The kinds of a lexicon's domain: its ``kind``/``argkinds`` statements, argument kinds
    learned from ``observed`` (training pairs or (action, args) pairs) for actions the lexicon
    does not declare, and for an action with none the kinds of its synonyms (actions with the
    same effects; differing ones generalised to their common kind).

    Errors (``KindError``, at the statement's file:line): argument kinds for an action the
    lexicon does not have, or of the wrong number, or of a kind no object of the lexicon has."""
    statements: tuple[KindStatement, ...] = tuple(getattr(lexicon, "kinds", ()) or ())
    kinds = Kinds.from_statements(statements)
    observed = list(observed)
    if observed:
        pairs = [o for o in observed if not (isinstance(o, tuple) and len(o) == 2 and isinstance(o[1], tuple))]
        ground = [o for o in observed if o not in pairs] + observed_actions(pairs)
        kinds = learn_argkinds(ground, kinds)
    by_name = {a.name: a for a in actions}
    where = {st_name: st for st in statements if st.keyword == "argkinds" for st_name in st.names}
    for name, needs in kinds.argkinds:
        st = where.get(name)
        schema = by_name.get(name)
        if schema is None:
            if st is None:
                continue   # learned for an action this lexicon does not have: unused
            raise st.error(f"argkinds for {name!r}, which is no action of the lexicon" + _hint(name, by_name))
        if len(needs) != len(schema.params):
            msg = (f"argkinds {name} gives {len(needs)} kinds; {name} has {len(schema.params)} "
                   f"arguments ({schema.word} := {schema.source})")
            raise st.error(msg) if st is not None else KindError(msg)
    # every argument kind must be some object's (then so is their common kind, shared below)
    objects = lexicon_objects(lexicon)
    for name, needs in kinds.argkinds:
        if name not in by_name:
            continue
        for k in set(needs) - {THING}:
            if _some_object_is(kinds, k, objects):
                continue
            msg = (f"argkinds {name}: no object of the lexicon is of kind {k!r} (declare one with "
                   f"'kind OBJECT : {k}')")
            st = where.get(name)
            raise st.error(msg) if st is not None else KindError(msg)
    # synonyms share affordances
    groups: dict[tuple, list[ActionSchema]] = {}
    for a in actions:
        groups.setdefault(a.signature, []).append(a)
    for group in groups.values():
        known = [kinds.needs(a.name) for a in group if kinds.needs(a.name) is not None]
        if not known:
            continue
        shared = tuple(kinds.common_kind(frozenset(kinds.ancestors(n[i])) for n in known)
                       for i in range(len(known[0])))
        for a in group:
            if kinds.needs(a.name) is None:
                kinds = kinds.with_argkinds(a.name, shared, origin="shared with its synonyms")
    return kinds


def _some_object_is(kinds: Kinds, kind: str, objects: Sequence[str]) -> bool:
    """True when a declared object, or an object of the lexicon by WordNet, is of ``kind``."""
    if any(kind in (kinds.kinds_of(o) or ()) for o, _ in kinds.objects):
        return True
    undeclared = [o for o in objects if not kinds.declared(o)]
    found = False
    for o in undeclared:
        ks = kinds.kinds_of(o)
        if ks is None:
            continue
        found = True
        if kind in ks:
            return True
    # without WordNet (nothing undeclared is known), the lexicon cannot be judged: accept it
    return not found and bool(undeclared)


def kinded_positions(kinds: Kinds, action: str) -> tuple[int, ...]:
    """The 1-based argument positions of ``action`` that need a kind other than ``thing``."""
    needs = kinds.needs(action) or ()
    return tuple(i for i, k in enumerate(needs, 1) if k != THING)


def kind_facts(kinds: Kinds, schemas: Sequence[ActionSchema], objects: Iterable[str]) -> list[str]:
    """ASP facts of the kinds a planning problem needs: ``needs(cut,1,edge_tool).`` for every
    kinded argument of the schemas, ``is_a(knife,edge_tool).`` for every object and needed kind
    it has (an object of unknown kind has them all). Empty when no schema needs a kind."""
    needed: set[str] = set()
    out = []
    for a in schemas:
        needs = kinds.needs(a.name) or ()
        for i in kinded_positions(kinds, a.name):
            out.append(fact("needs", a.name, i, needs[i - 1]))   # checked names (asp.fact)
            needed.add(needs[i - 1])
    for o in sorted(set(objects)):
        out += [fact("is_a", o, k) for k in sorted(needed) if kinds.is_a(o, k)]
    return out


def well_kinded_actions(kinds: Kinds, schemas: Sequence[ActionSchema], objects: Iterable[str]) -> list[tuple[str, tuple[str, ...]]]:
    """Every ground action of the schemas over distinct objects whose arguments have the kinds the
    action needs, as (name, args), sorted: what the planner grounds (``act/1``)."""
    objs = sorted(set(objects))
    out = []
    for a in schemas:
        for args in product(objs, repeat=len(a.params)):
            if len(set(args)) == len(args) and kinds.well_kinded(a.name, args):
                out.append((a.name, args))
    return sorted(out)


# ============================================================================ explanation

def explain_unreachable(domain, schemas: Sequence[ActionSchema], objects: Sequence[str], goal,
                        init: Iterable[Atom] = ()) -> str | None:
    """Why no well-kinded plan reaches ``goal`` from ``init`` with these objects, when the kinds
    are the reason; None when they are not (or it cannot be told).

    A goal atom is out of reach when it does not hold initially, every action that adds it lacks
    a well-kinded grounding that makes it, and no axiom can derive its predicate from what can be
    made (a predicate-level over-approximation: the answer is never a false "unreachable"). The
    goal is out of reach when every disjunct of it has such an atom. User rules in ASP cannot be
    analysed: then None."""
    kinds: Kinds = domain.kinds
    laws = domain.dependencies()
    if laws is None or not any(kinds.needs(a.name) for a in schemas):
        return None
    objs = sorted(set(objects))
    init = list(init)
    goal = term_text(goal)
    try:
        disjuncts = to_dnf(goal, limit=2000)
    except Exception:  # noqa: BLE001 - a goal too large to analyse is not explained
        return None
    made: dict[str, set[int]] = {}
    for a in init:
        made.setdefault(a.pred, set()).add(len(a.args))
    for a in schemas:
        if any(True for _ in _groundings(kinds, a, {}, objs)):
            for x in a.adds:
                made.setdefault(x.pred, set()).add(len(x.args))
    made = derivable(laws, made)
    deps = {law.head for law in laws if law.positive}
    reasons = []
    for d in disjuncts:
        variables = _Vars()
        why = None
        for lit in (_body_literal(x, variables, goal) for x in d):
            if lit.atom is None or not lit.positive:
                continue
            why = _atom_out_of_reach(kinds, schemas, objs, lit.atom, init, made, deps)
            if why:
                break
        if why is None:
            return None
        reasons.append(why)
    return reasons[0] if len(set(reasons)) == 1 else "; ".join(dict.fromkeys(reasons))


def _groundings(kinds: Kinds | None, schema: ActionSchema, binding: dict[str, str], objs: Sequence[str]):
    """Argument tuples of ``schema`` over distinct ``objs`` agreeing with ``binding`` (and
    well-kinded, unless ``kinds`` is None)."""
    choices = [[binding[p]] if p in binding else objs for p in schema.params]
    for args in product(*choices):
        if len(set(args)) == len(args) and (kinds is None or kinds.well_kinded(schema.name, args)):
            yield args


def _in_init(atom: Atom, init) -> bool:
    return any(a.pred == atom.pred and len(a.args) == len(atom.args)
               and all(x == y or x[:1].isupper() for x, y in zip(atom.args, a.args)) for a in init)


def _atom_out_of_reach(kinds, schemas, objs, atom: Atom, init, made, deps) -> str | None:
    if _in_init(atom, init):
        return None
    if atom.pred in deps and atom.pred in made:
        return None   # an axiom may derive it
    return _ill_kinded_producers(kinds, schemas, objs, atom)


def _ill_kinded_producers(kinds, schemas, objs, atom: Atom) -> str | None:
    """Why no action makes ``atom`` directly in a well-kinded way, when some action would make it
    ill-kinded; None when a well-kinded action makes it, or none at all does."""
    producers = []
    for a in schemas:
        for eff in a.adds:
            if eff.pred != atom.pred or len(eff.args) != len(atom.args):
                continue
            binding, ok = {}, True
            for e, g in zip(eff.args, atom.args):
                if e in a.params:
                    if not g[:1].isupper():
                        ok = ok and binding.setdefault(e, g) == g
                elif not g[:1].isupper() and e != g:
                    ok = False
            if ok:
                producers.append((a, binding))
    if not producers:
        return None    # nothing makes it at all: not a matter of kinds (see diagnose)
    if any(any(True for _ in _groundings(kinds, a, b, objs)) for a, b in producers):
        return None
    producers = [(a, b) for a, b in producers if any(True for _ in _groundings(None, a, b, objs))]
    if not producers:
        return None    # not even an ill-kinded action makes it: not a matter of kinds
    parts = []
    for a, binding in producers:
        needs = kinds.needs(a.name) or ()
        problems = []
        for p, k in zip(a.params, needs):
            if k == THING:
                continue
            if p in binding:
                o = binding[p]
                if not kinds.is_a(o, k):
                    problems.append(f"{o} is {kinds.describe(o)}, not {kind_phrase(k)}")
            elif not any(kinds.is_a(o, k) for o in objs if o not in binding.values()):
                problems.append(f"no {kind_text(k)} among {', '.join(objs)}")
        bound = [binding[p] for p in a.params if p in binding]
        if len(bound) > 1:
            what = f"no well-kinded {a.name}({', '.join(binding.get(p, '_') for p in a.params)})"
        else:
            what = f"nothing here can {kind_text(a.name)}{' ' + bound[0] if bound else ''}"
        parts.append(f"{what}: {'; '.join(problems) or 'no well-kinded choice of its arguments'}")
    return "; ".join(dict.fromkeys(parts))


def kind_clash_hint(domain, schemas: Sequence[ActionSchema], objects: Sequence[str], goal,
                    init: Iterable[Atom] = ()) -> str | None:
    """For a goal the search found no plan for: the goal atoms (ground, positive, not true
    initially) that no well-kinded action makes directly although an ill-kinded one would, with
    the kind clash, and the swapped atom as a suggestion where a well-kinded action makes it
    (``contained(cucumber,bowl)``: hide's first argument is the container). None when there is none
    (the search's own answer then stands alone). Read after a failed search only: an axiom might
    still have derived the atom, so this explains, it does not decide."""
    kinds: Kinds = domain.kinds
    if not any(kinds.needs(a.name) for a in schemas):
        return None
    objs, init = sorted(set(objects)), list(init)
    try:
        disjuncts = to_dnf(term_text(goal), limit=2000)
    except Exception:  # noqa: BLE001 - a goal too large to analyse is not explained
        return None
    out = []
    for d in disjuncts:
        variables = _Vars()
        for lit in (_body_literal(x, variables, str(goal)) for x in d):
            atom = lit.atom
            if atom is None or not lit.positive or any(a[:1].isupper() for a in atom.args) or _in_init(atom, init):
                continue
            why = _ill_kinded_producers(kinds, schemas, objs, atom)
            if why is None:
                continue
            text = why
            if len(atom.args) == 2 and atom.args[0] != atom.args[1]:
                swapped = Atom(atom.pred, atom.args[::-1])
                makers = [a for a in schemas for eff in a.adds if eff.pred == atom.pred and len(eff.args) == 2
                          and _makes_well_kinded(kinds, a, eff, swapped, objs)]
                if makers:
                    a = makers[0]
                    order = ", ".join(kind_text(k) for k in (kinds.needs(a.name) or ()))
                    text += f"; did you mean {swapped}? ({a.name} takes {order})"
            out.append(text)
    return "; ".join(dict.fromkeys(out)) or None


def _makes_well_kinded(kinds, schema: ActionSchema, eff: Atom, atom: Atom, objs) -> bool:
    binding = {}
    for e, g in zip(eff.args, atom.args):
        if e in schema.params:
            if binding.setdefault(e, g) != g:
                return False
        elif e != g:
            return False
    return any(True for _ in _groundings(kinds, schema, binding, objs))


# ============================================================================ PDDL

def pddl_kind_predicate(kind: str) -> str:
    """The static PDDL predicate of a kind: ``edge_tool`` -> ``kind_edge_tool``."""
    return "kind_" + kind.replace("'", "_")


def pddl_kinds(kinds: Kinds | None, schemas: Sequence[ActionSchema], objects: Iterable[str]) -> tuple[list[str], list[str]]:
    """(predicate declarations, initial facts) of the kinds the schemas need, for the PDDL
    export: ``(kind_edge_tool ?o - thing)`` and ``(kind_edge_tool knife)`` (the facts of
    ``is_a/2``, so Fast Downward plans over the same well-kinded actions as clingo)."""
    if kinds is None:
        return [], []
    needed = sorted({(kinds.needs(a.name) or ())[i - 1] for a in schemas for i in kinded_positions(kinds, a.name)})
    decls = [f"({pddl_kind_predicate(k)} ?o - thing)" for k in needed]
    facts = [f"({pddl_kind_predicate(k)} {o})" for o in sorted(set(objects)) for k in needed if kinds.is_a(o, k)]
    return decls, facts


def pddl_kind_preconditions(kinds: Kinds | None, schema: ActionSchema, var) -> list[str]:
    """The kind preconditions of one action in PDDL (``var`` names a parameter: ``x`` -> ``?x``)."""
    if kinds is None:
        return []
    needs = kinds.needs(schema.name) or ()
    return [f"({pddl_kind_predicate(needs[i - 1])} {var(schema.params[i - 1])})" for i in kinded_positions(kinds, schema.name)]
