"""``mirror deduce`` (final state with hidden facts and reasons), ``mirror plan`` (shortest plan
for a goal, optionally exported as PDDL) and ``mirror asp`` (print the generated ASP program)."""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from ..cli import warning_line
from ..errors import MirrorError, PlanningError, ReasoningError
from ..fileio import is_terminal, read_stdin, read_text
from ..observations import json_kind

__all__ = ["register", "cmd_deduce", "cmd_plan", "cmd_asp", "read_sequence", "read_init"]


def _add_domain_options(p, seed_default: bool = False) -> None:
    if seed_default:  # as Mind: the seed lexicon unless another is given
        from ..mind import DEFAULT_LEXICON
        p.add_argument("--lexicon", default=str(DEFAULT_LEXICON),
                       help="CCG lexicon (.ccg) whose action meanings are used (default: the seed lexicon "
                            "corpora/maniac/seed.ccg, as Mind)")
    else:
        p.add_argument("--lexicon", help="CCG lexicon (.ccg) whose action meanings are used")
    p.add_argument("--axioms", action="append", default=[], metavar="FILE",
                   help="more axioms: .lp files in ASP, others one formula per line ([name:] all x.(... -> ...))")
    p.add_argument("--no-thesis", action="store_true", help="leave out the thesis's axioms A1-A4")
    p.add_argument("--no-commonsense", action="store_true", help="leave out the added common-sense axioms")


def register(subparsers) -> None:
    p = subparsers.add_parser("deduce", help="deduce an episode's final state: observed and hidden facts with reasons",
                              description="Reads a triplet stream (one 'subject action patient' per line, JSONL or "
                                          "CSV; its actions' meanings from --lexicon) or parsed semantics (JSONL with 'semantics' or "
                                          "'parses', or one meaning per line) or a plan (one command per line, or the JSON "
                                          "file of mirror plan --json) and prints the state.")
    p.add_argument("sequence", help="the episode file ('-' for stdin)")
    _add_domain_options(p, seed_default=True)
    p.add_argument("--at", type=int, metavar="T", help="the state after T actions instead of the final one")
    p.add_argument("--init", metavar="FACTS_OR_SEQUENCE",
                   help="what holds before the episode: inline facts ('a & b'), a file of facts, or an "
                        "episode whose final state is used")
    p.add_argument("--json", action="store_true", help='{"observed": [...], "hidden": [{"fact", "because", "axiom"}], "final": [...]}')
    p.set_defaults(func=cmd_deduce)

    p = subparsers.add_parser("plan", help="plan the shortest command sequence reaching a goal",
                              description="Plans with the lexicon's action meanings, the axioms and the robot's "
                                          "two hands (grasp needs a free hand, a tool must be held).")
    _add_domain_options(p, seed_default=True)
    p.add_argument("--goal", required=True, help='a formula, e.g. "divided(cucumber) & on_top(cucumber,plate)"')
    p.add_argument("--init", metavar="FACTS_OR_SEQUENCE",
                   help="initial facts (inline 'a & b', or a file of facts), or an episode whose final state is used")
    p.add_argument("--objects", default="", help="comma-separated objects present (besides those of --init and --goal)")
    p.add_argument("--actions", default="", help="comma-separated action predicates to plan with (default: all, synonyms merged)")
    p.add_argument("--horizon", type=int, default=30, help="longest plan considered (default 30)")
    from .planner import DEFAULT_TIME_LIMIT, EXACT_OBJECTS
    p.add_argument("--time-limit", default=str(DEFAULT_TIME_LIMIT), metavar="S",
                   help=f"give up after S seconds, grounding included (default {DEFAULT_TIME_LIMIT:g}; inf: never); "
                        "after 2 s the horizons reached are reported on stderr")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--optimal", action="store_true",
                      help="the exact prover (proves the fewest commands; small scenes)")
    mode.add_argument("--fast", action="store_true",
                      help="the fast planner (kitchen-sized scenes; fewest commands found, not proven). "
                           f"Default: the prover up to {EXACT_OBJECTS} objects, else the fast planner")
    p.add_argument("--plans", type=int, default=1, metavar="N", help="the N least shortest plans")
    p.add_argument("--pddl", metavar="OUT_DIR", help="also write domain.pddl and problem.pddl there")
    p.add_argument("--executor", metavar="NAME",
                   help="plan only what this executor's body can do (baxter: every command's reach in its scene)")
    p.add_argument("--scene", metavar="FILE", help="with --executor: the scene it runs in (baxter default: the plan scene)")
    p.add_argument("--json", action="store_true",
                   help='a plan file for mirror execute: {"commands": [...], "source": "planned", "goal": ..., "steps": n, "optimal": true}')
    p.set_defaults(func=cmd_plan)

    p = subparsers.add_parser("asp", help="print the ASP program generated from a lexicon and axioms")
    _add_domain_options(p)
    p.add_argument("--planning", action="store_true", help="the planning program (body, schemas, planner layer)")
    p.set_defaults(func=cmd_asp)


# --------------------------------------------------------------------------- inputs

def _lexicon(path):
    if not path:
        return None
    from ..ccg import Lexicon
    return Lexicon.load(path)


def _domain(args, lexicon):
    from .domain import Domain
    base = Domain.from_lexicon(lexicon) if lexicon is not None else Domain()
    from dataclasses import replace
    base = replace(base, thesis=not args.no_thesis, commonsense=not args.no_commonsense)
    return base.with_axioms(*args.axioms) if args.axioms else base


def _text(path: str) -> tuple[str, str]:
    if path == "-":
        return read_stdin(), "<stdin>"
    return read_text(path), path


def read_sequence(text: str, source: str, lexicon):
    """Observed actions from a triplet stream, from parsed semantics or from a plan (robot
    commands, as ``mirror plan`` prints them or its ``--json`` file), sniffed."""
    from ..streams import load_json, triplets_from_text
    from .world import observation_from_semantics, observations_from_triplets
    lines = [(i, l.strip()) for i, l in enumerate(text.splitlines(), 1) if l.strip() and not l.strip().startswith("#")]
    if not lines:  # an empty stream is an episode with no actions, as for `trees` and `commands`
        return []
    first = lines[0][1]
    records = None
    if _COMMAND.match(first) or first == "{":   # command lines, or a plan file's JSON over lines
        return _plan_observations(text, source, lexicon)
    if first.startswith("{"):
        head = load_json(first, source, line=lines[0][0], full_text=text, error=ReasoningError)
        if isinstance(head, dict) and "commands" in head:   # mirror plan --json
            return _plan_observations(text, source, lexicon)
        if isinstance(head, dict) and ("semantics" in head or "parses" in head):
            records = []
            for lineno, line in lines:
                rec = load_json(line, source, line=lineno, full_text=text, error=ReasoningError)
                records.append((lineno, _record_semantics(rec, source, lineno)))
    elif "(" in first:
        records = [(lineno, line) for lineno, line in lines]
    if records is not None:
        out = []
        for lineno, sem in records:
            try:
                out.append(observation_from_semantics(sem))
            except MirrorError as exc:
                raise ReasoningError(exc.message, source=source, line=lineno) from None
        return out
    if lexicon is None:
        raise ReasoningError("a triplet stream needs --lexicon to give the actions their meanings", source=source)
    triplets = triplets_from_text(text, source=source)
    places = [f"{source}:{lineno}" for lineno, _ in lines]
    return observations_from_triplets(triplets, lexicon, places if len(places) == len(triplets) else None)


# a robot command: a capitalised name and its arguments (meanings' predicates are lower case)
_COMMAND = re.compile(r"[A-Z][A-Za-z0-9_]*\s*\(")


def _plan_observations(text: str, source: str, lexicon):
    """The observations of a person carrying out a plan: its commands as the triplets they are
    seen as (``macfg.commands.triplets_from_commands``), their meanings from the lexicon."""
    from ..macfg.commands import triplets_from_commands
    from ..streams import plan_from_text
    from .world import observations_from_triplets
    plan = plan_from_text(text, source)
    if lexicon is None:
        raise ReasoningError("a plan needs --lexicon to give its commands their meanings", source=source)
    try:
        triplets = triplets_from_commands(plan.commands)
    except MirrorError as exc:
        raise ReasoningError(exc.message, source=source) from None
    return observations_from_triplets(triplets, lexicon)


def _record_semantics(rec, source: str, lineno: int) -> str:
    """The meaning text of one parsed-semantics record: ``{"semantics": "..."}`` or the first
    parse of ``{"parses": [{"semantics": "..."}, ...]}`` (as ``mirror parse --json`` prints)."""
    def bad(what: str):
        return ReasoningError(what, source=source, line=lineno)
    if not isinstance(rec, dict):
        raise bad(f"record is a JSON {json_kind(rec)}, not an object with 'semantics' or 'parses'")
    if rec.get("semantics") is not None:
        sem = rec["semantics"]
        if not isinstance(sem, str):
            raise bad(f"'semantics' is a JSON {json_kind(sem)}, not a string")
        return sem
    if "parses" not in rec:
        raise bad("record has no 'semantics' (or 'parses') text")
    parses = rec["parses"]
    if not isinstance(parses, list):
        raise bad(f"'parses' is a JSON {json_kind(parses)}, not a list of parses")
    if not parses:
        raise bad("'parses' is empty: the sentence has no parse")
    first = parses[0]
    if not isinstance(first, dict):
        raise bad(f"'parses[0]' is a JSON {json_kind(first)}, not an object with 'semantics'")
    sem = first.get("semantics")
    if not isinstance(sem, str):
        what = "has no 'semantics'" if sem is None else f"has 'semantics' as a JSON {json_kind(sem)}, not a string"
        raise bad(f"'parses[0]' {what}")
    return sem


def read_init(spec: str | None, lexicon, domain) -> list[str]:
    """Initial primitive facts: inline facts, a facts file, or the final state of an episode."""
    from .compiler import term_text
    from .world import World
    if not spec:
        return []
    path = Path(spec)
    if spec == "-" or path.is_file():
        text, source = _text(spec)
        body = [l.split("#", 1)[0].strip() for l in text.splitlines()]
        body = [l for l in body if l]
        episode = any(l.startswith("{") or "->" in l or ("(" not in l and len(l.split()) in (3, 5)) for l in body)
        if episode:
            world = World(read_sequence(text, source, lexicon), domain)
            return sorted(world.primitive(world.steps))
        facts = []
        for lineno, line in enumerate(text.splitlines(), 1):
            line = line.split("#", 1)[0].strip().rstrip(".")
            if line:
                try:
                    facts += _facts(term_text(line))
                except MirrorError as exc:
                    raise ReasoningError(exc.message, source=source, line=lineno) from None
        return facts
    try:
        return _facts(term_text(spec))
    except ReasoningError as exc:
        raise ReasoningError(exc.message, source="--init") from None


def _check_names(objects: list[str], actions: list[str] | None) -> None:
    """``--objects`` and ``--actions`` are ASP names (the planner checks them too; here the error
    names the option)."""
    from .asp import check_name, check_object
    for o in objects:
        check_object(o, "in --objects")
    for a in actions or ():
        check_name(a, "action", "in --actions", numbers=False)


def _facts(term) -> list[str]:
    """The ground facts of a conjunction (``--init``), each checked by ``ground_atom``."""
    from ..logic import conjuncts
    from .compiler import ground_atom
    return [str(ground_atom(t)) for t in conjuncts(term)]


# --------------------------------------------------------------------------- commands

def cmd_deduce(args) -> int:
    from .world import World
    lexicon = _lexicon(args.lexicon)
    domain = _domain(args, lexicon)
    init = read_init(args.init, lexicon, domain)
    text, source = _text(args.sequence)
    world = World(read_sequence(text, source, lexicon), domain, init)
    state = world.state(args.at)
    if args.json:
        print(json.dumps(state.to_json()))
        return 0
    print(f"state after {state.time} of {world.steps} actions: {len(state.facts)} facts, "
          f"{len(state.observed)} observed, {len(state.hidden)} hidden")
    width = max((len(f.fact) for f in state.facts), default=0)
    for f in state.facts:
        if f.kind == "hidden":
            why = f"HIDDEN by {f.axiom} from {', '.join(f.because) or 'nothing'}"
            if f.causal:  # a causal axiom fired at that step; the fact has persisted since
                why += f" (fired at step {f.step})"
        elif f.kind == "observed":
            why = f"observed: step {f.step}, {world.observations[f.step - 1]}"
        else:
            why = "initial"
        print(f"  {f.fact.ljust(width)}  {why}")
    return 0


def _check_objects(args, lexicon, objects, init) -> None:
    """A goal over objects neither the lexicon knows nor --objects/--init declares is refused
    (one error naming them); a declared object the lexicon does not know is planned with, with
    a warning. A lexicon that names no objects at all is not checked against."""
    from .compiler import term_text
    from .diagnose import check_plan_objects
    for message in check_plan_objects(lexicon, term_text(args.goal), objects, init,
                                      source=f"the lexicon {args.lexicon}"):
        sys.stderr.write(warning_line(message))


def _check_goal_syntax(goal: str) -> None:
    """A --goal that is no formula is refused naming the option: ``--goal:1:17: ...`` with the
    caret (as ``mirror normalize`` names its ``<term>``), read as the planner reads goals."""
    from ..logic import parse
    parse(goal, source="--goal", scope="wide")


def cmd_plan(args) -> int:
    from .planner import check_time_limit, plan, plan_trees
    time_limit = check_time_limit(_seconds(args.time_limit, "--time-limit"))
    _check_goal_syntax(args.goal)
    lexicon = _lexicon(args.lexicon)
    domain = _domain(args, lexicon)
    init = read_init(args.init, lexicon, domain)
    objects = [o.strip() for o in args.objects.split(",") if o.strip()]
    actions = [a.strip() for a in args.actions.split(",") if a.strip()] or None
    _check_names(objects, actions)
    _check_objects(args, lexicon, objects, init)
    if args.plans < 1 or args.horizon < 0:
        raise ReasoningError("--plans must be at least 1 and --horizon at least 0")
    if args.pddl:
        from .pddl import write_pddl
        write_pddl(args.pddl, domain, args.goal, init=init, objects=objects, actions=actions)
    feasible = None
    if args.executor:
        from .reach import executor_feasibility
        feasible = executor_feasibility(args.executor, args.goal, init, objects,
                                        **({"scene": args.scene} if args.scene else {}))
    elif args.scene:
        raise ReasoningError("--scene needs --executor (the executor whose scene it is)")
    try:
        result = plan(domain, args.goal, init=init, objects=objects, horizon=args.horizon,
                      time_limit=time_limit, n_plans=args.plans, actions=actions, feasible=feasible,
                      optimal=True if args.optimal else (False if args.fast else None),
                      progress=_progress_after(2.0) if is_terminal(sys.stderr) else None)
    except PlanningError as exc:
        if args.json:
            print(json.dumps({"plan": None, "steps": None, "optimal": False, "reason": exc.message}))
        print(f"mirror: {exc.message}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result.to_json()))
        return 0
    print(f"goal: {result.goal}")
    kind = "shortest plan" if result.optimal else "plan (fewest commands found, not proven shortest)"
    print(f"{kind}: {result.steps} steps (objects: {', '.join(result.objects)}; {result.time_s:.2f} s)")
    for k, p in enumerate(result.plans):
        if len(result.plans) > 1:
            print(f"plan {k + 1}:")
        for i, c in enumerate(p.commands, 1):
            print(f"  {i}. {c}")
    trees = plan_trees(result.plan)
    if trees:
        print("as MACFG trees (what a person doing it would be seen doing):")
        for i, forest in enumerate(trees, 1):
            print(f"  {i}. {forest.to_penn()}")
    return 0


def _seconds(text: str, option: str) -> float:
    """A number of seconds from the command line (``inf`` allowed; range checked by the planner)."""
    try:
        return float(text)
    except ValueError:
        raise ReasoningError(f"{option} {text!r} is not a number of seconds") from None


def _progress_after(delay: float):
    """A progress callback writing to stderr, silent for the first ``delay`` seconds."""
    import time
    start = time.perf_counter()

    def report(line: str) -> None:
        if time.perf_counter() - start >= delay:
            print(f"mirror plan: {line}", file=sys.stderr, flush=True)
    return report


def cmd_asp(args) -> int:
    lexicon = _lexicon(args.lexicon)
    domain = _domain(args, lexicon)
    from .planner import planning_actions
    if args.planning:
        print(domain.planning_program(planning_actions(domain)))
    else:
        print(domain.axiom_program())
        if domain.actions:
            print("% ---- action schemas of the lexicon (used by the planner)")
            print("% " + "\n% ".join("".join(a.asp() for a in domain.actions).splitlines()))
    for s in domain.skipped:
        print(f"% skipped lexicon entry: {s}")
    return 0
