"""``mirror evaluate lab VIDEO GROUND_TRUTH [VIDEO GROUND_TRUTH ...]``: run the lab pipeline on
each video and score its triplets against the ground truth written by the synthetic scene
generator (plus the destructive partner of each tool action at its end frame), with
``score_triplets``'s matching rule. Prints per video and in total; ``--json`` for machines."""
from __future__ import annotations

import argparse
import json

from ..evaluation import read_evaluator_args
from .assembly import score_triplets, with_destructive_partners


def evaluate(argv: list[str]) -> int:
    """Entry point of ``mirror evaluate lab``: 0 ok, bad input raises PerceptionError (exit 2)."""
    from ..synth import load_ground_truth
    from .lab import LabPipeline
    parser = argparse.ArgumentParser(prog="mirror evaluate lab", description=__doc__.splitlines()[0])
    parser.add_argument("pairs", nargs="+", help="VIDEO GROUND_TRUTH.json pairs")
    parser.add_argument("--tolerance", type=int, default=15, help="frames for point triplets (default 15)")
    parser.add_argument("--option", action="append", default=[], help="KEY=VALUE passed to the lab plugin")
    parser.add_argument("--json", action="store_true")
    args, options, pairs = read_evaluator_args(parser, argv, "lab")
    truths = [load_ground_truth(gt) for _, gt in pairs]    # every file checked before the slow part
    plugin = LabPipeline()
    rows, total = [], [0, 0, 0]
    for (video, _), truth in zip(pairs, truths):
        out = list(plugin.observe(str(video), **options))
        s = score_triplets(out, with_destructive_partners(truth.triplets), args.tolerance)
        total = [total[0] + s.correct, total[1] + s.detected, total[2] + s.truth]
        rows.append({"video": str(video), "correct": s.correct, "detected": s.detected, "truth": s.truth,
                     "triplets": [f"{t} {t.start} {t.end}" for t in out]})
    precision = total[0] / total[1] if total[1] else 0.0
    recall = total[0] / total[2] if total[2] else 0.0
    if args.json:
        print(json.dumps({"videos": rows, "precision": precision, "recall": recall,
                          "correct": total[0], "detected": total[1], "truth": total[2]}, indent=1))
    else:
        for r in rows:
            print(f"{r['video']}: {r['correct']} correct / {r['detected']} detected / {r['truth']} true")
        print(f"precision {precision:.1%} ({total[0]}/{total[1]})  recall {recall:.1%} ({total[0]}/{total[2]})")
    return 0
