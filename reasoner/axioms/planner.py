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

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import clingo

from ..errors import PlanningError, ReasoningError
from ..observations import Command, Plan
from .affordances import explain_unreachable, kind_clash_hint, kind_facts
from .asp import (
    HANDS,
    Context,
    check_object,
    fact,
    hand_name,
    new_control,
    parse_symbol,
    term,
)
from .compiler import (
    ActionSchema,
    Atom,
    check_atom,
    compile_goal,
    goal_literals,
    ground_atom,
    term_text,
)
from .domain import Domain
from .grasps import grasp_for
from .world import World

__all__ = ["PlanResult", "ground_action", "plan", "plan_trees", "planning_actions", "problem_objects", "relevant_actions", "replay", "to_command"]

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


def relevant_actions(domain: Domain, schemas: Sequence[ActionSchema], goal_predicates: set[str],
                     ignore: frozenset[str] = frozenset()) -> tuple[ActionSchema, ...]:
    """The schemas that can matter for the goal: leaving out an action that changes only
    predicates nothing relevant depends on leaves every shortest plan valid and as short.

    Relevant are the goal's predicates, everything a constraint or a deleting law reads, what an
    axiom making a relevant predicate reads, and what a kept action deletes (an axiom could
    contradict it); an action also changes the heads of the causal laws it triggers. Actions
    with no effect at all are never needed. The axioms are read from their programs
    (``Domain.dependencies``); user ASP rules that cannot be analysed keep every action.
    ``ignore``: names of laws left out of the analysis (the fast planner's heuristic, see
    ``_supports_matter``)."""
    laws = domain.dependencies()
    if laws is None:
        return tuple(schemas)
    laws = [law for law in laws if law.name not in ignore]
    deps: dict[str, set[str]] = {}
    relevant = set(goal_predicates)
    for law in laws:
        deps.setdefault(law.head, set()).update(law.reads)
        if law.does in ("forbid", "del"):
            relevant |= law.reads
    triggered = [(sign, pred, law.head) for law in laws if law.kind == "causal" for sign, pred in law.triggers]

    def affected(a: ActionSchema) -> set[str]:
        changes = {"add": {x.pred for x in a.adds}, "del": {d.pred for d in a.dels}}
        return changes["add"] | changes["del"] | {head for sign, pred, head in triggered if pred in changes[sign]}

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


# Causal laws whose interactions the planning program checks per object instead of per action kind
# (planning.lp, moving/3 and move_clash/2): move_ends_support reads the moves of the step itself and
# ends supports, which two moves of unrelated objects (or a move and a cut elsewhere) never notice.
OBJECT_LEVEL_LAWS = frozenset({"move_ends_support"})


def _commuting(domain: Domain, schemas: Sequence[ActionSchema]) -> list[str]:
    """``kind`` of every ground lexicon action and the pairs of action kinds that commute in every
    state: both only add facts, and neither adds the trigger of a causal law that reads, in the
    state before the step, what the other adds (content_moves_with_container and A3 read
    containment: a push or a cut does not commute with a hide). The laws of OBJECT_LEVEL_LAWS are
    left to planning.lp, which keeps two actions apart where, object by object, they interact
    through them (two moves of one thing or of things one stands on or in the other, a move out of
    a container that a cut of the same step divides). Sound because the shipped axioms are
    analysed; with user axioms no pair is declared."""
    out = []
    for a in schemas:
        if a.params:
            head = str(a.atom)
            out.append(f"kind({head},{a.name}) :- act({head}).")
    if domain.axioms or domain.asp:
        return out
    # (trigger, what the law reads besides it) of each causal law a step's additions can fire
    causal = [(pred, law.reads - {pred}) for law in domain.dependencies() or ()
              if law.kind == "causal" and law.name not in OBJECT_LEVEL_LAWS
              for sign, pred in law.triggers if sign == "add"]
    adds = {a.name: {x.pred for x in a.adds} for a in schemas}
    free = [a for a in schemas if a.params and not a.dels]

    def clash(x: set[str], y: set[str]) -> bool:
        return any(trigger in x and reads & y for trigger, reads in causal)

    for a in free:
        for b in free:
            if not (clash(adds[a.name], adds[b.name]) or clash(adds[b.name], adds[a.name])):
                out.append(f"commuting({a.name},{b.name}).")
    return out


def _supports_matter(domain: Domain, init: Sequence[Atom], goal) -> bool:
    """Whether ending a support (move_ends_support) can matter to the fast planner's relevance: an
    initial fact or a negated goal literal of what the law ends (on_top, contained). Where none
    is, nothing stands on or in anything but what the plan itself puts there, and an action that
    is relevant only because it ends supports (a push, an uncover, for a placing goal) is left out:
    a heuristic, not proven (the exact prover never leaves it out; the fast plan is replayed)."""
    heads = {law.head for law in domain.dependencies() or () if law.name in OBJECT_LEVEL_LAWS}
    if any(a.pred in heads for a in init):
        return True
    return any(not lit.positive and lit.atom is not None and lit.atom.pred in heads for lit in goal_literals(goal))


def _goal_objects(goal, objects: Sequence[str]):
    """The goal with each free variable that names a declared object (``objects``; an initial
    fact is ground, so it names none) read as that object: in the notation a name of one letter and digits (``o5``, ``x1``) is
    a variable, but ``divided(o5)`` over the object o5 means o5. Any other free variable is an
    error (``ReasoningError``): "any object" is written ``exists x.…``, so a goal never quietly
    means something other than what it names."""
    from ..logic import Const, free_names, substitute_many
    free = sorted(free_names(goal))
    if not free:
        return goal
    declared = {str(o) for o in objects}
    unknown = [n for n in free if n not in declared]
    if unknown:
        n = unknown[0]
        raise ReasoningError(f"goal {goal}: {n!r} reads as a variable (one letter and digits) and names no "
                             f"object of the problem: write 'exists {n}.…' for any object, or declare {n} "
                             "(--objects, objects=…)")
    return substitute_many(goal, {n: Const(n) for n in free})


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
         tie_break: bool = True, optimal: bool | None = None,
         progress: Callable[[str], None] | None = None) -> PlanResult:
    """Shortest plans reaching ``goal`` (a formula) from ``init`` (primitive facts).

    ``horizon`` bounds the plan length, ``time_limit`` (seconds, finite and positive; None or
    ``inf``: no limit) the whole search, grounding included: running out raises
    ``PlanningError`` ("no plan within …"), never a wrong plan. ``feasible`` is the executor's
    check of a command (consulted once per ground action while grounding).

    ``optimal=True``: the exact prover (one action per step; the first horizon with a plan is
    the fewest commands; ``tie_break`` picks the lexicographically least of them, ``False``
    any). ``optimal=False``: the fast planner for kitchen-sized scenes (see ``_fast_search``:
    relevant objects only, parallel steps, fewest commands found within a budget, canonical
    order); its result says ``optimal=False`` (not proven). ``optimal=None`` (default): the
    prover for problems of at most ``EXACT_OBJECTS`` objects or several plans, else the fast
    planner. ``progress`` is called with a line per horizon reached.
    """
    t0 = time.perf_counter()
    time_limit = check_time_limit(time_limit)
    deadline = None if time_limit is None else t0 + time_limit
    goal_term = term_text(goal)
    objects = tuple(objects)
    init_atoms = [check_atom(a, "initial fact") if isinstance(a, Atom) else ground_atom(a) for a in init]
    goal_term = _goal_objects(goal_term, objects)
    objs = problem_objects(objects, init_atoms, goal_term)
    if not objs:
        raise PlanningError("no objects: name them with objects=… (--objects), the initial state or the goal")
    schemas = planning_actions(domain, actions)
    from .diagnose import (
        check_goal,  # a goal fluent nothing produces: one clear error, no search
    )
    check_goal(domain, goal_term, init_atoms, schemas)
    if horizon < 0 or n_plans < 1:
        raise ReasoningError(f"horizon must be at least 0 (got {horizon}) and n_plans at least 1 (got {n_plans})")
    exact = bool(optimal) or n_plans > 1 or (optimal is None and len(objs) <= EXACT_OBJECTS)
    ignore = frozenset() if exact or _supports_matter(domain, init_atoms, goal_term) else OBJECT_LEVEL_LAWS
    schemas = relevant_actions(domain, schemas, _goal_predicates(goal_term), ignore)
    why = explain_unreachable(domain, schemas, objs, goal_term, init_atoms)   # kinds (affordances)
    if why:
        raise PlanningError(f"no plan reaches {goal_term}: {why}")
    try:
        return _plan(domain, goal_term, init_atoms, objs, schemas, exact, horizon=horizon, time_limit=time_limit,
                     feasible=feasible, actions=actions, tie_break=tie_break, n_plans=n_plans, progress=progress,
                     t0=t0, deadline=deadline)
    except PlanningError as exc:
        if not exc.message.startswith("no plan of at most"):
            raise
        hint = kind_clash_hint(domain, schemas, objs, goal_term, init_atoms)
        if hint is None:
            raise
        raise PlanningError(f"{exc.message}: {hint}") from None


def _plan(domain, goal_term, init_atoms, objs, schemas, exact, *, horizon, time_limit, feasible, actions,
          tie_break, n_plans, progress, t0, deadline) -> PlanResult:
    """The search of ``plan`` (its arguments checked)."""
    all_objs, all_init = objs, init_atoms   # the prover's fallback plans over the whole problem
    if not exact:
        objs, init_atoms = relevant_objects(domain, objs, init_atoms, goal_term, schemas)
    # The initial state must itself be consistent.
    World((), domain, init_atoms)
    goal_rules = compile_goal(goal_term)

    ctl = new_control(_SOLVER_OPTIONS if exact else _FAST_OPTIONS)
    facts = ["hand(left_hand). hand(right_hand)."]
    facts += [fact("object", o) for o in objs]    # clingo's symbol API, from checked names
    facts += sorted(fact("init", term(a.pred, a.args)) for a in init_atoms)
    facts.append("feasible(A) :- act(A), @feasible(A) = 1." if feasible else "feasible(A) :- act(A).")
    if feasible is not None and hasattr(feasible, "use"):   # per hand: body.py's program reads it
        facts.append("infeasible_use(A,H) :- act(A), tool(A,_), hand(H), @feasible_use(H,A) = 0.")
    facts += _commuting(domain, schemas)
    facts += kind_facts(domain.kinds, schemas, objs)   # needs/3, is_a/2 (kinds.lp)
    search = _Search(t0, deadline, time_limit, horizon, progress)
    search.before_base(len(objs), len(schemas))
    try:
        ctl.add("base", [], "\n".join(facts) + "\n#show occurs/2.\n")
        program = domain.planning_program(schemas)
        ctl.add("base", [], program)
        ctl.add("check", ["t"], goal_rules)
        checker = _Context(feasible)
        context = Context(feasible=checker.feasible, feasible_use=checker.feasible_use)   # the only @-functions
        ctl.ground([("base", [])], context=context)
    except RuntimeError as exc:
        raise ReasoningError(f"clingo could not ground the planning problem: {'; '.join(ctl.messages) or exc}") from None
    if not exact:
        try:
            return _fast_search(ctl, context, search, str(goal_term), objs, "\n".join(facts),
                                program, goal_rules)
        except _NotSequential:   # user axioms the parallel steps do not model: the prover decides
            left = None if deadline is None else max(deadline - time.perf_counter(), 1e-3)
            return plan(domain, goal_term, all_init, all_objs, horizon=horizon, time_limit=left, feasible=feasible,
                        actions=actions, tie_break=tie_break, optimal=True, progress=progress)
    acts = sorted(s.symbol.arguments[0] for s in ctl.symbolic_atoms.by_signature("act", 1))
    ctl.add("ranks", [], "".join(f"rank({a},{i}).\n" for i, a in enumerate(acts)))
    if tie_break:
        ctl.add("plan", ["t"], f"#minimize {{ R@({horizon + 1}-t),t : occurs(A,t), rank(A,R) }}.")
    ctl.ground([("ranks", [])])

    for t in range(horizon + 1):
        search.left(t)
        if t == 0:
            ctl.ground([("state", [clingo.Number(0)]), ("check", [clingo.Number(0)])], context=context)
        else:
            search.before_grounding(t, len(objs))
            ctl.release_external(clingo.Function("query", [clingo.Number(t - 1)]))
            parts = [(p, [clingo.Number(t)]) for p in ("step", "state", "plan", "seq", "check")]
            search.ground(ctl, parts, context)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)
        search.report(t)
        found = _solve(ctl, search, t)
        if found is None:
            continue
        plans = [found]
        while len(plans) < n_plans:
            ctl.add(f"exclude{len(plans)}", [], ":- " + ", ".join(f"occurs({a},{i})" for i, a in enumerate(plans[-1], 1)) + ".")
            ctl.ground([(f"exclude{len(plans)}", [])])
            nxt = _solve(ctl, search, t)
            if nxt is None:
                break
            plans.append(nxt)
        return PlanResult(tuple(_as_plan(p, str(goal_term)) for p in plans), tuple(tuple(str(a) for a in p) for p in plans),
                          t, True, str(goal_term), objs, time.perf_counter() - t0)
    raise PlanningError(f"no plan of at most {horizon} steps reaches {goal_term}")


def _solve(ctl: clingo.Control, search: _Search, t: int) -> list[clingo.Symbol] | None:
    best: list[list[clingo.Symbol]] = []

    def on_model(model: clingo.Model):  # a Model is valid only inside its callback: copy out
        occ = sorted((s for s in model.symbols(shown=True) if s.name == "occurs"), key=lambda s: s.arguments[1].number)
        best[:] = [[s.arguments[0] for s in occ]]

    with ctl.solve(on_model=on_model, async_=True) as handle:
        left = search.left(t)
        finished = handle.wait(left) if left is not None else handle.wait()
        if not finished:
            handle.cancel()
            if not best:
                raise PlanningError(f"no plan within {search.limit:g} s (still searching at horizon {t})")
        result = handle.get()
    if best:
        return best[0]
    if result.unsatisfiable or result.exhausted:
        return None
    raise PlanningError(f"no plan within {search.limit:g} s (still searching at horizon {t})")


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


# --------------------------------------------------------------------------- time limits

def check_time_limit(limit) -> float | None:
    """A planning time limit in seconds: None or ``inf`` mean none; anything else must be a finite
    number above 0 (``ReasoningError`` otherwise: bad input, not a failed search)."""
    if limit is None:
        return None
    if isinstance(limit, bool):
        raise ReasoningError(f"time limit {limit!r} is not a number of seconds")
    try:
        value = float(limit)
    except (TypeError, ValueError):
        raise ReasoningError(f"time limit {limit!r} is not a number of seconds") from None
    if math.isnan(value):
        raise ReasoningError("time limit nan is not a number of seconds")
    if value == math.inf:
        return None
    if value <= 0:
        raise ReasoningError(f"time limit {value:g} must be above 0 seconds (inf: no limit)")
    return value


# The command line's default time limit (seconds); Mind.plan's is the same.
DEFAULT_TIME_LIMIT = 60.0

# Grounding one step costs about this many seconds per objects^3 (the static axioms join three
# objects; measured with the seed lexicon: 22 objects, about 0.2 s a step on an idle core, 1 s at
# load 10); used to refuse a first step that cannot be grounded within the time limit (clingo's
# grounding cannot be interrupted; later steps are predicted from the step before).
_GROUND_S_PER_UNIT = 2e-5
# ... and the ground actions per objects^2 x action schemas (302 objects, 5 schemas: 25-60 s at load 10).
_BASE_S_PER_UNIT = 5e-6


class _Search:
    """The clock of one planning call: the deadline, grounding within it, progress lines."""

    def __init__(self, t0: float, deadline: float | None, limit: float | None, horizon: int,
                 progress: Callable[[str], None] | None):
        self.t0, self.deadline, self.limit, self.horizon, self.progress = t0, deadline, limit, horizon, progress
        self.last_ground = 0.0
        self.reached = 0

    def left(self, t: int) -> float | None:
        """Seconds left (None: no limit); ``PlanningError`` when none are."""
        if self.deadline is None:
            return None
        left = self.deadline - time.perf_counter()
        if left <= 0:
            raise PlanningError(f"no plan within {self.limit:g} s (time limit reached at horizon {t})")
        return left

    def before_grounding(self, t: int, n_objects: int) -> None:
        """Refuse to start grounding horizon ``t`` when it would not end within the limit:
        predicted from the last step's grounding time, or for the first step from the problem's
        size."""
        left = self.left(t - 1)
        if left is None:
            return
        guess = self.last_ground if t > 1 else _GROUND_S_PER_UNIT * n_objects ** 3
        if guess > left:
            raise PlanningError(f"no plan within {self.limit:g} s (time limit reached at horizon {t - 1}: "
                                f"grounding horizon {t} for {n_objects} objects would take about {guess:.1f} s)")

    def before_base(self, n_objects: int, n_schemas: int) -> None:
        """Refuse to ground the ground actions (objects^2 x schemas) when that would not end
        within the limit."""
        left = self.left(0)
        guess = _BASE_S_PER_UNIT * n_objects ** 2 * max(1, n_schemas)
        if left is not None and guess > left:
            raise PlanningError(f"no plan within {self.limit:g} s (time limit reached at horizon 0: grounding the "
                                f"actions of {n_objects} objects would take about {guess:.1f} s)")

    def ground(self, ctl: clingo.Control, parts, context) -> None:
        g0 = time.perf_counter()
        ctl.ground(parts, context=context)
        self.last_ground = time.perf_counter() - g0

    def report(self, t: int, what: str = "searching") -> None:
        self.reached = t
        if self.progress is not None:
            self.progress(f"horizon {t}: {what} ({time.perf_counter() - self.t0:.1f} s)")


# --------------------------------------------------------------------------- the fast planner
#
# For kitchen-sized scenes (plan(..., optimal=False)). What it does, in order (the remedies of
# the planning study; each was measured with benchmarks/bench_plan_kitchen.py, see docs/planning.md):
#  1. relevance: only the objects the goal names, those the initial state links to them, the
#     objects held, and of the blank objects (named nowhere) at most SPARES per kind among those
#     that can be the tool of an action acting on something else (a knife to cut with, a bowl to
#     carry things in); more blank objects of one kind are interchangeable with the one kept;
#  2. parallel steps (planning.lp, par(t)): a step is a set of actions every order of which is a
#     valid sequence with one result, in earliest-step normal form, the hands' symmetry broken;
#     the solver prefers leaving actions out (a sign heuristic: without it plans were 3x longer);
#  3. horizons: each gets a slice of FAST_SLICE conflicts; a horizon not refuted within it is
#     passed over (a plan fits every longer horizon too, with empty last steps);
#  4. fewest commands: a #minimize of the number of actions over the first horizon with a plan
#     plus FAST_SLACK steps, below the first plan's count, in chunks of FAST_CHUNK conflicts until
#     FAST_PATIENCE chunks in a row find nothing better or FAST_BUDGET conflicts are spent; the
#     best plan found is kept. Budgets count solver conflicts, not seconds, so the plan does not
#     depend on the machine's load (the time limit still stops everything);
#  5. the canonical order: the steps in order, the actions of a step in clingo's term order
#     (``cut(knife,cucumber)`` < ``grasp(left_hand,knife)`` < ``grasp(right_hand,knife)``):
#     deterministic (one solver thread, fixed seed, work budgets);
#  6. the sequence is replayed through the exact prover's program (one action per step: the
#     body, the axioms, feasibility) and must reach the goal.
# Measured and left out: greedy shortening (dropping commands that still replay) never shortened
# a plan after step 4 and cost up to 2 s; two spares per kind instead of one gave longer plans
# (80 against 78 commands on 8 tasks) more slowly; a slack of 2 steps: 79 commands.
# The solver configuration (benchmarks/bench_plan_kitchen.py, all 33 tasks, the same conflict
# budgets, load 7-9): clasp's "jumpy" found 179 commands against the default's 183 with a third
# less time (contain-4: 10 commands, the proven optimum, instead of 12; mixed-8: 14 instead of
# 16), and with it 2500 conflicts for the fewest commands gave the same plans as 5000 in half the
# time (1500: 53 against 52 commands on the 5 slowest tasks; 1000: 54). The fewest-commands search
# runs in chunks of FAST_CHUNK conflicts and stops after FAST_PATIENCE chunks without a better plan
# (or FAST_BUDGET in all): on the 10 slowest tasks the same 88 commands as one 2500-conflict solve,
# with about 30% less CPU (mixed-6: 1.1 against 1.7 s), where no better plan turns up. tweety, trendy, crafty,
# handy, --restart-on-model, --opt-heuristic=sign,model, bb,dec and usc were no better (usc: 59
# against 56 on those 5). #edge for on_top's acyclicity instead of the ground closure (above/3):
# 68 against 65 commands and slower on 7 tasks, so not used.
# The result is not proven optimal (PlanResult.optimal is False): the exact prover is
# plan(..., optimal=True).

EXACT_OBJECTS = 5
SPARES = 1
FAST_SLACK = 1
FAST_SLICE = 500
FAST_BUDGET = 5000
FAST_CHUNK = 500
FAST_PATIENCE = 2
_FAST_OPTIONS = ("--heuristic=Domain", "--opt-strategy=bb", "--configuration=jumpy")


def _goal_constants(goal) -> tuple[set[str], bool]:
    """The constants a goal names, and whether it has (existential) variables."""
    names, variables = set(), False
    for lit in goal_literals(goal):
        args = lit.atom.args if lit.atom is not None else lit.compare
        for a in args:
            if a[:1].isupper():
                variables = True
            else:
                names.add(a)
    return names, variables


def _kind_key(domain: Domain, obj: str) -> tuple:
    """What tells interchangeable blank objects apart: their kinds, where the domain has any."""
    of = getattr(getattr(domain, "kinds", None), "kinds_of", None)
    if not callable(of):
        return ()
    kinds = of(obj)
    return ("?",) if kinds is None else tuple(sorted(str(k) for k in kinds))


def _fits_first(domain: Domain, schema: ActionSchema, obj: str) -> bool:
    """Whether ``obj`` may be the first argument (the tool) of ``schema`` by the domain's kinds."""
    kinds = getattr(domain, "kinds", None)
    needs = getattr(kinds, "needs", None)
    if not callable(needs):
        return True
    need = needs(schema.name)
    if not need or need[0] == "thing":
        return True
    have = kinds.kinds_of(obj)
    return have is None or need[0] in have


def _spare_use(schema: ActionSchema) -> bool:
    """Whether a blank object can help as the tool of ``schema``: an effect on another argument
    (``cut``: divided(y); ``push``: moved(y)) or the tool as a container (``hide``: contained(x,y),
    a carrier whose moves and cuts reach what it holds). Effects only about the tool itself
    (``put_on_top(x,y)`` puts the blank object somewhere) never serve a goal that does not name it."""
    if not schema.params:
        return False
    tool = schema.params[0]
    return any(tool not in a.args or (a.pred == "contained" and a.args[:1] == (tool,)) for a in schema.adds)


def relevant_objects(domain: Domain, objs: Sequence[str], init: Sequence[Atom], goal,
                     schemas: Sequence[ActionSchema] = ()) -> tuple[tuple[str, ...], list[Atom]]:
    """The objects (and initial facts) the fast planner grounds (see step 1 above): the goal's,
    those the initial state links to them (closed over shared facts), the objects held, and of
    the blank objects (named by no initial fact) at most ``SPARES`` per kind among those that
    can be the tool of an action with an effect on something else.

    A goal with variables (``exists x. divided(x)``) may be met by any object: all are kept."""
    named, variables = _goal_constants(goal)
    if variables:
        return tuple(objs), list(init)
    relevant = set(named) | {a.args[1] for a in init if a.pred == "holding" and len(a.args) == 2}
    facts = [a for a in init if a.pred != "holding"]
    changed = True
    while changed:
        changed = False
        for a in facts:
            args = set(a.args)
            if args & relevant and not args <= relevant:
                relevant |= args
                changed = True
    mentioned = {x for a in init for x in a.args}
    useful = [s for s in schemas if _spare_use(s)]
    per_kind: dict[tuple, int] = {}
    for o in sorted(objs):
        if o in relevant or o in mentioned or not any(_fits_first(domain, s, o) for s in useful):
            continue
        key = _kind_key(domain, o)
        if per_kind.get(key, 0) < SPARES:
            per_kind[key] = per_kind.get(key, 0) + 1
            relevant.add(o)
    kept = tuple(o for o in objs if o in relevant)
    return kept, [a for a in init if all(x in relevant or x in HANDS for x in a.args)]


def _fast_search(ctl: clingo.Control, context, search: _Search, goal: str, objs: tuple[str, ...],
                 facts: str, program: str, goal_rules: str) -> PlanResult:
    ctl.configuration.solve.opt_mode = "ignore"
    parts = ("step", "state", "plan", "par", "cost", "check")

    def grow(t: int) -> None:
        if t == 0:
            search.ground(ctl, [("state", [clingo.Number(0)]), ("check", [clingo.Number(0)])], context)
        else:
            search.before_grounding(t, len(objs))
            ctl.release_external(clingo.Function("query", [clingo.Number(t - 1)]))
            search.ground(ctl, [(p, [clingo.Number(t)]) for p in parts], context)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)

    found = None
    for t in range(search.horizon + 1):
        grow(t)
        search.report(t)
        # a time slice per horizon: a horizon too short is often slow to refute (a counting
        # argument over the hands), and a plan also fits every longer horizon (empty last steps)
        found, _ = _solve_steps(ctl, search, t, FAST_SLICE)
        if found is not None:
            break
    if found is None:
        raise PlanningError(f"no plan of at most {search.horizon} steps reaches {goal}")
    first = t
    proven = not found
    if found:
        top = min(first + FAST_SLACK, search.horizon)
        for t in range(first + 1, top + 1):
            grow(t)
        search.report(top, f"first plan {len(found)} commands at horizon {first}; fewest commands")
        spent, stalled = 0, 0
        while spent < FAST_BUDGET and stalled < FAST_PATIENCE:
            ctl.configuration.solve.opt_mode = f"opt,{len(found) - 1}"
            better, proven = _solve_steps(ctl, search, top, FAST_CHUNK, have_plan=True)
            spent += FAST_CHUNK
            stalled = 0 if better is not None else stalled + 1
            if better is not None:
                found = better
            if proven:
                break
        search.report(top, f"{len(found)} commands{' (fewest at this horizon)' if proven else ''}")
    actions = _sequence(facts, program, goal_rules, found, context)
    if actions is None:
        raise _NotSequential(", ".join(str(a) for _, a in sorted(found)))
    return PlanResult((_as_plan(actions, goal),), (tuple(str(a) for a in actions),), len(actions), False,
                      goal, objs, time.perf_counter() - search.t0)


class _NotSequential(Exception):
    """The parallel plan's canonical sequence does not replay (possible only with user axioms
    that read what the parallel steps assume no axiom reads, such as holding)."""


def _solve_steps(ctl: clingo.Control, search: _Search, t: int, conflicts: int | None, have_plan: bool = False):
    """One solve: ([(step, action)] of the last model or None, whether the search was complete).
    ``conflicts``: stop after that many conflicts (a budget of solver work, not of time, so that
    the result does not depend on the machine's load) and keep the best model so far.
    Out of time: ``PlanningError``, unless ``have_plan`` (a plan is known: keep it)."""
    best: list = []

    def on_model(model: clingo.Model):
        best[:] = [[(s.arguments[1].number, s.arguments[0]) for s in model.symbols(shown=True) if s.name == "occurs"]]

    ctl.configuration.solve.solve_limit = "umax,umax" if conflicts is None else f"{int(conflicts)},umax"
    with ctl.solve(on_model=on_model, async_=True) as handle:
        left = search.left(t)
        finished = handle.wait(left) if left is not None else handle.wait()
        if not finished:
            handle.cancel()
        result = handle.get()
    if not finished and not best and not have_plan:
        raise PlanningError(f"no plan within {search.limit:g} s (still searching at horizon {t})")
    complete = finished and bool(result.exhausted or result.unsatisfiable)
    return (best[0] if best else None), complete


def _sequence(facts: str, program: str, goal_rules: str, found, context) -> list[clingo.Symbol] | None:
    """The parallel plan ``found`` ([(step, action)]) as a sequence the exact prover's program
    accepts: the canonical order (steps in order, a step's actions in clingo's term order) when it
    is valid, else the first valid order of each step's actions the solver finds (riders: a grasp
    that lifts what another command of the step acts on comes after it); None when none is."""
    actions = [a for _, a in sorted(found, key=lambda x: (x[0], x[1]))]
    if _replays(facts, program, goal_rules, actions, context):
        return actions
    steps: dict[int, list[clingo.Symbol]] = {}
    for t, a in sorted(found, key=lambda x: (x[0], x[1])):
        steps.setdefault(t, []).append(a)
    choice, first = [], 1
    for k, (t, acts) in enumerate(sorted(steps.items())):
        slots = range(first, first + len(acts))
        choice += [f"slot({k},{p})." for p in slots] + [f"member({k},{a})." for a in acts]
        first += len(acts)
    choice.append("1 { occurs(A,P) : slot(S,P) } 1 :- member(S,A).\n:- slot(_,P), #count { A : occurs(A,P) } != 1.")
    return _replays(facts, program, goal_rules, [], context, "\n".join(choice), len(actions)) or None


def _replays(facts: str, program: str, goal_rules: str, actions: Sequence[clingo.Symbol], context,
             choice: str = "", n: int | None = None):
    """Whether ``actions``, one per step, are valid for the exact prover's program (the body,
    the axioms, feasibility) and reach the goal. With ``choice`` (rules choosing ``occurs/2`` for
    steps 1..``n``): the first valid sequence it allows, or None."""
    ctl = new_control()
    occurs = "".join(f"{clingo.Function('occurs', [a, clingo.Number(i)])}.\n" for i, a in enumerate(actions, 1))
    ctl.add("base", [], facts + "\n" + program + "\n#program base.\n" + occurs + choice
            + "\n:- occurs(A,_), not act(A).\n:- occurs(A,_), not feasible(A).\n")
    ctl.add("check", ["t"], goal_rules)
    ctl.ground([("base", []), ("state", [clingo.Number(0)])], context=context)
    n = len(actions) if n is None else n
    for t in range(1, n + 1):
        ctl.ground([(p, [clingo.Number(t)]) for p in ("step", "state", "plan")], context=context)
    ctl.ground([("check", [clingo.Number(n)])], context=context)
    ctl.assign_external(clingo.Function("query", [clingo.Number(n)]), True)
    if not choice:
        return bool(ctl.solve().satisfiable)
    seq: list = []

    def on_model(model: clingo.Model):
        occ = [s for s in model.symbols(atoms=True) if s.name == "occurs" and len(s.arguments) == 2]
        seq[:] = [s.arguments[0] for s in sorted(occ, key=lambda s: s.arguments[1].number)]

    ctl.solve(on_model=on_model)
    return seq or None
