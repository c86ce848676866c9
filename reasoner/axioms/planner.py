"""Planning toward a goal by multi-shot incremental solving (clingo's base/step/check pattern).

One Control grounds ``base``, ``state(0)``, ``check(0)`` and then, per time step t, the parts
``step(t)``, ``state(t)``, ``plan(t)``, ``check(t)``: nothing is re-grounded. ``query(t)`` is an
external atom switched on for the current horizon only, so the first horizon with an answer set
gives a shortest plan (one action per step: fewest commands).

Deterministic choice among equally short plans: the plan whose sequence of actions is
lexicographically least, comparing step 1 first, where actions are ordered by clingo's term
order (fewer arguments first, then the name, then the arguments:
``cut(knife,cucumber)`` < ``grasp(left_hand,knife)`` < ``grasp(right_hand,knife)``).
It is computed by a lexicographic ``#minimize`` (a priority per step). Several plans: the n
least in that order, found by excluding each plan found and solving again.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Iterable, Sequence

import clingo

from ..errors import InconsistencyError, PlanningError, ReasoningError
from ..observations import Command, Plan
from .asp import HANDS, Context, check_object, fact, hand_name, new_control, parse_symbol, term
from .compiler import ActionSchema, Atom, check_atom, compile_goal, goal_literals, ground_atom, term_text
from .affordances import explain_unreachable, kind_facts
from .domain import Domain
from .grasps import grasp_for
from .world import World

__all__ = ["PlanResult", "plan", "planning_actions", "relevant_actions", "problem_objects", "to_command", "ground_action", "replay", "plan_trees"]

Feasibility = Callable[[Command], bool]

# Unsatisfiable-core optimisation proves the lexicographic tie-break much faster than
# branch-and-bound here; "frumpy" (conservative defaults) was the fastest configuration on
# the benchmark's unsatisfiable horizons (about 2x over handy/trendy on 12 objects).
_SOLVER_OPTIONS = ("--opt-strategy=usc", "--configuration=frumpy")


@dataclass(frozen=True)
class PlanResult:
    """Shortest plans for a goal: the commands, the ASP actions, the length and timing."""
    plans: tuple[Plan, ...]
    actions: tuple[tuple[str, ...], ...]
    steps: int
    optimal: bool
    goal: str
    objects: tuple[str, ...]
    time_s: float = field(default=0.0, compare=False)

    @property
    def plan(self) -> Plan:
        return self.plans[0]

    def to_json(self) -> dict:
        """A plan file (``commands``, ``source``, ``goal``: ``mirror execute`` reads it) with the
        planner's figures; ``plan`` repeats the commands (the older key)."""
        commands = [str(c) for c in self.plan.commands]
        out = {"commands": commands, "source": "planned", "goal": self.goal,
               "plan": commands, "steps": self.steps, "optimal": self.optimal}
        if len(self.plans) > 1:
            out["plans"] = [[str(c) for c in p.commands] for p in self.plans]
        return out


def planning_actions(domain: Domain, names: Sequence[str] | None = None) -> tuple[ActionSchema, ...]:
    """The actions the planner may use: the named ones, or every action of the domain with
    synonyms merged (actions with the same effects: the shortest name wins, then the first
    alphabetically — ``cut`` over ``cutting``)."""
    if names:
        return tuple(domain.action(n) for n in names)
    best: dict[tuple, ActionSchema] = {}
    for a in domain.actions:
        old = best.get(a.signature)
        if old is None or (len(a.name), a.name) < (len(old.name), old.name):
            best[a.signature] = a
    return tuple(sorted(best.values(), key=lambda a: a.name))


# Which predicates each shipped axiom derives from which (head -> bodies), for relevance.
_THESIS_DEPS = {"on_top": {"contained", "on_top"}, "contained": {"contained"}, "divided": {"contained", "divided"}}
_COMMONSENSE_DEPS = {"connected": {"on_top"}}


def relevant_actions(domain: Domain, schemas: Sequence[ActionSchema], goal_predicates: set[str]) -> tuple[ActionSchema, ...]:
    """The schemas that can matter for the goal: leaving out an action that changes only
    predicates nothing relevant depends on leaves every shortest plan valid and as short.

    Relevant are the goal's predicates, those of constraints, the premises of axioms deriving a
    relevant predicate, and what a kept action deletes (an axiom could contradict it); actions
    with no effect at all are never needed. With user ASP rules (not analysable) all are kept."""
    if domain.asp:
        return tuple(schemas)
    deps: dict[str, set[str]] = {}
    relevant = set(goal_predicates)
    if domain.thesis:
        for h, b in _THESIS_DEPS.items():
            deps.setdefault(h, set()).update(b)
    if domain.commonsense:
        for h, b in _COMMONSENSE_DEPS.items():
            deps.setdefault(h, set()).update(b)
        relevant |= {"contained", "on_top"}
    for rule in domain.axioms:
        body = {l.atom.pred for l in rule.body if l.atom is not None}
        for h in rule.heads:
            deps.setdefault(h.pred, set()).update(body)
        if rule.forbids:
            relevant |= body | {f.pred for f in rule.forbids}

    def affected(a: ActionSchema) -> set[str]:
        out = {x.pred for x in a.adds + a.dels}
        if domain.commonsense and "connected" in {d.pred for d in a.dels}:
            out.add("on_top")
        return out

    while True:
        size = len(relevant)
        for p in list(relevant):
            relevant |= deps.get(p, set())
        kept = [a for a in schemas if affected(a) & relevant]
        for a in kept:
            relevant |= {d.pred for d in a.dels}
        if len(relevant) == size:
            return tuple(kept)


def problem_objects(objects: Iterable[str], init: Iterable[Atom], goal) -> tuple[str, ...]:
    """The objects present: those named, and the constants of the initial state and the goal."""
    names = {check_object(o, "(an object of the planning problem)") for o in objects}
    atoms = list(init)
    for compiled in goal_literals(goal):
        if compiled.atom is not None:
            atoms.append(compiled.atom)
        else:
            names.update(a for a in compiled.compare if not a[:1].isupper())
    for atom in atoms:
        names.update(a for a in atom.args if not a[:1].isupper())
    return tuple(sorted(n for n in names if n not in HANDS))


def _commuting(domain: Domain, schemas: Sequence[ActionSchema]) -> list[str]:
    """``kind`` of every ground lexicon action and the pairs of action kinds that commute in every
    state: both only add facts, and not one adds ``moved`` while the other adds ``contained``
    (the container ramification reads containment). Sound because the shipped axioms are
    monotone; with user axioms no pair is declared."""
    out = []
    for a in schemas:
        if a.params:
            head = str(a.atom)
            out.append(f"kind({head},{a.name}) :- act({head}).")
    if domain.axioms or domain.asp:
        return out
    adds = {a.name: {x.pred for x in a.adds} for a in schemas}
    free = [a for a in schemas if a.params and not a.dels]
    for a in free:
        for b in free:
            # a shipped causal law reads containment before the step that initiates its trigger:
            # content_moves_with_container (moved) and A3 (divided) do not commute with a hide
            triggers = ({"moved"} if domain.commonsense else set()) | ({"divided"} if domain.thesis else set())
            clash = bool((adds[a.name] & triggers and "contained" in adds[b.name])
                         or ("contained" in adds[a.name] and adds[b.name] & triggers))
            if not clash:
                out.append(f"commuting({a.name},{b.name}).")
    return out


def _goal_predicates(goal) -> set[str]:
    return {lit.atom.pred for lit in goal_literals(goal) if lit.atom is not None}


def to_command(action: clingo.Symbol, tools: frozenset[str] = frozenset()) -> Command:
    """An ASP action as a robot command: ``grasp(left_hand,knife)`` -> ``Grasp_PoS(LeftHand, knife)``."""
    args = [str(a) for a in action.arguments]
    if action.name == "grasp":
        return Command(action="Grasp", args=(hand_name(args[0]), args[1]),
                       grasp=grasp_for(args[1], args[1] in tools))
    if action.name == "ungrasp":
        return Command(action="Ungrasp", args=(hand_name(args[0]), args[1]))
    return Command(action=action.name[:1].upper() + action.name[1:], args=tuple(args))


class _Context:
    """The grounding context: ``@feasible(A)`` asks the executor's check about action A."""

    def __init__(self, check: Feasibility | None):
        self.check = check
        self.asked: dict[str, bool] = {}

    def feasible(self, action: clingo.Symbol) -> clingo.Symbol:
        ok = True
        if self.check is not None:
            ok = bool(self.check(to_command(action)))
        self.asked[str(action)] = ok
        return clingo.Number(1 if ok else 0)

    def feasible_use(self, hand: clingo.Symbol, action: clingo.Symbol) -> clingo.Symbol:
        """``@feasible_use(H,A)``: can action A be done with its tool in hand H (the check's ``use``
        method, when it has one; body.py's program reads the answer)."""
        use = getattr(self.check, "use", None)
        ok = True if use is None else bool(use(to_command(action), hand_name(str(hand))))
        return clingo.Number(1 if ok else 0)


def plan(domain: Domain, goal, init: Iterable[str | Atom] = (), objects: Iterable[str] = (), *,
         horizon: int = 30, time_limit: float | None = None, n_plans: int = 1,
         feasible: Feasibility | None = None, actions: Sequence[str] | None = None,
         tie_break: bool = True) -> PlanResult:
    """Shortest plans reaching ``goal`` (a formula) from ``init`` (primitive facts).

    ``horizon`` bounds the plan length, ``time_limit`` (seconds) the whole search: running out
    raises ``PlanningError`` ("no plan within …"), never a wrong plan. ``feasible`` is the
    executor's check of a command (consulted once per ground action while grounding).
    ``tie_break=False`` skips the lexicographic tie-break (faster; any shortest plan).
    """
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + float(time_limit)
    goal_term = term_text(goal)
    init_atoms = [check_atom(a, "initial fact") if isinstance(a, Atom) else ground_atom(a) for a in init]
    objs = problem_objects(objects, init_atoms, goal_term)
    if not objs:
        raise PlanningError("no objects: name them with objects=… (--objects), the initial state or the goal")
    schemas = planning_actions(domain, actions)
    schemas = relevant_actions(domain, schemas, _goal_predicates(goal_term))
    why = explain_unreachable(domain, schemas, objs, goal_term, init_atoms)   # kinds (affordances)
    if why:
        raise PlanningError(f"no plan reaches {goal_term}: {why}")
    # The initial state must itself be consistent.
    World((), domain, init_atoms)
    goal_rules = compile_goal(goal_term)

    ctl = new_control(_SOLVER_OPTIONS)
    facts = ["hand(left_hand). hand(right_hand)."]
    facts += [fact("object", o) for o in objs]    # clingo's symbol API, from checked names
    facts += sorted(fact("init", term(a.pred, a.args)) for a in init_atoms)
    facts.append("feasible(A) :- act(A), @feasible(A) = 1." if feasible else "feasible(A) :- act(A).")
    if feasible is not None and hasattr(feasible, "use"):   # per hand: body.py's program reads it
        facts.append("infeasible_use(A,H) :- act(A), tool(A,_), hand(H), @feasible_use(H,A) = 0.")
    facts += _commuting(domain, schemas)
    facts += kind_facts(domain.kinds, schemas, objs)   # needs/3, is_a/2 (kinds.lp)
    from .diagnose import check_goal  # a goal fluent nothing produces: one clear error, no search
    check_goal(domain, goal_term, init_atoms, schemas)
    try:
        ctl.add("base", [], "\n".join(facts) + "\n#show occurs/2.\n")
        ctl.add("base", [], domain.planning_program(schemas))
        ctl.add("check", ["t"], goal_rules)
        checker = _Context(feasible)
        context = Context(feasible=checker.feasible, feasible_use=checker.feasible_use)   # the only @-functions
        ctl.ground([("base", [])], context=context)
    except RuntimeError as exc:
        raise ReasoningError(f"clingo could not ground the planning problem: {'; '.join(ctl.messages) or exc}") from None
    acts = sorted(s.symbol.arguments[0] for s in ctl.symbolic_atoms.by_signature("act", 1))
    ctl.add("ranks", [], "".join(f"rank({a},{i}).\n" for i, a in enumerate(acts)))
    if tie_break:
        ctl.add("plan", ["t"], f"#minimize {{ R@({horizon + 1}-t),t : occurs(A,t), rank(A,R) }}.")
    ctl.ground([("ranks", [])])

    def remaining() -> float | None:
        if deadline is None:
            return None
        left = deadline - time.perf_counter()
        if left <= 0:
            raise PlanningError(f"no plan within {time_limit:g} s (time limit reached at horizon {t})")
        return left

    for t in range(0, horizon + 1):
        remaining()
        if t == 0:
            ctl.ground([("state", [clingo.Number(0)]), ("check", [clingo.Number(0)])], context=context)
        else:
            ctl.release_external(clingo.Function("query", [clingo.Number(t - 1)]))
            parts = [(p, [clingo.Number(t)]) for p in ("step", "state", "plan", "check")]
            ctl.ground(parts, context=context)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)
        found = _solve(ctl, remaining, time_limit, t)
        if found is None:
            continue
        plans = [found]
        while len(plans) < n_plans:
            ctl.add(f"exclude{len(plans)}", [], ":- " + ", ".join(f"occurs({a},{i})" for i, a in enumerate(plans[-1], 1)) + ".")
            ctl.ground([(f"exclude{len(plans)}", [])])
            nxt = _solve(ctl, remaining, time_limit, t)
            if nxt is None:
                break
            plans.append(nxt)
        return PlanResult(tuple(_as_plan(p, str(goal_term)) for p in plans), tuple(tuple(str(a) for a in p) for p in plans),
                          t, True, str(goal_term), objs, time.perf_counter() - t0)
    raise PlanningError(f"no plan of at most {horizon} steps reaches {goal_term}")


def _solve(ctl: clingo.Control, remaining, time_limit, t) -> list[clingo.Symbol] | None:
    best: list[list[clingo.Symbol]] = []

    def on_model(model: clingo.Model):  # a Model is valid only inside its callback: copy out
        occ = sorted((s for s in model.symbols(shown=True) if s.name == "occurs"), key=lambda s: s.arguments[1].number)
        best[:] = [[s.arguments[0] for s in occ]]

    with ctl.solve(on_model=on_model, async_=True) as handle:
        left = remaining()
        finished = handle.wait(left) if left is not None else handle.wait()
        if not finished:
            handle.cancel()
            if not best:
                raise PlanningError(f"no plan within {time_limit:g} s (still searching at horizon {t})")
        result = handle.get()
    if best:
        return best[0]
    if result.unsatisfiable or result.exhausted:
        return None
    raise PlanningError(f"no plan within {time_limit:g} s (still searching at horizon {t})")


def _as_plan(actions: list[clingo.Symbol], goal: str) -> Plan:
    tools = frozenset(str(a.arguments[0]) for a in actions if a.name not in ("grasp", "ungrasp") and a.arguments)
    return Plan(commands=tuple(to_command(a, tools) for a in actions), source="planned", goal=goal)


def ground_action(domain: Domain, action: str | clingo.Symbol):
    """The observed-action form (atom and effects) of one ground planned action."""
    from .world import Observed
    sym = parse_symbol(action) if isinstance(action, str) else action   # a ReasoningError for non-terms
    args = tuple(str(a) for a in sym.arguments)
    if sym.name in ("grasp", "ungrasp"):
        held = Atom("holding", args)
        return Observed(Atom(sym.name, args), (held,) if sym.name == "grasp" else (), (held,) if sym.name == "ungrasp" else (), str(sym))
    schema = domain.action(sym.name)
    sub = dict(zip(schema.params, args))
    inst = lambda a: Atom(a.pred, tuple(sub.get(x, x) for x in a.args))
    return Observed(Atom(sym.name, args), tuple(inst(a) for a in schema.adds), tuple(inst(d) for d in schema.dels), str(sym))


def replay(domain: Domain, actions: Iterable[str | clingo.Symbol], init: Iterable[str | Atom] = ()) -> World:
    """Deduce what a plan does: its actions observed from ``init`` (checks a plan independently)."""
    return World([ground_action(domain, a) for a in actions], domain, init)


def plan_trees(p: Plan) -> list:
    """The MACFG forests a person performing the plan would produce, one per observed triplet
    (empty when the MACFG part is absent or the plan starts with objects already held)."""
    try:
        from ..macfg import OnlineParser, triplets_from_commands
    except ImportError:
        return []
    import warnings
    from ..errors import MirrorError
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return OnlineParser().feed_all(triplets_from_commands(p.commands))
    except MirrorError:
        return []
