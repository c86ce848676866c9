"""Benchmark of instructions told in words (issue 27): learn the instruction lexicon, read the
held-out instructions, plan them and run the plans on the simulated Baxter.

1. The verbs are learned from the training split of ``corpora/instructions/pairs.jsonl`` with the
   project's lexicon learner (``reasoner.instruct_learn``: ``reasoner.ccg.learner.train`` from the
   syntax-only seed), and the learned lexicon generalises to unseen verbs through WordNet.
2. Meanings: every held-out pair (split by verb: none of its verbs is in the training split) is
   read with the learned lexicon; exact match = α-equivalence with the annotated goal. The
   hand-written grammar (``english.ccg``) is read the same way as the reference ("peer").
3. Executed: a subset of the held-out pairs (``--execute N``, default 60, drawn with
   ``random.Random(27)``; the Baxter simulation takes 1-6 s a plan) goes through ``Mind.instruct`` (read, plan each goal in turn)
   and ``Mind.execute(plan, "baxter")``; an instruction counts as executed when the report says
   success. A read or planning error counts as not executed.

Times are per instruction (reading; reading and planning; the Baxter run), without interpreter
start-up; MiB = peak RSS of this process. The machine's load (``uptime``) is printed beside them.

    .venv/bin/python benchmarks/bench_instruct.py [--quick] [--execute N] [--json]
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

GOAL = 0.90


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return "uptime unavailable"


def _subset(pairs, n: int):
    """``n`` pairs drawn without replacement (``random.Random(27)``), in corpus order."""
    if n >= len(pairs):
        return list(pairs)
    import random
    keep = set(random.Random(27).sample(range(len(pairs)), n))
    return [p for i, p in enumerate(pairs) if i in keep]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--execute", type=int, default=60, metavar="N",
                    help="held-out instructions to run on the simulated Baxter (0: none)")
    ap.add_argument("--quick", action="store_true", help="10 runs on the Baxter instead of --execute")
    ap.add_argument("--epochs", type=int, default=5)
    ap.add_argument("--json", action="store_true", help="the figures as one JSON object")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    from reasoner import Mind
    from reasoner.errors import MirrorError
    from reasoner.instruct import INSTRUCTION_LEXICON
    from reasoner.instruct_learn import evaluate, learn_instructions, read_pairs

    mind = Mind()
    pairs = read_pairs()
    train = [p for p in pairs if p.split == "train"]
    test = [p for p in pairs if p.split == "test"]
    t0 = time.perf_counter()
    learned = learn_instructions(mind, train, epochs=args.epochs)
    t_learn = time.perf_counter() - t0

    t0 = time.perf_counter()
    ours = evaluate(mind, test, learned.lexicon)
    t_ours = (time.perf_counter() - t0) / len(test)
    t0 = time.perf_counter()
    peer = evaluate(mind, test, INSTRUCTION_LEXICON)
    t_peer = (time.perf_counter() - t0) / len(test)
    acc = sum(s.correct for s in ours) / len(test)
    acc_peer = sum(s.correct for s in peer) / len(test)

    n_run = 10 if args.quick else args.execute
    runs = []
    for p in _subset(test, n_run):
        t0 = time.perf_counter()
        try:
            outcome = mind.instruct(p.text, p.objects, grammar=learned.lexicon)
        except MirrorError as exc:
            runs.append({"id": p.id, "text": p.text, "executed": False, "why": str(exc).splitlines()[0],
                         "plan_s": time.perf_counter() - t0, "baxter_s": 0.0})
            continue
        t_plan = time.perf_counter() - t0
        t0 = time.perf_counter()
        try:
            report = mind.execute(outcome.plan, "baxter")
            ok, why = report.success, None if report.success else "; ".join(
                f"{c.command}: {c.reason}" for c in report.commands if not c.success)
        except MirrorError as exc:
            ok, why = False, str(exc).splitlines()[0]
        runs.append({"id": p.id, "text": p.text, "executed": ok, "why": why, "plan_s": t_plan,
                     "baxter_s": time.perf_counter() - t0, "commands": len(outcome.plan.commands)})
    executed = sum(r["executed"] for r in runs) / len(runs) if runs else None
    correct = {s.pair.id for s in ours if s.correct}
    read_runs = [r for r in runs if r["id"] in correct]
    executed_read = sum(r["executed"] for r in read_runs) / len(read_runs) if read_runs else None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    figures = {
        "pairs": len(pairs), "train": len(train), "held_out": len(test),
        "learn_s": round(t_learn, 3), "underivable": len(learned.underivable),
        "meaning_accuracy": round(acc, 4), "meaning_accuracy_hand_grammar": round(acc_peer, 4),
        "read_ms_per_instruction": round(1000 * t_ours, 2),
        "read_ms_per_instruction_hand_grammar": round(1000 * t_peer, 2),
        "executed_subset": len(runs), "executed_fraction": None if executed is None else round(executed, 4),
        "executed_fraction_of_correctly_read": None if executed_read is None else round(executed_read, 4),
        "plan_ms_per_instruction": round(1000 * sum(r["plan_s"] for r in runs) / max(1, len(runs)), 1),
        "baxter_s_per_instruction": round(sum(r["baxter_s"] for r in runs) / max(1, len(runs)), 2),
        "peak_mib": round(peak, 1), "uptime": _uptime(),
        "wrong_meanings": [{"id": s.pair.id, "text": s.pair.text, "got": s.meaning, "error": s.error}
                           for s in ours if not s.correct],
        "not_executed": [r for r in runs if not r["executed"]],
    }
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        print(f"instructions: {len(pairs)} pairs, {len(train)} training, {len(test)} held out by verb; "
              f"learned in {t_learn:.2f} s ({len(learned.underivable)} underivable)")
        print(f"{'':28}{'learned':>10}{'hand grammar':>15}{'ratio':>8}")
        print(f"{'exact-match meanings':28}{100 * acc:9.1f}%{100 * acc_peer:14.1f}%")
        print(f"{'read, ms / instruction':28}{1000 * t_ours:10.2f}{1000 * t_peer:15.2f}"
              f"{t_ours / t_peer if t_peer else float('nan'):8.2f}")
        if runs:
            print(f"executed on the simulated Baxter: {sum(r['executed'] for r in runs)}/{len(runs)} = "
                  f"{100 * executed:.1f} % of a random {len(runs)} of the {len(test)} held out"
                  + (f" ({100 * executed_read:.1f} % of the {len(read_runs)} read right)" if read_runs else "")
                  + "; read+plan "
                  f"{figures['plan_ms_per_instruction']:.0f} ms, Baxter {figures['baxter_s_per_instruction']:.2f} s "
                  "per instruction")
        print(f"peak memory {peak:.0f} MiB; {figures['uptime']}")
        for w in figures["wrong_meanings"][:10]:
            print(f"  wrong meaning {w['id']} {w['text']!r}: {w['got'] or w['error'].splitlines()[0]}")
        if len(figures["wrong_meanings"]) > 10:
            print(f"  … {len(figures['wrong_meanings']) - 10} more wrong meanings")
        for r in figures["not_executed"]:
            print(f"  not executed {r['id']} {r['text']!r}: {r['why']}")
        met = acc >= GOAL and (executed is None or executed >= GOAL)
        print(f"goal (>= {100 * GOAL:.0f} % meanings and executed): {'met' if met else 'NOT met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
