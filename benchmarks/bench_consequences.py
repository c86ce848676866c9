"""Benchmarks and evidence for consequence detection (issue 8).

1. Detection: per-kind precision/recall on generated videos (``--videos`` per scene kind, seeds
   100.., noise and lighting drawn per seed, hands occluding), an event counting when detected
   within ±5 frames; the ROC-style sweep over the thresholds (PNG).
2. Segmentation: IoU against the generated masks while the book deforms and while the cucumber
   divides, our tracker with the model update against the same tracker without it.
3. Speed: frames per second of the whole pipeline and per stage at 320×240 and 640×480, against
   OpenCV's CamShift on a hue back-projection (a plain colour tracker; the peer's time per frame).
4. A real video: Debian's opencv-doc ``vtest.avi`` (people walking), tracker and TRANSFER.
5. Generators (issue 23, items 6-7): per-kind precision/recall on held-out seeds never used for
   tuning — the second generator ``synth2`` (test seeds 5000.., or ``--test-first 7000`` / ``8000`` /
   ``9000`` / ``10000``: later held-out sets; MJPG and H.264) and the project's renderer (seeds 3000..) — raw and as the plugin
   reports them (calibrated, abstaining below
   0.5); the reliability diagram (bins: count, mean confidence, accuracy) and ECE of the raw and
   the calibrated scores on those seeds, what abstaining drops (wrong and right); the real clips
   of ``--real`` per clip against the kinds their MANIFEST action implies, with frames per CPU
   second at their own resolution; ``--errors`` lists each scene's false and missed events. Rendered
   videos are cached in ``--cache``.

Prints our time, the peer's time, the ratio and peak memory (ru_maxrss); figures go to ``--out``.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import time
from pathlib import Path

import cv2
import numpy as np

VTEST = Path("/usr/share/doc/opencv-doc/examples/data/vtest.avi")
KINDS = ("divide", "assemble", "transfer", "deform", "create", "consume")


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def line(name: str, ours: float, peer: float | None = None, extra: str = "") -> None:
    ratio = f"{ours / peer:7.2f}" if peer else "      -"
    peer_s = f"{peer:9.4f}s" if peer else "         -"
    print(f"{name:<40} ours {ours:9.4f}s  peer {peer_s}  ratio {ratio}  peak {peak_mb():7.1f} MB  {extra}", flush=True)


def detection(n: int, out: Path) -> dict:
    from perception_plugins.consequences import run_pipeline
    from perception_plugins.consequences.evaluate import plot_roc, score, sweep, total
    from perception_plugins.synth import render_scene
    print(f"\n== detection: {n} videos per kind, 320×240, 60 frames, tolerance ±5 frames ==")
    measures, truths, scores, per_kind = [], [], [], {}
    t0 = time.perf_counter()
    frames = 0
    for kind in KINDS:
        ks = []
        for seed in range(100, 100 + n):
            r = render_scene(kind, seed)
            res = run_pipeline(r.frames)
            frames += res.frames
            measures.append(list(res.measures))
            truths.append(list(r.truth.events))
            s = score(truths[-1], res.consequences)
            scores.append(s)
            ks.append(s)
        per_kind[kind] = total(ks)
    elapsed = time.perf_counter() - t0
    tot = total(scores)
    print(f"{'kind':<10} {'precision':>9} {'recall':>7} {'tp':>4} {'det':>4} {'gt':>4}")
    for k, s in tot.items():
        print(f"{k:<10} {s.precision:>9.2f} {s.recall:>7.2f} {s.tp:>4} {s.detected:>4} {s.truth:>4}")
    print("by scene (recall of the scene's own kind, false detections of any kind):")
    for kind, s in per_kind.items():
        own = s[kind.upper()]
        fp = sum(v.detected - v.tp for v in s.values())
        print(f"  {kind:<9} recall {own.recall:.2f} ({own.tp}/{own.truth})  false detections {fp} in {n} videos")
    curves = sweep(measures, truths)
    plot_roc(out / "consequences_roc.png", curves, f"{len(truths)} generated videos, 320×240")
    line(f"detection pipeline, {frames} frames", elapsed, extra=f"{frames / elapsed:.1f} fps overall")
    return {k: {"precision": s.precision, "recall": s.recall, "tp": s.tp, "detected": s.detected, "truth": s.truth}
            for k, s in tot.items()}


def _iou_run(kind: str, obj: str, rate: float, seed: int, span) -> float:
    from perception_plugins.synth import render_scene
    from perception_plugins.tracking import TrackerConfig, track_video
    r = render_scene(kind, seed)
    out = list(track_video(r.frames, TrackerConfig(update_rate=rate)))
    a, b = span(r.truth)
    vals = []
    for t in range(a, min(b + 1, len(out))):
        truth = r.masks[obj][t]
        seg = np.zeros_like(truth)
        for o in out[t].objects:
            if (o.mask & truth).sum() > 0.3 * max(o.area, 1):
                seg |= o.mask
        vals.append((seg & truth).sum() / max((seg | truth).sum(), 1))
    return float(np.mean(vals)) if vals else 0.0


def segmentation(n: int) -> dict:
    print(f"\n== segmentation IoU against generated masks ({n} seeds each; baseline: no model update) ==")
    res = {}
    spans = {"deform": ("Book", lambda t: (t.events[0].start, t.frames - 1)),
             "divide": ("Cucumber", lambda t: (t.events[0].start, t.frames - 1))}
    for kind, (obj, span) in spans.items():
        ours = [_iou_run(kind, obj, 0.25, s, span) for s in range(200, 200 + n)]
        base = [_iou_run(kind, obj, 0.0, s, span) for s in range(200, 200 + n)]
        res[kind] = {"update": float(np.mean(ours)), "no_update": float(np.mean(base))}
        print(f"  {kind:<7} from the event to the end: IoU with model update {np.mean(ours):.3f} "
              f"(min {np.min(ours):.3f}), without {np.mean(base):.3f} (min {np.min(base):.3f})")
    return res


def camshift(frames: np.ndarray, box) -> float:
    """Seconds per frame of OpenCV's CamShift on a hue back-projection (the peer)."""
    x, y, w, h = box
    hsv0 = cv2.cvtColor(frames[0], cv2.COLOR_BGR2HSV)
    roi = hsv0[y:y + h, x:x + w]
    hist = cv2.calcHist([roi], [0, 1], None, [8, 8], [0, 180, 0, 256])
    cv2.normalize(hist, hist, 0, 255, cv2.NORM_MINMAX)
    term = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 1)
    window = (x, y, w, h)
    t = time.perf_counter()
    for f in frames:
        hsv = cv2.cvtColor(f, cv2.COLOR_BGR2HSV)
        bp = cv2.calcBackProject([hsv], [0, 1], hist, [0, 180, 0, 256], 1)
        _, window = cv2.CamShift(bp, window, term)
        if window[2] <= 0 or window[3] <= 0:
            window = (x, y, w, h)
    return (time.perf_counter() - t) / len(frames)


def speed(repeat: int) -> dict:
    from perception_plugins.consequences import run_pipeline
    from perception_plugins.synth import render_scene
    print("\n== speed of the whole pipeline (60-frame scenes; per-stage seconds per frame) ==")
    print(f"   load average now {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; 'fps CPU' = frames per "
          "second of process CPU time")
    out = {}
    for w, h in ((320, 240), (640, 480)):
        for kind in ("transfer", "divide", "assemble"):
            r = render_scene(kind, 7, width=w, height=h)
            best = None
            for _ in range(repeat):
                res = run_pipeline(r.frames)
                if best is None or sum(res.timings.values()) < sum(best.timings.values()):
                    best = res
            per = {k: v / best.frames for k, v in best.timings.items()}
            cpu = best.cpu_seconds / best.frames
            obj = r.truth.events[0].objects[0]
            x0, y0, x1, y1 = next(b for b in r.truth.objects[obj] if b)
            peer = camshift(r.frames, (x0, y0, x1 - x0, y1 - y0))
            total = sum(per.values())
            out[f"{w}x{h}/{kind}"] = {"fps": 1.0 / total, "cpu_fps": 1.0 / cpu, **per, "camshift_s": peer}
            line(f"{w}×{h} {kind} (per frame)", total, peer,
                 f"{1 / total:5.1f} fps wall, {1 / cpu:5.1f} fps CPU | "
                 + " ".join(f"{k} {v * 1000:.1f} ms" for k, v in per.items()))
    return out


def real_video(max_frames: int) -> dict:
    from perception_plugins.consequences import run_pipeline
    from perception_plugins.video import open_video
    print(f"\n== real video: {VTEST.name} (first {max_frames} frames) ==")
    if not VTEST.exists():
        print(f"  skipped: {VTEST} not installed (Debian package opencv-doc)")
        return {}
    video = open_video(VTEST)
    frames = []
    for f in video:
        frames.append(f.image)
        if len(frames) >= max_frames:
            break
    res = run_pipeline(frames, keep_frames=True)
    ids = {o.id for tf in res.track_frames for o in tf.objects}
    lengths = {}
    for tf in res.track_frames:
        for o in tf.objects:
            lengths[o.id] = lengths.get(o.id, 0) + 1
    kinds = {}
    for c in res.consequences:
        kinds[c.kind.value] = kinds.get(c.kind.value, 0) + 1
    transfers = [c for c in res.consequences if c.kind.value == "TRANSFER"]
    total = sum(res.timings.values())
    line(f"vtest {video.size[0]}×{video.size[1]}, {res.frames} frames", total,
         extra=f"{res.frames / total:.1f} fps wall, {res.frames / res.cpu_seconds:.1f} fps CPU | " + " ".join(f"{k} {v / res.frames * 1000:.0f} ms"
                                                               for k, v in res.timings.items()))
    print(f"  tracks: {len(ids)}; tracked ≥ 20 frames: {sum(1 for v in lengths.values() if v >= 20)}; "
          f"median track length {int(np.median(list(lengths.values()))) if lengths else 0} frames")
    print(f"  consequences: {kinds}")
    for c in transfers[:12]:
        print(f"    TRANSFER {c.objects[0]} frames {c.start}-{c.end} score {c.score:.2f}")
    return {"tracks": len(ids), "consequences": kinds, "fps": res.frames / total,
            "transfers": [(c.objects[0], c.start, c.end) for c in transfers]}


def _with_p(dets, stats):
    """The raw detections, each with the plugin's calibrated probability (churn, border and border
    load as the stream recorded them) in ``P`` (by id: a Consequence is immutable)."""
    from perception_plugins.consequences.calibrate import consequence_calibration
    cal = consequence_calibration()
    for d, churn, border, load in zip(dets, stats["churn"], stats["border"], stats["border_load"]):
        P[id(d)] = float(cal(d.kind.value, d.score, d.end - d.start, churn, border, load))
    return dets


P: dict = {}


def _verdicts(events, dets):
    from perception_plugins.synth2 import judge_detections
    return [(d, v) for d, v in zip(dets, judge_detections(events, dets))]


def _synth2_scenes(seeds, codec: str, cache: Path):
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.synth2 import KINDS as S2
    from perception_plugins.synth2 import load_truth, make_scene, write_scene
    cache.mkdir(parents=True, exist_ok=True)
    for seed in seeds:
        for kind in S2:
            path = cache / f"{kind}_{seed}.{'avi' if codec == 'mjpg' else 'mp4'}"
            if not (path.exists() and path.with_name(path.name + ".json").exists()):
                write_scene(make_scene(kind, seed), path, codec)
            st: dict = {}
            dets = list(stream_consequences(str(path), stats=st))
            yield load_truth(path), _with_p(dets, st), f"{kind}_{seed}"


def _renderer_scenes(seeds):
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.synth import render_scene
    from perception_plugins.synth2 import GTEvent
    for seed in seeds:
        for kind in ("divide", "assemble", "create", "consume", "transfer", "deform"):
            r = render_scene(kind, seed=seed)
            st: dict = {}
            dets = list(stream_consequences(list(r.frames), stats=st))
            yield [GTEvent(e.kind, e.objects, e.start, e.end) for e in r.truth.events], _with_p(dets, st), f"{kind}_{seed}"


def _pr(title: str, runs, keep=lambda d: True) -> dict:
    from perception_plugins.synth2 import score_runs
    print(f"  {title}")
    print(f"    {'kind':9s} {'hits':>4s} {'false':>5s} {'missed':>6s} {'precision':>9s} {'recall':>6s}")
    out = {}
    for k, (h, fa, m, prec, rec) in score_runs((events, [d for d in dets if keep(d)]) for events, dets in runs).items():
        out[k] = {"hits": h, "false": fa, "missed": m, "precision": prec, "recall": rec}
        print(f"    {k:9s} {h:4d} {fa:5d} {m:6d} {prec:9.2f} {rec:6.2f}"
              + ("" if prec >= 0.8 and rec >= 0.8 else "   < 0.8"))
    return out


def _errors(runs) -> None:
    """Per scene, its false detections (with the calibrated p) and the events it missed."""
    for events, dets, name in runs:
        verdicts = _verdicts(events, dets)
        false = [f"{d.kind.value}({','.join(d.objects)}) {d.start}-{d.end} raw {d.score:.2f} p={P[id(d)]:.2f}"
                 for d, v in verdicts if v is False]
        hits = [d for d, v in verdicts if v]
        missed = [f"{e.kind} {e.start}-{e.end}" for e in events if not e.optional and not any(
            d.kind.value == e.kind and d.start <= e.end + 8 and d.end >= e.start - 8 for d in hits)]
        if false or missed:
            print(f"    {name}: false [{'; '.join(false)}] missed [{'; '.join(missed)}]")


def _reliability(title: str, p, y) -> float:
    from perception_plugins.pipelines.calibrate import reliability
    ece, rows = reliability(np.asarray(p, float), np.asarray(y, bool), 10)
    print(f"    {title}: n={len(y)}, right={int(np.sum(y))}, ECE={ece:.3f}")
    print(f"      {'bin':>7s} {'count':>5s} {'mean conf':>9s} {'accuracy':>8s}")
    for lo, conf, acc, n in rows:
        print(f"      {lo:.1f}-{lo + 0.1:.1f} {n:5d} {conf:9.2f} {acc:8.2f}  " + "#" * round(20 * acc))
    return ece


def generators(n: int, cache: Path, real: Path, first: int = 5000, renderer_first: int = 3000,
               with_real: bool = True, errors: bool = False) -> dict:
    from perception_plugins.consequences.calibrate import consequence_calibration
    from perception_plugins.synth2 import h264_available
    cal = consequence_calibration()
    prov = cal.provenance
    print(f"\n== generators: held-out seeds (synth2 test {first}..{first + n - 1}, renderer {renderer_first}.."
          f"{renderer_first + n - 1}; the calibration was fitted on {prov.get('examples', '?')} detections of dev seeds "
          f"{prov.get('synth2_dev_seeds', '?')} / {prov.get('renderer_seeds', '?')}) ==")
    t0 = time.process_time()
    gens = {"synth2 MJPG": lambda: _synth2_scenes(range(first, first + n), "mjpg", cache)}
    if h264_available():
        gens["synth2 H.264"] = lambda: _synth2_scenes(range(first, first + n), "h264", cache)
    else:
        print("  synth2 H.264: skipped (PyAV with libx264 not installed)")
    if renderer_first >= 0:
        gens["renderer"] = lambda: _renderer_scenes(range(renderer_first, renderer_first + n))
    out, judged = {}, []
    reported = lambda d: P[id(d)] >= 0.5
    for name, make in gens.items():
        named = list(make())
        runs = [(events, dets) for events, dets, _ in named]
        print(f" {name}: {len(runs)} scenes")
        out[name] = {"raw": _pr("raw detections", runs), "reported": _pr("as reported (calibrated p >= 0.5)", runs, reported)}
        if errors:
            print("  wrong and missed (raw):")
            _errors(named)
        judged += [(name, d, v) for events, dets in runs for d, v in _verdicts(events, dets) if v is not None]
    print(f"  ({time.process_time() - t0:.0f} CPU s; load {os.getloadavg()[0]:.1f})")
    y = np.array([v for _, _, v in judged], bool)
    raw = np.array([d.score for _, d, _ in judged], float)
    p = np.array([P[id(d)] for _, d, _ in judged], float)
    print("  calibration on the held-out detections of all generators:")
    out["ece_raw"] = _reliability("raw detector scores", raw, y)
    out["ece_calibrated"] = _reliability("calibrated", p, y)
    drop = p < 0.5
    print(f"    abstaining below 0.5 drops {int(drop.sum())} of {len(p)}: {int((drop & ~y).sum())} wrong, "
          f"{int((drop & y).sum())} right; keeps {int((~drop & y).sum())} right, {int((~drop & ~y).sum())} wrong")
    out["abstained"] = {"wrong": int((drop & ~y).sum()), "right": int((drop & y).sum())}
    if with_real:
        out["real"] = real_clips(real, cal)
    return out


def real_clips(real: Path, cal) -> dict:
    import sys

    from perception_plugins.consequences import stream_consequences
    sys.path.insert(0, str(Path(__file__).parent))
    from real_video import REAL_KINDS
    print(f"  real clips ({real}; clip level: the kinds the MANIFEST action implies)")
    out = {}
    for name, want in sorted(REAL_KINDS.items()):
        clip = real / "videos" / name
        if not clip.exists():
            print(f"    {name}: absent")
            continue
        stats: dict = {}
        raw = _with_p(list(stream_consequences(str(clip), stats=stats)), stats)
        rep = [d for d in raw if P[id(d)] >= 0.5]
        fps = stats["frames"] / max(stats["cpu_seconds"], 1e-9)
        print(f"    {name} {stats['size'][0]}x{stats['size'][1]}, {stats['frames']} frames, {fps:.1f} frames per "
              f"CPU second (load {os.getloadavg()[0]:.1f}); expected {sorted(want) or 'nothing'}")
        for label, dets in (("raw", raw), ("reported", rep)):
            wrong = [d for d in dets if d.kind.value not in want]
            print(f"      {label:8s} {len(dets):3d} found, {len(wrong)} of a kind the clip does not show: "
                  + ", ".join(f"{d.kind.value}({','.join(d.objects)}) {d.start}-{d.end} p={P[id(d)]:.2f}"
                              for d in dets[:12])
                  + (" ..." if len(dets) > 12 else ""))
        out[name] = {"raw": len(raw), "reported": len(rep), "fps_cpu": fps,
                     "reported_wrong": sum(1 for d in rep if d.kind.value not in want)}
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--videos", type=int, default=10, help="generated videos per kind (default 10)")
    p.add_argument("--quick", action="store_true", help="a smoke run: 2 videos per kind, fewer frames")
    p.add_argument("--out", default="bench-out/consequences", help="folder for figures and the JSON summary")
    p.add_argument("--skip", action="append", default=[],
                   choices=["detection", "segmentation", "speed", "real", "generators"])
    p.add_argument("--cache", default="/tmp/mirror-bench-consequences", help="rendered synth2 videos (generators)")
    p.add_argument("--test-first", type=int, default=5000,
                   help="first held-out synth2 seed of the generators section (5000: the first held-out set; "
                        "7000, 8000: later ones, now seen; 9000: kept unseen while the skin-coloured-table "
                        "hand mask of issue 23 was tuned, now seen; 10000: kept unseen while objects "
                        "found again were compared once let go of)")
    p.add_argument("--renderer-first", type=int, default=3000,
                   help="first held-out renderer seed of the generators section (-1: no renderer scenes)")
    p.add_argument("--no-real-clips", action="store_true", help="generators section without the real clips")
    p.add_argument("--errors", action="store_true",
                   help="generators section: list each scene's false detections and missed events")
    p.add_argument("--real-data", default=str(Path(__file__).resolve().parents[2] / "shared" / "realdata"),
                   help="the real clips' folder (videos/, MANIFEST.tsv)")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n = 2 if args.quick else args.videos
    summary = {}
    if "speed" not in args.skip:
        summary["speed"] = speed(1 if args.quick else 2)
    if "detection" not in args.skip:
        summary["detection"] = detection(n, out)
    if "segmentation" not in args.skip:
        summary["segmentation"] = segmentation(2 if args.quick else 5)
    if "real" not in args.skip:
        summary["vtest"] = real_video(60 if args.quick else 300)
    if "generators" not in args.skip:
        summary["generators"] = generators(2 if args.quick else 8, Path(args.cache), Path(args.real_data),
                                           args.test_first, args.renderer_first, not args.no_real_clips,
                                           args.errors)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    print(f"\nfigures and summary in {out}/")


if __name__ == "__main__":
    main()
