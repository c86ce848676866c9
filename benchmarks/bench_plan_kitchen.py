"""Benchmark of the planner on kitchen scenes (issue 22 §5): 33 tasks of 5-30 objects, goals of
1-8 facts (cutting, placing, containing, stacking, sandwiches where the causal A3 matters, tasks
whose shortest plan is sensible only with the kind check), the seed lexicon's actions and kinds,
every axiom on.

Per task: our plan's length and time (``plan(..., optimal=False)``, the fast planner: relevance,
parallel steps, fewest commands within a budget, canonical order), the optimum and where it comes
from, Fast Downward's times, the ratio, our peak memory, whether our plan is well-kinded and whether
it ran to success on the simulated Baxter (``Mind.execute``'s executor plugin, default scene:
the plan scene, objects laid out by the arms the plan uses them with). These plans are made
without the Baxter feasibility hook, so the Baxter column shows what the body makes of plans
made for the action model alone. Tasks of at most ``--hook`` objects (default 10) are planned a
second time with the hook (``mirror plan --executor baxter``: every ground action's reach asked
of the executor while grounding): ``hook s`` is that planning time, hook built (torch and the
robot model loaded) and consulted, and ``hook-bx`` whether that plan ran on the simulated Baxter.

The optimum, with the axioms on. Fast Downward's A* + LM-cut refuses derived predicates (the
static axioms A1, A2, A4, on_top -> connected and the constraints are derived predicates in the
export), so it is no oracle here. The optimum is taken from the exact planners that handle the
axioms, whichever finishes within ``--limit``: ``asp`` = our sequential prover
(``plan(..., optimal=True)``: one action per step, the first horizon with a plan), ``fd`` = Fast
Downward's blind A* on the derived-predicate export (exact, but it scales only to a few objects).
Both are run (blind A* up to 12 objects, the prover up to 20: beyond, neither finished in 10 s in
a first run); where both finish they must agree (checked, reported as ``DISAGREE`` otherwise).
Fast Downward's A* + LM-cut runs on the export *without* axioms as the time reference
(``FD-lmcut``: its plan length is an optimum of a different problem, shown in brackets).

Each planner runs in a fresh process; times are the planners' own (ours: ``plan()``, grounding
included; FD: its "Planner time"), without interpreter start-up; MiB = peak RSS of our planning
process. The machine's load (``uptime``) is printed with the table: timings on a shared machine
are noisy.

    .venv/bin/python benchmarks/bench_plan_kitchen.py [--quick] [--limit 10] [--only NAME ...]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.bench_axioms import fast_downward

SEED = ROOT / "corpora" / "maniac" / "seed.ccg"

# Filler objects of a counter (seed-lexicon objects, so their kinds are known), in the order
# they are added to a task's scene until it has its number of objects.
POOL = ("knife", "bowl", "plate", "cleaver", "pot", "tray", "spoon", "cup", "apple", "lemon", "mug",
        "jar", "fork", "egg", "onion", "carrot", "lettuce", "corn", "box", "pan", "glass", "pepper",
        "salmon", "banana", "butter", "whisk", "spatula", "tongs", "sugar", "salt", "pitcher", "yogurt",
        "steak", "turkey", "bread", "meat", "tomato", "cucumber", "lid", "milk")


@dataclass(frozen=True)
class Task:
    name: str
    objects: int
    goal: str
    init: tuple[str, ...] = ()
    note: str = ""

    def scene(self) -> list[str]:
        """The task's objects: those its goal and initial facts name, then filler from POOL."""
        import re
        named = []
        for text in (self.goal, *self.init):
            for name in re.findall(r"[a-z][a-z_]*(?=[,)])", text):
                if name not in named:
                    named.append(name)
        out = list(named)
        for o in POOL:
            if len(out) >= self.objects:
                break
            if o not in out:
                out.append(o)
        if len(out) < self.objects:
            raise SystemExit(f"task {self.name}: the pool has too few objects")
        return out[:max(self.objects, len(named))]


TASKS = (
    # cutting
    Task("cut-1", 5, "divided(tomato)"),
    Task("cut-2", 10, "divided(tomato) & divided(cucumber)"),
    Task("cut-3", 20, "divided(tomato) & divided(cucumber) & divided(bread)"),
    Task("cut-4", 30, "divided(onion) & divided(carrot) & divided(lettuce) & divided(meat)"),
    # placing
    Task("place-1", 5, "on_top(tomato,plate)"),
    Task("place-2", 10, "on_top(apple,plate) & on_top(lemon,tray)"),
    Task("place-3", 20, "on_top(cup,tray) & on_top(mug,tray) & on_top(bowl,plate)"),
    Task("place-4", 30, "on_top(apple,plate) & on_top(egg,plate) & on_top(onion,tray) & on_top(cup,tray)"),
    # containing
    Task("contain-1", 5, "contained(bowl,egg)"),
    Task("contain-2", 10, "contained(bowl,egg) & contained(pot,onion)"),
    Task("contain-3", 20, "contained(bowl,apple) & contained(bowl,lemon) & contained(pot,carrot)"),
    Task("contain-4", 30, "contained(jar,sugar) & contained(cup,milk) & contained(bowl,yogurt) & contained(pot,corn)"),
    # stacking
    Task("stack-2", 8, "on_top(cup,plate) & on_top(plate,tray)"),
    Task("stack-3", 15, "on_top(lid,bowl) & on_top(bowl,plate) & on_top(plate,tray)"),
    Task("stack-4", 25, "on_top(lid,pot) & on_top(pot,tray) & on_top(mug,plate) & on_top(plate,box)"),
    Task("unstack", 20, "on_top(plate,box) & on_top(cup,tray)", ("on_top(cup,plate)", "on_top(plate,tray)"),
         "the cup must come off the plate first"),
    Task("uncover", 10, "-on_top(lid,pot) & contained(pot,egg)", ("on_top(lid,pot)",), "a negative goal"),
    # cut and place / contain
    Task("serve", 20, "divided(cucumber) & on_top(cucumber,plate)"),
    Task("salad", 12, "divided(lettuce) & divided(tomato) & contained(bowl,lettuce) & contained(bowl,tomato)"),
    Task("soup", 30, "divided(onion) & divided(carrot) & contained(pot,onion) & contained(pot,carrot) & on_top(lid,pot)"),
    Task("breakfast", 25, "contained(bowl,yogurt) & contained(bowl,banana) & divided(banana) & on_top(bowl,tray) & on_top(cup,tray)"),
    # sandwiches: the causal A3 (cutting a container divides what it holds at that moment)
    Task("sandwich-cut", 6, "divided(bread) & divided(meat) & divided(lettuce)",
         ("contained(bread,meat)", "contained(bread,lettuce)"), "one cut divides the fillings"),
    Task("sandwich-build", 10, "contained(bread,meat) & divided(bread) & divided(meat)", (),
         "fill, then cut: A3 divides the meat"),
    Task("sandwich-late", 10, "contained(bread,butter) & divided(butter)", ("divided(bread)",),
         "hiding in a cut bread divides nothing"),
    Task("sandwich-plate", 20, "divided(bread) & divided(turkey) & divided(lettuce) & on_top(bread,plate)",
         ("contained(bread,turkey)", "contained(bread,lettuce)")),
    Task("sandwich-two", 30, "divided(meat) & divided(lettuce) & divided(tomato) & on_top(bread,plate) & contained(bowl,tomato)",
         ("contained(bread,meat)", "contained(bread,lettuce)")),
    # the kind check: without it, the shortest plan cuts with the bowl or the plate
    Task("kind-cut-hide", 6, "divided(tomato) & contained(bowl,egg)", (), "no cutting with the bowl"),
    Task("kind-cut-place", 10, "divided(bread) & on_top(plate,tray)", (), "no cutting with the plate"),
    Task("kind-three", 20, "divided(apple) & divided(lemon) & contained(pot,corn)"),
    Task("kind-steak", 30, "divided(steak) & on_top(steak,plate) & contained(cup,milk)"),
    # larger goals
    Task("mixed-5", 15, "divided(tomato) & divided(onion) & on_top(tomato,plate) & contained(bowl,onion) & on_top(cup,tray)"),
    Task("mixed-6", 20, "divided(tomato) & divided(cucumber) & on_top(cucumber,plate) & contained(bowl,tomato) & on_top(mug,tray) & contained(pot,egg)"),
    Task("mixed-8", 30, "divided(tomato) & divided(cucumber) & divided(onion) & on_top(tomato,plate) & on_top(cucumber,plate) & contained(bowl,onion) & on_top(cup,tray) & contained(pot,egg)"),
)
BLIND_OBJECTS = 12    # Fast Downward's blind A* (with axioms) is run up to this many objects
PROVER_OBJECTS = 20   # our sequential prover is run up to this many objects
QUICK = ("cut-1", "place-2", "sandwich-build", "kind-cut-hide", "serve", "mixed-6", "soup")

WORKER = """
import json, resource, sys, time
sys.path.insert(0, {root!r})
from benchmarks.bench_plan_kitchen import domain
from reasoner.axioms import plan
from reasoner.errors import MirrorError
d = domain()
out = {{}}
try:
    feasible = None
    if {hook}:
        from reasoner.axioms.reach import executor_feasibility
        t_hook = time.perf_counter()
        feasible = executor_feasibility("baxter", {goal!r}, {init!r}, {objects!r})
    r = plan(d, {goal!r}, init={init!r}, objects={objects!r}, time_limit={limit}, optimal={optimal},
             feasible=feasible)
    if {hook}:
        out["hook_time"] = time.perf_counter() - t_hook
    out.update(steps=r.steps, time=r.time_s, plan=[str(c) for c in r.plan.commands], actions=list(r.actions[0]),
               optimal=r.optimal, grounded=len(r.objects))
except MirrorError as exc:
    out.update(steps=None, error=exc.message)
out["rss"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
if {execute} and out.get("plan") is not None:
    from reasoner import Mind
    from reasoner.observations import Plan
    try:
        p = Plan(commands=tuple(r.plan.commands), source="planned", goal={goal!r})
        report = Mind().execute(p)
        out["baxter"] = bool(report.success)
        fails = [c for c in report.commands if not c.success]
        out["baxter_why"] = (str(fails[0].command) + ": " + (fails[0].reason or "")) if fails else ""
    except Exception as exc:  # reported in the table as a failure, whatever it is
        out["baxter"] = False
        out["baxter_why"] = type(exc).__name__ + ": " + str(exc)
print(json.dumps(out))
"""


def domain():
    """The seed lexicon's actions (and kinds, where the lexicon has them), every axiom on."""
    from reasoner.axioms import Domain
    from reasoner.ccg import Lexicon
    return Domain.from_lexicon(Lexicon.load(SEED))


def well_kinded(d, actions: list[str]) -> bool | None:
    """Whether every command of a plan is well-kinded (None: the domain has no kinds)."""
    kinds = getattr(d, "kinds", None)
    if kinds is None or not hasattr(kinds, "well_kinded"):
        return None
    import clingo
    for a in actions:
        sym = clingo.parse_term(a)
        if sym.name in ("grasp", "ungrasp"):
            continue
        if not kinds.well_kinded(sym.name, [str(x) for x in sym.arguments]):
            return False
    return True


def ours(task: Task, limit: float, optimal: bool, execute: bool, hook: bool = False) -> dict:
    code = WORKER.format(root=str(ROOT), goal=task.goal, init=list(task.init), objects=task.scene(),
                         limit=limit, optimal=optimal, execute=execute, hook=hook)
    try:
        proc = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=limit + 120)
    except subprocess.TimeoutExpired:
        return {"steps": None, "error": "timeout"}
    lines = [l for l in proc.stdout.splitlines() if l.startswith("{")]
    if not lines:
        return {"steps": None, "error": (proc.stderr.strip().splitlines() or ["crashed"])[-1]}
    return json.loads(lines[-1])


def fd_runs(task: Task, limit: float) -> tuple[tuple, tuple]:
    """(FD blind A* on the axiom export, FD LM-cut on the axiom-free export): (time, steps, note)
    each. Blind A* runs up to BLIND_OBJECTS objects only (at 20 it did not finish in 10 s)."""
    from dataclasses import replace

    from reasoner.axioms.pddl import write_pddl
    from reasoner.errors import MirrorError
    d = domain()
    out = []
    for flavour, search, dom in (("adl", "astar(blind())", d),
                                 ("strips", "astar(lmcut())", replace(d, thesis=False, commonsense=False))):
        if flavour == "adl" and task.objects > BLIND_OBJECTS:
            out.append((None, None, "skip"))
            continue
        with tempfile.TemporaryDirectory() as tmp:
            try:
                write_pddl(tmp, dom, task.goal, init=list(task.init), objects=task.scene(), flavour=flavour)
            except MirrorError:
                out.append((None, None, "n/a"))
                continue
            t, _, steps = fast_downward(tmp, search, limit)
            out.append((t, steps, "" if t is not None else f">{limit:g}"))
    return out[0], out[1]


def fmt_t(t, fallback="-") -> str:
    return fallback if t is None else f"{t:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)}")
    ap.add_argument("--limit", type=float, default=10.0, help="seconds for each exact planner and FD run (default 10)")
    ap.add_argument("--budget", type=float, default=30.0, help="our planner's time limit (default 30)")
    ap.add_argument("--only", nargs="*", help="task names")
    ap.add_argument("--no-fd", action="store_true", help="skip Fast Downward")
    ap.add_argument("--no-prover", action="store_true", help="skip the exact ASP prover")
    ap.add_argument("--hook", type=int, default=10, metavar="N",
                    help="also plan tasks of at most N objects with the Baxter feasibility hook (default 10; 0: none)")
    args = ap.parse_args()
    tasks = [t for t in TASKS if (not args.quick or t.name in QUICK) and (not args.only or t.name in args.only)]
    print(f"== kitchen planning, axioms on, {len(tasks)} tasks; load {os.getloadavg()[0]:.2f} "
          f"{os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f} on {os.cpu_count()} cores")
    print("   len: our plan; opt: the optimum (asp = sequential prover, fd = FD blind A* with axioms, '-': neither "
          f"finished in {args.limit:g} s); FD-blind/FD-lmcut: Fast Downward (LM-cut without axioms, its length in [])")
    head = (f"{'task':<15} {'objs':>4} {'gnd':>3} {'facts':>5} {'len':>3} {'opt':>7} {'ours s':>7} {'MiB':>5} | "
            f"{'prover s':>8} {'FD-blind s':>10} {'FD-lmcut s':>10} {'lmcut/ours':>10} | {'kinds':>5} {'baxter':>6} | "
            f"{'hook s':>6} {'hook-bx':>7}")
    print(head)
    d = domain()
    totals = {"n": 0, "opt_known": 0, "opt_match": 0, "baxter": 0, "kinded": 0, "le2": 0, "le10": 0,
              "hooked": 0, "hook_ok": 0}
    failures = []
    for task in tasks:
        r = ours(task, args.budget, False, True)
        hooked = ours(task, args.budget, False, True, hook=True) if task.objects <= args.hook else None
        run_prover = not args.no_prover and task.objects <= PROVER_OBJECTS
        prover = ours(task, args.limit, True, False) if run_prover else {"steps": None, "time": None}
        (fb_t, fb_s, fb_note), (fl_t, fl_s, fl_note) = fd_runs(task, args.limit) if not args.no_fd else ((None, None, "skip"),) * 2
        optimum, source = None, "-"
        if prover.get("steps") is not None:
            optimum, source = prover["steps"], "asp"
        if fb_s is not None:
            if optimum is not None and optimum != fb_s:
                source = f"DISAGREE {optimum}/{fb_s}"
            else:
                optimum, source = fb_s, ("asp+fd" if optimum is not None else "fd")
        steps = r.get("steps")
        kinded = well_kinded(d, r.get("actions", [])) if steps is not None else None
        ratio = f"{fl_t / r['time']:.2f}" if fl_t is not None and steps is not None and r["time"] > 0 else "n/a"
        facts = task.goal.count("&") + 1
        opt_text = "-" if optimum is None else f"{optimum} {source}"
        print(f"{task.name:<15} {task.objects:>4} {r.get('grounded', '-'):>3} {facts:>5} {steps if steps is not None else 'ERR':>3} "
              f"{opt_text:>7} {fmt_t(r.get('time')):>7} {r.get('rss', 0):5.0f} | "
              f"{fmt_t(prover.get('time'), ('>' + format(args.limit, 'g')) if run_prover else 'skip'):>8} {fmt_t(fb_t, fb_note):>10} "
              f"{fmt_t(fl_t, fl_note) + ('' if fl_s is None else f' [{fl_s}]'):>10} {ratio:>10} | "
              f"{'-' if kinded is None else ('yes' if kinded else 'NO'):>5} "
              f"{'-' if 'baxter' not in r else ('ok' if r['baxter'] else 'FAIL'):>6} | "
              f"{'skip' if hooked is None else fmt_t(hooked.get('hook_time'), 'ERR'):>6} "
              f"{'-' if hooked is None or 'baxter' not in hooked else ('ok' if hooked['baxter'] else 'FAIL'):>7}",
              flush=True)
        if hooked is not None:
            totals["hooked"] += 1
            totals["hook_ok"] += bool(hooked.get("baxter"))
            if not hooked.get("baxter"):
                failures.append(f"{task.name}: with the hook: {hooked.get('error') or hooked.get('baxter_why')}")
        if steps is None:
            failures.append(f"{task.name}: {r.get('error')}")
            continue
        totals["n"] += 1
        totals["opt_known"] += optimum is not None
        totals["opt_match"] += optimum is not None and steps == optimum
        totals["baxter"] += bool(r.get("baxter"))
        totals["kinded"] += bool(kinded)
        if task.objects <= 20:
            totals["le2"] += r["time"] <= 2.0
        else:
            totals["le10"] += r["time"] <= 10.0
        if r.get("baxter") is False:
            failures.append(f"{task.name}: baxter: {r.get('baxter_why')}")
    small = sum(1 for t in tasks if t.objects <= 20)
    print(f"-- {totals['n']}/{len(tasks)} planned; optimum known for {totals['opt_known']}, ours equal to it on "
          f"{totals['opt_match']}; <=20 objects within 2 s: {totals['le2']}/{small}; >20 objects within 10 s: "
          f"{totals['le10']}/{len(tasks) - small}; well-kinded: {totals['kinded']}; ran on the simulated Baxter: "
          f"{totals['baxter']}/{totals['n']}; planned with the hook and ran: {totals['hook_ok']}/{totals['hooked']}; "
          f"load {os.getloadavg()[0]:.2f}")
    for f in failures:
        print(f"   {f}")


if __name__ == "__main__":
    main()
