"""Evaluation of consequence detection against ground truth: ``mirror evaluate consequences VIDEO
GROUND_TRUTH.json [VIDEO GROUND_TRUTH.json ...]``.

A detection matches a ground-truth event of the same kind when their frame spans, each widened
by ``tolerance`` frames (default 5), overlap; matching is one-to-one, in order of start frame.
Prints per-kind precision and recall and writes an ROC-style plot (recall against false
detections per video) swept over a common scale factor of the thresholds.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reasoner.errors import MirrorError

from ..evaluation import read_evaluator_args
from ..synth.groundtruth import Event, load_ground_truth
from .detector import KINDS, DetectorConfig, decide
from .pipeline import run_pipeline
from .plugin import parse_options

__all__ = ["DEFAULT_FACTORS", "Score", "evaluate", "match", "plot_roc", "score", "sweep"]

DEFAULT_FACTORS = tuple(float(f) for f in np.round(np.geomspace(0.25, 3.0, 15), 3))


@dataclass(frozen=True)
class Score:
    """True positives, detections and ground-truth events of one kind."""
    tp: int
    detected: int
    truth: int

    @property
    def precision(self) -> float:
        return self.tp / self.detected if self.detected else (1.0 if not self.truth else 0.0)

    @property
    def recall(self) -> float:
        return self.tp / self.truth if self.truth else 1.0

    def __add__(self, other: Score) -> Score:
        return Score(self.tp + other.tp, self.detected + other.detected, self.truth + other.truth)


def match(truth, detections, tolerance: int = 5) -> int:
    """Number of one-to-one matches between events and detections of one kind."""
    used: set[int] = set()
    tp = 0
    for g in sorted(truth, key=lambda e: e.start):
        for i, d in enumerate(sorted(detections, key=lambda c: c.start)):
            if i in used:
                continue
            if d.start <= g.end + tolerance and d.end >= g.start - tolerance:
                used.add(i)
                tp += 1
                break
    return tp


def score(truth: list[Event], detections, tolerance: int = 5) -> dict[str, Score]:
    """Per-kind score of one video."""
    out = {}
    for kind in KINDS:
        g = [e for e in truth if e.kind == kind]
        d = [c for c in detections if c.kind.value == kind]
        out[kind] = Score(match(g, d, tolerance), len(d), len(g))
    return out


def total(scores: list[dict[str, Score]]) -> dict[str, Score]:
    out = {k: Score(0, 0, 0) for k in KINDS}
    for s in scores:
        for k in KINDS:
            out[k] = out[k] + s[k]
    return out


def sweep(measures: list, truths: list[list[Event]], config: DetectorConfig = DetectorConfig(),
          factors=DEFAULT_FACTORS, tolerance: int = 5) -> dict[str, list[tuple[float, float, float, float]]]:
    """For each threshold scale factor: per kind (factor, recall, false detections per video,
    precision), re-deciding from stored measures (no tracking again)."""
    curves: dict[str, list] = {k: [] for k in KINDS}
    for f in factors:
        cfg = config.scaled(f)
        tot = total([score(t, decide(m, cfg), tolerance) for m, t in zip(measures, truths)])
        for k in KINDS:
            s = tot[k]
            curves[k].append((f, s.recall, (s.detected - s.tp) / max(len(truths), 1), s.precision))
    return curves


def plot_roc(path, curves, title: str = "consequence detection over the threshold") -> Path:
    """Recall against false detections per video, one line per kind."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k in KINDS:
        pts = sorted(curves[k], key=lambda p: (p[2], p[1]))
        ax.plot([p[2] for p in pts], [p[1] for p in pts], marker="o", ms=3, label=k)
    ax.set_xlabel("false detections per video")
    ax.set_ylabel("recall")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    tmp.replace(path)
    return path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mirror evaluate consequences",
                                description="Per-kind precision/recall of consequence detection against ground truth.")
    p.add_argument("pairs", nargs="+", metavar="VIDEO GROUND_TRUTH", help="video and ground-truth JSON, repeated")
    p.add_argument("--tolerance", type=int, default=5, help="frames of slack on each side (default 5)")
    p.add_argument("--roc", help="where to write the ROC plot (default: beside the first ground truth)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE", help="pipeline option")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    return p


def evaluate(argv: list[str]) -> int:
    """Entry point of ``mirror evaluate consequences``; 0 ok, 2 bad input."""
    parser = _parser()
    args, options, pairs = read_evaluator_args(parser, argv, "consequences")
    run, tracker, detector = parse_options(options)
    truths = [load_ground_truth(gt) for _, gt in pairs]   # validate every file before the slow part
    measures, scores = [], []
    for (video, _), truth in zip(pairs, truths):
        res = run_pipeline(str(video), run.get("depth"), tracker=tracker, detector=detector, seed=run.get("seed", 0))
        measures.append(list(res.measures))
        scores.append(score(list(truth.events), res.consequences, args.tolerance))
    tot = total(scores)
    curves = sweep(measures, [list(t.events) for t in truths], detector, tolerance=args.tolerance)
    roc = Path(args.roc) if args.roc else pairs[0][1].with_name(pairs[0][1].stem + ".roc.png")
    try:
        plot_roc(roc, curves)
    except OSError as exc:
        raise MirrorError(f"cannot write {roc}: {exc}") from None
    if args.json:
        print(json.dumps({"videos": len(pairs), "tolerance": args.tolerance, "roc": str(roc),
                          "kinds": {k: {"precision": s.precision, "recall": s.recall, "tp": s.tp,
                                        "detected": s.detected, "truth": s.truth} for k, s in tot.items()}},
                         indent=1))
    else:
        print(f"{len(pairs)} video(s), tolerance ±{args.tolerance} frames")
        print(f"{'kind':<10} {'precision':>9} {'recall':>7} {'tp':>4} {'det':>4} {'gt':>4}")
        for k, s in tot.items():
            print(f"{k:<10} {s.precision:>9.2f} {s.recall:>7.2f} {s.tp:>4} {s.detected:>4} {s.truth:>4}")
        print(f"ROC plot: {roc}")
    return 0


def main() -> None:  # pragma: no cover - convenience for python -m
    sys.exit(evaluate(sys.argv[1:]))
