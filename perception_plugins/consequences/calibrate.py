"""Calibrated consequence scores (issue 23, item 6): ``python -m
perception_plugins.consequences.calibrate [--seeds N]`` fits them on held-out data.

The detector's raw score of a consequence (how far its measure went past the kind's
threshold) is not a probability: on real clips it said 1.0 for events that did not happen.
Examples are the detections of the streaming pipeline on *dev* scenes of both generators that
did not tune the detector (the second generator ``synth2``, MJPG, dev seeds 8..; the project's
renderer, seeds 2004..), each judged right or wrong by
``synth2.judge_detections`` (one to one, ±8 frames). P(right | kind, score) is a logistic
regression on the raw score with one intercept per kind (one slope: a kind has a few dozen
examples), written with its provenance to ``consequence_calibration.json`` beside this
module. The benchmark reports its reliability diagram and ECE on the *test* seeds. A
consequence whose calibrated probability is under ``min_confidence`` (default ½) is not
reported by the plugin: it abstains. Outside the fit's support the calibration does not vouch
(caps under ½): tracker churn or a border load (segments cut by the frame's border) beyond the
highest the examples had, or a segment of the consequence on the border.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.fileio import atomic_write, read_text
from reasoner.observations import Consequence

from .detector import KINDS

__all__ = ["CALIBRATION_PATH", "ConsequenceCalibration", "calibrated", "consequence_calibration",
           "consequence_examples", "fit", "main"]

CALIBRATION_PATH = Path(__file__).with_name("consequence_calibration.json")
CALIBRATION_FIRST = 8   # the first synth2 dev seed of the calibration examples (0-7 tuned the detector)
BORDER_CAP = 0.25       # P of a consequence whose segment touched the frame's border (outside the fit's support)
BORDER_LOAD_FLOOR = 1.0     # border load under which the cap never bites: one segment a frame cut by the
#                            border is a hand's arm entering the view, which every manipulation scene has
RENDERER_KINDS = ("divide", "assemble", "create", "consume", "transfer", "deform")


class ConsequenceCalibration:
    """P(right) = 1 / (1 + exp(−(a_kind + b · score + c · log(1 + frames)))), ``frames`` the
    consequence's span (end − start).

    ``churn_max``: the highest tracker churn (``OnlineDecider.churn``: topological changes per 100
    frames) among the detections it was fitted on. Beyond it the fit has seen nothing — the
    tracker is unstable in a way the training scenes never were (on the real clips, segments of
    shadows, reflections and hands come and go) — so it does not vouch for a detection there:
    P is at most ½ · churn_max / churn, under the abstention threshold and falling as the
    churn grows. Likewise for a consequence of a segment that touched the frame's border
    (``border``, ``detector.touches_border``; the generators keep every object in view): P is
    at most ¼. ``border_load_max``: the highest ``OnlineDecider.border_load`` (segments touching
    the frame's border per frame) among the fitted detections; beyond it the tracker follows the
    frame's surround (background, a sleeve, a shirt cut by the border) as no fitted scene had it,
    so P is at most ½ · max(border_load_max, 1) / border_load (one segment a frame on the border
    is a hand's arm: the cap bites only beyond it). The load cap spares a TRANSFER of segments known
    not to touch the border (``border`` False): the surround cut by the border stands still, and
    what it makes the tracker do — slivers of background between an arm and a shirt that come and
    go (CREATE, CONSUME), touch and leave other segments (ASSEMBLE, DIVIDE), one segment sliding
    over several like objects (DEFORM) — is no segment followed inside the view, apart from a
    hand, over its own size (on the real cups clip the TRANSFERs were of cups moved by hands, the
    other kinds none of the clip's). Churn beyond the fit still caps it."""

    def __init__(self, intercepts: dict, slope: float, provenance: dict | None = None, duration: float = 0.0,
                 churn_max: float | None = None, border_load_max: float | None = None):
        missing = sorted(set(KINDS) - set(intercepts))
        if missing:
            raise PerceptionError(f"consequence calibration lacks the kinds {', '.join(missing)}")
        self.intercepts = {k: float(intercepts[k]) for k in KINDS}
        self.slope, self.duration, self.provenance = float(slope), float(duration), provenance or {}
        self.churn_max = None if churn_max is None else float(churn_max)
        self.border_load_max = None if border_load_max is None else float(border_load_max)

    def __call__(self, kind: str, score, frames=0, churn=None, border=None, border_load=None) -> np.ndarray:
        z = self.intercepts[kind] + self.slope * np.asarray(score, float) \
            + self.duration * np.log1p(np.maximum(np.asarray(frames, float), 0))
        p = 1.0 / (1.0 + np.exp(-z))
        if churn is not None and self.churn_max is not None:
            churn = np.asarray(churn, float)
            cap = 0.5 * self.churn_max / np.maximum(churn, 1e-9)
            p = np.where(churn > self.churn_max, np.minimum(p, cap), p)
        if border is not None:
            p = np.where(np.asarray(border, bool), np.minimum(p, BORDER_CAP), p)
        if border_load is not None and self.border_load_max is not None:
            load = np.asarray(border_load, float)
            cap = 0.5 * max(self.border_load_max, BORDER_LOAD_FLOOR) / np.maximum(load, 1e-9)
            capped = load > max(self.border_load_max, BORDER_LOAD_FLOOR)
            if kind == "TRANSFER" and border is not None:
                capped = capped & np.asarray(border, bool)     # (see the class doc)
            p = np.where(capped, np.minimum(p, cap), p)
        return p

    def to_json(self) -> str:
        return json.dumps({"intercepts": self.intercepts, "slope": self.slope, "duration": self.duration,
                           "churn_max": self.churn_max, "border_load_max": self.border_load_max,
                           "provenance": self.provenance}, indent=1)

    @classmethod
    def load(cls, path=CALIBRATION_PATH) -> ConsequenceCalibration:
        try:
            data = json.loads(read_text(path))
            return cls(data["intercepts"], data["slope"], data.get("provenance"), data.get("duration", 0.0),
                       data.get("churn_max"), data.get("border_load_max"))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise PerceptionError(f"consequence calibration is malformed: {exc}", source=str(path)) from None


@lru_cache(maxsize=1)
def consequence_calibration() -> ConsequenceCalibration:
    """The stored calibration (an error naming the file and the command that makes it if absent)."""
    if not CALIBRATION_PATH.exists():
        raise PerceptionError("the consequence calibration is missing: run "
                              "python -m perception_plugins.consequences.calibrate", source=str(CALIBRATION_PATH))
    return ConsequenceCalibration.load()


def calibrated(found, calibration: ConsequenceCalibration | None = None, min_confidence: float = 0.0,
               churn=None, border=None, border_load=None):
    """``found`` (consequences) with their score replaced by the calibrated probability; those
    under ``min_confidence`` are left out (an abstention). ``churn``, ``border``, ``border_load``:
    the tracker's churn when each was settled, whether it touched the frame's border and the
    border load then (sequences in the order of ``found``; ``stream_consequences`` records them
    in its ``stats``), None when not known (then no cap)."""
    cal = calibration or consequence_calibration()
    churn = iter(churn) if churn is not None else None
    border = iter(border) if border is not None else None
    border_load = iter(border_load) if border_load is not None else None
    for c in found:
        p = float(cal(c.kind.value, c.score, c.end - c.start, next(churn) if churn is not None else None,
                      next(border) if border is not None else None,
                      next(border_load) if border_load is not None else None))
        if p >= min_confidence:
            yield Consequence(kind=c.kind, objects=c.objects, start=c.start, end=c.end, score=p)


def _runs(synth2_seeds, renderer_seeds, codec: str = "mjpg"):
    """(source, events, detections, churn at each, border load at each) of every scene: synth2
    through a video file, the renderer's frames directly."""
    from ..synth import render_scene
    from ..synth2 import KINDS as S2_KINDS
    from ..synth2 import GTEvent, make_scene, write_scene
    from .pipeline import stream_consequences
    with tempfile.TemporaryDirectory() as tmp:
        for seed in synth2_seeds:
            for kind in S2_KINDS:
                s = make_scene(kind, seed)
                path = write_scene(s, Path(tmp) / f"{kind}_{seed}.{'avi' if codec == 'mjpg' else 'mp4'}", codec)
                st: dict = {}
                dets = list(stream_consequences(str(path), stats=st))
                yield "synth2", s.events, dets, st["churn"], st["border_load"]
    for seed in renderer_seeds:
        for kind in RENDERER_KINDS:
            r = render_scene(kind, seed=seed)
            events = [GTEvent(e.kind, e.objects, e.start, e.end) for e in r.truth.events]
            st = {}
            dets = list(stream_consequences(list(r.frames), stats=st))
            yield "renderer", events, dets, st["churn"], st["border_load"]


def consequence_examples(synth2_seeds, renderer_seeds, codec: str = "mjpg", with_churn: bool = False,
                         with_load: bool = False):
    """(kinds N, raw scores N, spans N (end − start), right N bool, source N[, churn N][, border
    load N]): every judged detection (ignored ones left out)."""
    from ..synth2 import judge_detections
    kinds, scores, spans, right, source, churns, loads = [], [], [], [], [], [], []
    for src, events, dets, churn, load in _runs(synth2_seeds, renderer_seeds, codec):
        for d, ok, ch, bl in zip(dets, judge_detections(events, dets), churn, load):
            if ok is None:
                continue
            kinds.append(d.kind.value)
            scores.append(float(d.score))
            spans.append(int(d.end - d.start))
            right.append(bool(ok))
            source.append(src)
            churns.append(float(ch))
            loads.append(float(bl))
    out = (np.array(kinds), np.array(scores, float), np.array(spans, int), np.array(right, bool), np.array(source))
    out += (np.array(churns, float),) if with_churn else ()
    return out + (np.array(loads, float),) if with_load else out


def fit(kinds, scores, spans, right, provenance: dict | None = None, c: float = 1.0,
        churn=None, border_load=None) -> ConsequenceCalibration:
    """The logistic fit (one intercept per kind, one slope for the score and one for the log
    span; L2 with ``c``); a kind with no example gets the pooled intercept. ``churn``,
    ``border_load``: the examples' churn and border load (their maxima bound what the fit
    vouches for)."""
    from sklearn.linear_model import LogisticRegression
    if len(set(right.tolist())) < 2:
        raise PerceptionError("consequence calibration needs right and wrong detections")
    present = [k for k in KINDS if (kinds == k).any()]
    x = np.column_stack([scores, np.log1p(np.maximum(spans, 0))] + [(kinds == k).astype(float) for k in present])
    model = LogisticRegression(C=c, fit_intercept=True).fit(x, right)
    b0, slope, duration = float(model.intercept_[0]), float(model.coef_[0][0]), float(model.coef_[0][1])
    intercepts = {k: b0 for k in KINDS}
    for i, k in enumerate(present):
        intercepts[k] = b0 + float(model.coef_[0][2 + i])
    churn_max = float(np.max(churn)) if churn is not None and len(churn) else None
    load_max = float(np.max(border_load)) if border_load is not None and len(border_load) else None
    return ConsequenceCalibration(intercepts, slope, provenance, duration, churn_max, load_max)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m perception_plugins.consequences.calibrate",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4, help="dev seeds per generator and kind (default 4)")
    ap.add_argument("--examples", help="also write the examples to this .npz (or, when it exists, fit from it)")
    args = ap.parse_args(argv)
    from ..synth2 import split_seeds
    # dev seeds the detector was not tuned on (it was on synth2 0-7 and renderer 2000-2003: a fit
    # on those saw 105 of 106 detections right and was over-confident on held-out seeds)
    s2 = split_seeds("dev", CALIBRATION_FIRST + args.seeds)[CALIBRATION_FIRST:]
    rend = list(range(2004, 2004 + args.seeds))
    codecs = ["mjpg"]
    if args.examples and Path(args.examples).exists():
        with np.load(args.examples) as z:
            kinds, scores, spans, right, source = z["kinds"], z["scores"], z["spans"], z["right"], z["source"]
            churn, load = z.get("churn"), z.get("border_load")
            # the seeds (and codecs) the examples came from, when the file records them
            s2 = [int(v) for v in z["synth2_seeds"]] if "synth2_seeds" in z else s2
            rend = [int(v) for v in z["renderer_seeds"]] if "renderer_seeds" in z else rend
            codecs = [str(v) for v in z["codecs"]] if "codecs" in z else codecs
    else:
        kinds, scores, spans, right, source, churn, load = consequence_examples(s2, rend, with_churn=True,
                                                                                with_load=True)
        if args.examples:
            np.savez(args.examples, kinds=kinds, scores=scores, spans=spans, right=right, source=source, churn=churn,
                     border_load=load, synth2_seeds=s2, renderer_seeds=rend, codecs=codecs)
    cal = fit(kinds, scores, spans, right, churn=churn, border_load=load, provenance={
        "synth2_dev_seeds": s2, "renderer_seeds": rend, "codec": ",".join(codecs), "examples": len(right),
        "right": int(right.sum()), "per_kind": {k: [int(((kinds == k) & right).sum()), int((kinds == k).sum())]
                                                for k in KINDS},
        "made_by": "python -m perception_plugins.consequences.calibrate"
                   + (f" --examples {Path(args.examples).name}" if args.examples else f" --seeds {args.seeds}")})
    atomic_write(CALIBRATION_PATH, cal.to_json() + "\n")
    print(f"{len(right)} detections ({int(right.sum())} right; churn at most {cal.churn_max}, border load at most "
          f"{cal.border_load_max}) -> {CALIBRATION_PATH}")
    for k in KINDS:
        sel = kinds == k
        print(f"  {k:9s} n={int(sel.sum()):3d} right={int(right[sel].sum()):3d}  P(score 1, 3 frames)="
              f"{float(cal(k, 1.0, 3)):.2f} P(score 1, 30 frames)={float(cal(k, 1.0, 30)):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
