"""Benchmark of reasoner.axioms.

1. Planning against classical planners on the same problems (exported PDDL), growing in objects
   (2 -> 12) and plan length (2 -> 16): ours (clingo, incremental) vs Fast Downward (A* + LM-cut
   on the axiom-free STRIPS export; A* blind on the derived-predicate export, LM-cut has no
   axioms) and pyperplan (breadth-first search, STRIPS only). Each planner runs in a fresh
   process; times are the planners' own planning times (see the table header), peak memory is
   that process's maximum resident set size. Problems: the world facts a random valid command
   sequence of the given length produces (so the optimal plan is at most that long).
2. Deduction on generated episodes of 10 -> 10,000 actions over 10 -> 1,000 objects: time,
   time per action, grounding size (atoms, rules) and peak RSS, against a naive Python
   baseline that forward-chains the same axioms from scratch after every action.

    .venv/bin/python benchmarks/bench_axioms.py [--quick] [--limit 60] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import random
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from reasoner.axioms import Domain, World, compile_action  # noqa: E402
from reasoner.axioms.pddl import write_pddl  # noqa: E402
from reasoner.axioms.world import Observed  # noqa: E402
from reasoner.axioms.compiler import Atom  # noqa: E402
from reasoner.errors import InconsistencyError  # noqa: E402

MEANINGS = {  # SPEC Table 6.1, base forms (as in corpora/maniac/seed.ccg)
    "cut": r"\y.\x.(cut(x,y) -> divided(y))",
    "put_on_top": r"\y.\x.(put_on_top(x,y) -> on_top(x,y) & moved(x))",
    "take_down": r"\y.\x.(take_down(x,y) -> -connected(x,y) & moved(x))",
    "hide": r"\y.\x.(hide(x,y) -> contained(x,y) & moved(x))",
    "push": r"\y.\x.(push(x,y) -> moved(y))",
    "uncover": r"\y.\x.(uncover(x,y) -> appear(y) & moved(x))",
    "stir": r"\y.\x.stir(x,y)",
}
DOMAIN = Domain(actions=tuple(compile_action(m, w) for w, m in MEANINGS.items()))
BARE = Domain(actions=DOMAIN.actions, thesis=False, commonsense=False)
NAMES = ("apple", "ball", "bowl", "box", "bread", "cup", "knife", "lid", "meat", "plate", "pot", "spoon")


# ------------------------------------------------------------------------------- subprocesses

def run_measured(cmd: list[str], limit: float, cwd: str | None = None) -> tuple[float | None, float, str]:
    """Run ``cmd`` in a wrapper that reports its children's peak RSS; (wall s or None, MiB, stdout)."""
    wrapper = ("import resource, subprocess, sys, time\n"
               "t = time.perf_counter(); p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
               "w = time.perf_counter() - t\n"
               "print(p.stdout); print('@@', p.returncode, w, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n")
    try:
        proc = subprocess.run([sys.executable, "-c", wrapper, *cmd], capture_output=True, text=True,
                              timeout=limit, cwd=cwd)
    except subprocess.TimeoutExpired:
        return None, float("nan"), ""
    tail = [l for l in proc.stdout.splitlines() if l.startswith("@@")]
    if not tail:
        return None, float("nan"), proc.stdout + proc.stderr
    _, code, wall, rss = tail[-1].split()
    if int(code) != 0:
        return None, int(rss) / 1024, proc.stdout
    return float(wall), int(rss) / 1024, proc.stdout


OURS = """
import json, sys
sys.path.insert(0, {root!r})
from benchmarks.bench_axioms import DOMAIN, BARE
from reasoner.axioms import plan
r = plan(BARE if {bare} else DOMAIN, {goal!r}, objects={objects!r}, time_limit={limit})
print(json.dumps({{"steps": r.steps, "solve_s": r.time_s}}))
"""


def ours(goal, objects, bare, limit):
    code = OURS.format(root=str(ROOT), goal=goal, objects=list(objects), bare=bare, limit=limit)
    wall, rss, out = run_measured([sys.executable, "-c", code], limit + 30)
    if wall is None:
        return None, rss, None
    data = json.loads([l for l in out.splitlines() if l.startswith("{")][-1])
    return data["solve_s"], rss, data["steps"]


def fast_downward(folder, search, limit):
    try:
        import up_fast_downward
    except ImportError:
        return None, float("nan"), None
    fd = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
    plan_file = Path(folder) / "fd.plan"
    if plan_file.exists():
        plan_file.unlink()
    wall, rss, out = run_measured([sys.executable, str(fd), "--overall-time-limit", f"{int(limit)}s",
                                   "--plan-file", str(plan_file), "domain.pddl", "problem.pddl",
                                   "--search", search], limit + 30, cwd=folder)
    if wall is None or not plan_file.exists():
        return None, rss, None
    # FD's own "Planner time": translation + search, without the driver's start-up
    times = [float(l.split()[-1].rstrip("s")) for l in out.splitlines() if "Planner time:" in l]
    return (times[-1] if times else wall), rss, sum(1 for l in plan_file.read_text().splitlines() if l.startswith("("))


PYPERPLAN = """
import logging, sys, time
logging.disable(logging.INFO)
from pyperplan.planner import search_plan
from pyperplan.search import breadth_first_search
t = time.perf_counter()
sol = search_plan("domain.pddl", "problem.pddl", breadth_first_search, None)
print("STEPS", len(sol) if sol is not None else -1, time.perf_counter() - t)
"""


def pyperplan(folder, limit):
    wall, rss, out = run_measured([sys.executable, "-c", PYPERPLAN], limit, cwd=folder)
    if wall is None:
        return None, rss, None
    _, steps, took = [l for l in out.splitlines() if l.startswith("STEPS")][-1].split()
    return float(took), rss, int(steps)


# ------------------------------------------------------------------------------- problems

def random_problem(rng: random.Random, n_objects: int, length: int, domain: Domain):
    """Objects and a goal: the world facts a random valid command sequence of ``length`` makes."""
    objects = list(NAMES[:n_objects])
    names = ["cut", "put_on_top", "hide"] if domain is DOMAIN else ["cut", "put_on_top", "hide", "push"]
    for _ in range(200):
        held: dict[str, str] = {}
        seq: list[Observed] = []
        while len(seq) < length:
            free = [h for h in ("left_hand", "right_hand") if h not in held]
            if free and (not held or rng.random() < 0.35):
                o = rng.choice([o for o in objects if o not in held.values()])
                h = free[0]
                held[h] = o
                seq.append(Observed(Atom("grasp", (h, o)), (Atom("holding", (h, o)),)))
                continue
            tool = rng.choice(sorted(held.values()))
            other = rng.choice([o for o in objects if o != tool])
            schema = domain.action(rng.choice(names))
            sub = dict(zip(schema.params, (tool, other)))
            inst = lambda a: Atom(a.pred, tuple(sub.get(x, x) for x in a.args))
            seq.append(Observed(Atom(schema.name, (tool, other)), tuple(map(inst, schema.adds)), tuple(map(inst, schema.dels))))
        try:
            world = World(seq, domain)
        except InconsistencyError:
            continue
        facts = sorted(f for f in world.primitive(length) if not f.startswith(("holding", "moved")))
        if facts:
            return objects, " & ".join(facts)
    raise RuntimeError("no consistent random problem")


def bench_planning(args) -> None:
    grid = [(2, 2), (3, 4), (4, 6), (6, 8), (8, 10), (10, 12), (12, 16)]
    if args.quick:
        grid = grid[:4]
    rng = random.Random(args.seed)
    print("== planning: shortest plans, same problem for every planner. Times are each planner's own\n"
          "   planning time (ours: plan() = grounding + solving; FD: 'Planner time' = translate + search;\n"
          "   pyperplan: search_plan = parse + ground + search), without interpreter start-up; MiB = peak RSS")
    for track, domain in (("strips (no axioms)", BARE), ("with axioms (derived predicates)", DOMAIN)):
        print(f"-- {track}")
        head = f"{'objs':>4} {'len':>3} {'ours s':>8} {'MiB':>5} | {'FD s':>8} {'MiB':>5} {'FD/ours':>7}"
        if domain is BARE:
            head += f" | {'pyperplan s':>11} {'MiB':>5} {'pp/ours':>7}"
        print(head + "   steps (ours/FD" + ("/pp)" if domain is BARE else ")"))
        for n, length in grid:
            objects, goal = random_problem(rng, n, length, domain)
            with tempfile.TemporaryDirectory() as tmp:
                flavour = "strips" if domain is BARE else "adl"
                write_pddl(tmp, domain, goal, objects=objects, flavour=flavour)
                o_t, o_m, o_s = ours(goal, objects, domain is BARE, args.limit)
                f_t, f_m, f_s = fast_downward(tmp, "astar(lmcut())" if domain is BARE else "astar(blind())", args.limit)
                row = f"{n:>4} {length:>3} {fmt(o_t):>8} {o_m:5.0f} | {fmt(f_t):>8} {f_m:5.0f} {ratio(f_t, o_t):>7}"
                steps = [o_s, f_s]
                if domain is BARE:
                    p_t, p_m, p_s = pyperplan(tmp, args.limit)
                    row += f" | {fmt(p_t):>11} {p_m:5.0f} {ratio(p_t, o_t):>7}"
                    steps.append(p_s)
                print(row + "   " + "/".join("-" if s is None else str(s) for s in steps), flush=True)


def fmt(t) -> str:
    return f">{LIMIT:g}" if t is None else f"{t:.2f}"


def ratio(peer, me) -> str:
    if peer is None or me is None:
        return "n/a"
    return f"{peer / me:.2f}"


# ------------------------------------------------------------------------------- deduction

def scene(g: list[str]) -> list[str]:
    """One group's cyclic script: every axiom fires, nothing becomes inconsistent."""
    c, lid, a, b, plate, cup, knife, hand, tray, spoon = g
    return [f"hide({b},{a}) -> contained({b},{a}) & moved({b})",
            f"hide({c},{b}) -> contained({c},{b}) & moved({c})",
            f"put_on_top({c},{plate}) -> on_top({c},{plate}) & moved({c})",
            f"put_on_top({lid},{c}) -> on_top({lid},{c}) & moved({lid})",
            f"take_down({lid},{c}) -> -connected({lid},{c}) & moved({lid})",
            f"cut({knife},{c}) -> divided({c})",
            f"push({hand},{c}) -> moved({c})",
            f"put_on_top({cup},{tray}) -> on_top({cup},{tray}) & moved({cup})",
            f"take_down({cup},{tray}) -> -connected({cup},{tray}) & moved({cup})",
            f"stir({spoon},{tray})"]


def episode(n_actions: int, n_objects: int) -> list[str]:
    groups = [[f"obj{g * 10 + i}" for i in range(10)] for g in range(max(1, n_objects // 10))]
    scripts = [scene(g) for g in groups]
    return [scripts[i % len(groups)][(i // len(groups)) % 10] for i in range(n_actions)]


def naive(meanings: list[str]) -> int:
    """Baseline: Python forward chaining of A1, A2, A4 and on_top->connected from scratch after
    every action, with the causal laws (A3 and the two ramifications) applied at their step."""
    from reasoner.axioms.world import observation_from_semantics
    prim: set[tuple] = set()
    facts: set[tuple] = set()
    for m in meanings:
        obs = observation_from_semantics(m)
        for d in obs.dels:
            prim.discard((d.pred, *d.args))
            if d.pred == "connected":
                prim.discard(("on_top", *d.args))
        adds = {(a.pred, *a.args) for a in obs.adds}
        movers = {a[1] for a in adds if a[0] == "moved"}
        adds |= {("moved", f[2]) for f in facts if f[0] == "contained" and f[1] in movers}
        cut = {a[1] for a in adds if a[0] == "divided"}       # A3 (causal): what a cut thing held
        adds |= {("divided", f[2]) for f in facts if f[0] == "contained" and f[1] in cut}
        prim |= adds
        facts = set(prim)
        while True:
            cont = [f[1:] for f in facts if f[0] == "contained"]
            on = [f[1:] for f in facts if f[0] == "on_top"]
            new = {("connected", x, y) for x, y in on}
            for y, x in cont:
                new |= {("on_top", z, x) for z, y2 in on if y2 == y}
                new |= {("contained", z, x) for z, y2 in cont if y2 == y}
                new |= {("on_top", x, z) for y2, z in on if y2 == y}
            if new <= facts:
                break
            facts |= new
    return len(facts)


def bench_deduction(args) -> None:
    sizes = [10, 100, 1000, 10000] if not args.quick else [10, 100, 1000]
    print("== deduction: generated episodes (scenes of 10 objects interleaved; independent parts of the world\n"
          "   share a chunk's time steps, at most 100 per chunk; RSS is the process's peak so far)")
    print(f"{'actions':>7} {'objects':>7} {'ours s':>8} {'ms/action':>9} {'atoms':>10} {'rules':>10} "
          f"{'RSS MiB':>7} | {'naive s':>8} {'naive/ours':>10}  final facts")
    for n_obj in (10, 100, 1000):
        for n in sizes:
            meanings = episode(n, n_obj)
            t0 = time.perf_counter()
            world = World.from_semantics(meanings)
            final = world.final
            ours_t = time.perf_counter() - t0
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            if n * n_obj <= 200_000:
                t0 = time.perf_counter()
                size = naive(meanings)
                naive_t = time.perf_counter() - t0
                assert size == len(final.facts), (size, len(final.facts))
                base = f"{naive_t:8.2f} {naive_t / ours_t:10.2f}"
            else:
                base = f"{'skipped':>8} {'n/a':>10}"
            print(f"{n:>7} {n_obj:>7} {ours_t:8.2f} {1000 * ours_t / n:9.3f} {world.ground_atoms:>10} "
                  f"{world.ground_rules:>10} {rss:7.0f} | {base}  {len(final.facts)}", flush=True)


LIMIT = 60.0


def main() -> None:
    global LIMIT
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smaller grids")
    ap.add_argument("--limit", type=float, default=60.0, help="seconds per planner run")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", choices=("planning", "deduction"))
    args = ap.parse_args()
    LIMIT = args.limit
    if args.only != "deduction":
        bench_planning(args)
    if args.only != "planning":
        bench_deduction(args)


if __name__ == "__main__":
    main()
