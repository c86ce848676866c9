"""Start-up benchmark: how long each reasoner-only ``mirror`` command takes from the shell, against
the goal of 0.5 s (issue 25), and that none of them imports a plugin (torch, OpenCV, numpy,
scikit-learn) or anything under ``perception_plugins``/``executors`` beyond the executor it runs.

    .venv/bin/python benchmarks/bench_startup.py [--repeat 3] [--quick]

Per command (each a fresh ``python -m reasoner.cli`` process, best of ``--repeat``):
``ready`` is interpreter start + imports + parser built + arguments parsed (what the goal is
about; wall clock), ``ready cpu`` the CPU time the process spent until then, ``total`` the whole command including its work (parsing, ASP solving), ``cpu`` the
child's user+system time of the whole command (the steadier figure on a shared machine), peak
RSS, and the heavy modules it imported (must be none). The peer is the bare interpreter
(``python -c pass``), the floor any Python command pays; ``ratio`` is ready / goal.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 0.5
SEED = "corpora/maniac/seed.ccg"

# The reasoner-only commands of issue 25, as argv after ``mirror`` (paths relative to ROOT).
COMMANDS = {
    "parse": ["parse", "--lexicon", SEED, "knife cut cucumber"],
    "normalize": ["normalize", "(\\x.\\y.cut(x,y))(knife, cucumber)"],
    "trees": ["trees", "corpora/sequences/eggplant.txt", "--format", "penn"],
    "deduce": ["deduce", "--lexicon", SEED, "corpora/sequences/bread.txt"],
    "plan": ["plan", "--lexicon", SEED, "--objects", "knife,cucumber,plate", "--goal", "divided(cucumber)"],
    "execute log": ["execute", "log", "--commands", "Grasp_PoS(LeftHand, Knife); Cut(Knife, Cucumber)"],
    "plugins": ["plugins"],
    "repl start": ["repl", "--lexicon", SEED],
}

# Top-level packages and project packages a reasoner-only command must not import.
HEAVY = ("torch", "cv2", "numpy", "sklearn", "scipy", "matplotlib", "mediapipe", "pytorch_kinematics")
PLUGIN_PACKAGES = ("perception_plugins", "executors.baxter")

# Run inside the child: the command as ``mirror`` runs it, then report the times and modules.
_CHILD = r"""
import json, os, sys, time
t0 = time.perf_counter()
argv = json.loads(sys.argv[1])
from reasoner import cli
parser = cli.build_parser(cli.command_of(argv))
args = parser.parse_args(argv)
ready = time.perf_counter() - t0
ready_cpu = time.process_time()  # CPU since the process started: interpreter start included
out = sys.stdout
sys.stdout = open(os.devnull, "w")
try:
    code = int(args.func(args) or 0)
except SystemExit as exc:
    code = exc.code
sys.stdout = out
heavy = sorted(m for m in sys.modules if m.split(".")[0] in json.loads(sys.argv[2])
               or m.startswith(tuple(json.loads(sys.argv[3]))))
print(json.dumps({"ready_in_process": ready, "ready_cpu": ready_cpu, "work": time.perf_counter() - t0 - ready, "code": code, "heavy": heavy}))
"""


def run_child(argv: list[str]) -> dict:
    """One fresh process running ``mirror ARGV``; its times, its own CPU time and peak RSS
    (``os.wait4``) and the heavy modules it imported."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as err:
        child = subprocess.Popen([sys.executable, "-c", _CHILD, json.dumps(argv), json.dumps(HEAVY),
                                  json.dumps(PLUGIN_PACKAGES)], cwd=ROOT, stdout=subprocess.PIPE, stderr=err,
                                 stdin=subprocess.DEVNULL, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"})
        out = child.stdout.read()
        child.stdout.close()
        _, status, usage = os.wait4(child.pid, 0)
        child.returncode = code = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        err.seek(0)
        if code != 0 or not out.strip():
            raise SystemExit(f"mirror {' '.join(argv)} failed (exit {code}): {err.read().strip()[-500:]}")
    result = json.loads(out.strip().splitlines()[-1])
    result["total"] = wall
    result["cpu"] = usage.ru_utime + usage.ru_stime
    result["rss_mib"] = usage.ru_maxrss / 1024
    return result


def interpreter_start(repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def measure(name: str, repeat: int, floor: float) -> dict:
    runs = [run_child(COMMANDS[name]) for _ in range(repeat)]
    best = min(runs, key=lambda r: r["total"])
    # ready as the user sees it: the process's start (interpreter) plus what it did before the
    # handler ran; the interpreter's share is estimated by the bare-interpreter floor.
    ready = min(r["ready_in_process"] for r in runs) + floor
    return {"command": name, "ready": ready, "ready_cpu": min(r["ready_cpu"] for r in runs),
            "total": best["total"], "cpu": min(r["cpu"] for r in runs),
            "rss_mib": max(r["rss_mib"] for r in runs), "heavy": sorted({m for r in runs for m in r["heavy"]}),
            "code": best["code"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one run per command")
    ap.add_argument("--only", nargs="*", choices=sorted(COMMANDS), default=None)
    args = ap.parse_args()
    repeat = 1 if args.quick else max(1, args.repeat)
    floor = interpreter_start(repeat)
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"goal: every reasoner-only command ready in <= {GOAL_S:.1f} s; peer: bare interpreter "
          f"(python -c pass) {floor:.3f} s; {os.cpu_count()} CPUs, load average {load:.1f}; best of {repeat}")
    header = (f"{'command':<12} {'ready s':>8} {'ready cpu':>9} {'total s':>8} {'cpu s':>6} {'peer s':>7} "
              f"{'ratio':>6} {'RSS MiB':>8}  verdict")
    print(header)
    print("-" * len(header))
    bad = 0
    for name in args.only or COMMANDS:
        m = measure(name, repeat, floor)
        verdict = "ok" if m["ready"] <= GOAL_S else ("over goal (cpu within: machine loaded)"
                                                     if m["ready_cpu"] <= GOAL_S else "OVER GOAL")
        if m["heavy"]:
            verdict = "IMPORTS " + ", ".join(m["heavy"][:4])
            bad += 1
        print(f"{name:<12} {m['ready']:8.3f} {m['ready_cpu']:9.3f} {m['total']:8.3f} {m['cpu']:6.2f} {floor:7.3f} "
              f"{m['ready'] / GOAL_S:6.2f} {m['rss_mib']:8.1f}  {verdict}")
    print("(ready = interpreter start + imports + parser + arguments; total includes the command's work; "
          "on a loaded machine wall times grow with the load, cpu does not)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
