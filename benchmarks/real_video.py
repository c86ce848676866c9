"""The video sections of ``bench_real.py`` (issue 23, items 5–7); each takes (data, quick) and
returns the number of failed goals it checks.

- ``video``: every real clip of ``videos/`` through the ``consequences`` and ``lab`` plugins
  (streaming, internal working resolution), each run in its own process from the file at the
  clip's own resolution: frames, frames per second by wall time and by process CPU time, the
  load average beside them, peak RSS, what was found, and for the lab the triplets with
  confidence ≥ 0.5 whose object is a vocabulary name that the clip's MANIFEST objects do not
  include (goal: none); goal ≥ 10 frames per CPU second at 960×540 and above.
- ``calibration``: reliability diagrams and expected calibration error (ECE) on held-out
  scenes (renderer seeds 3000 + i, synth2 test split) of the naming calibration, of the grasp
  triplets' calibration (renderer seeds 4500 + i as rendered and with tinted objects, synth2
  test; against the naming calibration's P as the lab used it before), and of the
  consequence scores, raw and calibrated (``consequences/calibrate.py``, fitted on the dev
  seeds; a detection is right when ``synth2.judge_detections`` says so), with what abstaining
  below 0.5 keeps.
- ``consequences``: per-kind precision and recall of the consequence detector, raw and as the
  plugin reports them (calibrated, abstaining below 0.5), on the synth2 held-out test split
  (MJPG and, when PyAV has libx264, H.264), on the project's renderer, and, per clip, on the
  real clips against the kinds their MANIFEST action implies.
"""
from __future__ import annotations

import csv
import tempfile
from pathlib import Path

import numpy as np

#: What the real clips show, in the six kinds, from their MANIFEST action (our reading of it):
#: cups lifted and shuffled = TRANSFER; blocks picked and placed = TRANSFER (and ASSEMBLE when
#: set against another); an open hand or typing moves no object.
REAL_KINDS = {"sam2_02_cups_shuffle.mp4": {"TRANSFER"}, "sam2_03_blocks.mp4": {"TRANSFER", "ASSEMBLE"},
              "mps_handlm_open_hand.mp4": set(), "mps_typing_laptop.mp4": set()}
VOCABULARY_WORDS = {"cup": "Cup", "cups": "Cup", "knife": "Knife", "plate": "Plate", "box": "Box",
                    "book": "Book", "cucumber": "Cucumber", "bread": "BreadA"}


def _manifest(data: Path) -> dict:
    with open(data / "MANIFEST.tsv", encoding="utf-8") as fh:
        return {row["file"]: row for row in csv.DictReader(fh, delimiter="\t")}


def _clips(data: Path):
    return sorted((data / "videos").glob("*.mp4")) if (data / "videos").is_dir() else []


def _measure(clip: str, pipeline: str, limit: int | None) -> dict:
    """Run one pipeline on one clip in a fresh process (so its peak memory is its own): frames,
    wall and CPU seconds, peak RSS, load average and what it found."""
    import json
    import subprocess
    import sys
    code = f"""
import json, os, resource, sys, time
from itertools import islice
from perception_plugins.video import open_video
clip, pipeline, limit = {clip!r}, {pipeline!r}, {limit!r}
src = [f.image for f in islice(open_video(clip), limit)] if limit else clip
if pipeline == 'lab':
    from perception_plugins.pipelines.training import default_lab_models
    from perception_plugins.pipelines.lab import cache_folder
    default_lab_models(0, cache=cache_folder({{}}, 'lab'))   # loaded before the clock (the plugin's cache)
    from perception_plugins.pipelines.lab import LabPipeline as P
else:
    from perception_plugins.consequences import ConsequencesPlugin as P
r0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
load0 = os.getloadavg()[0]
plugin = P()
c0, w0 = time.process_time(), time.perf_counter()
out = list(plugin.observe(src))
cpu, wall = time.process_time() - c0, time.perf_counter() - w0
run = getattr(plugin, 'last_run', None) or {{}}
print(json.dumps(dict(cpu=cpu + run.get('worker_cpu', 0.0), wall=wall, worker=bool(run.get('worker')),
                      rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      worker_rss_mb=run.get('worker_rss_mb', 0.0),
                      rss_before_mb=r0 / 1024, load=max(load0, os.getloadavg()[0]),
                      found=[[str(o), o.start, o.end, getattr(o, 'confidence', getattr(o, 'score', None)),
                              getattr(o, 'subject', None), getattr(o, 'patient', None)] for o in out])))
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    if res.returncode:
        raise RuntimeError(f"{pipeline} on {clip} failed: {res.stderr.strip().splitlines()[-1:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def video(data: Path, quick: bool) -> int:
    """Real clips end to end, each pipeline in its own process from the file at the clip's own
    resolution: fps (wall and CPU), peak memory, what is found."""
    from perception_plugins.video import open_video
    manifest = _manifest(data)
    failed = 0
    limit = 90 if quick else None
    print(f"{'clip':28s} {'size':>9s} {'frames':>6s} {'pipeline':>12s} {'fps wall':>8s} {'fps cpu':>8s} "
          f"{'load1':>5s} {'peak MB':>7s}  found")
    table = []
    slow = []
    for clip in _clips(data):
        v = open_video(clip)
        size = f"{v.size[0]}x{v.size[1]}"
        n = min(limit or 10**9, v.frame_count or 10**9)
        objects = manifest.get(f"videos/{clip.name}", {}).get("objects", "").lower()
        allowed = {name for word, name in VOCABULARY_WORDS.items() if word in objects}
        vocab = set(VOCABULARY_WORDS.values()) | {"BreadB"}
        for pipeline in ("consequences", "lab"):
            m = _measure(str(clip), pipeline, limit)
            found = m["found"]
            text = ("; ".join(f"{s}@{a}-{b}:{c:.2f}" for s, a, b, c, _, _ in found) or "nothing")
            peak = m["rss_mb"] + m.get("worker_rss_mb", 0.0)
            print(f"{clip.name:28s} {size:>9s} {n:6d} {pipeline:>12s} {n / m['wall']:8.1f} {n / m['cpu']:8.1f} "
                  f"{m['load']:5.1f} {peak:7.0f}  {text}")
            if pipeline == "lab":
                table.append(f"TABLE23\tlab fps {clip.name}\t{n / m['wall']:.1f}\t{n / m['cpu']:.1f}\t{m['load']:.1f}"
                             + ("\t(consequence stream in a second process)" if m.get("worker") else ""))
            if v.size[0] * v.size[1] >= 960 * 540 and n / m["cpu"] < 10:
                slow.append(f"{clip.name} {pipeline}")
            if pipeline == "lab":
                wrong = [f for f in found if f[3] >= 0.5 and any(e in vocab and e not in allowed for e in f[4:6])]
                if wrong:
                    failed += 1
                    print(f"{'':28s} FAIL: {len(wrong)} wrong triplet(s) with confidence >= 0.5")
    for line in table:
        print(line)
    if slow:
        failed += 1
        print(f"FAIL: under 10 frames per CPU second at >= 960x540: {', '.join(slow)}")
    print("(fps: frames / seconds from the file, models loaded before the clock; cpu = process CPU time, which "
          "a shared machine's load does not inflate — the goal is checked on it; wall fps is CPU fps only when "
          "load1 < the number of cores; the lab's CPU includes its consequence worker's when one ran "
          "(workers=auto: a core idle); peak MB = the process's peak RSS (plus the worker's), libraries and models "
          "included; TABLE23 = clip, wall fps, frames per CPU second, load1 (the higher of before and after); "
          "the consequences plugin reports calibrated scores and abstains below 0.5)")
    return failed


def _ece(p, y, bins: int = 10):
    from perception_plugins.pipelines.calibrate import reliability
    return reliability(np.asarray(p, float), np.asarray(y, bool), bins)


def _print_reliability(title: str, p, y) -> float:
    ece, rows = _ece(p, y)
    print(f"{title}: n={len(y)}, right={int(np.sum(y))}, ECE={ece:.3f}")
    print(f"  {'bin':>5s} {'mean p':>7s} {'accuracy':>8s} {'n':>5s}")
    for lo, conf, acc, n in rows:
        print(f"  {lo:5.1f} {conf:7.2f} {acc:8.2f} {n:5d}  " + "#" * round(20 * acc))
    return ece


def calibration(data: Path, quick: bool) -> int:
    """Reliability diagrams and ECE on held-out scenes."""
    from perception_plugins.pipelines.calibrate import naming_examples
    from perception_plugins.pipelines.confidence import naming_calibration
    from perception_plugins.pipelines.lab import cache_folder
    from perception_plugins.pipelines.training import default_lab_models
    from perception_plugins.synth2 import split_seeds
    models = default_lab_models(0, cache=cache_folder({}, "lab"))
    cal = naming_calibration()
    x, y, _ = naming_examples(models, [3000] if quick else [3000, 3001], split_seeds("test", 1 if quick else 2))
    p = cal(x[:, 0], x[:, 1])
    ece = _print_reliability("object naming (held out: renderer seeds 3000.., synth2 test)", p, y)
    named = p >= 0.5
    print(f"  named (p >= 0.5): {int(named.sum())}, of which right {int(y[named].sum())}; "
          f"abstained: {int((~named).sum())}, of which a right name was withheld {int(y[~named].sum())}")
    gece = _grasp_reliability(models, cal, quick)
    from perception_plugins.consequences.calibrate import (
        consequence_calibration,
        consequence_examples,
    )
    from perception_plugins.synth2 import KINDS
    ccal = consequence_calibration()
    seeds = 1 if quick else 3
    kinds, raw, spans, right, source, churn = consequence_examples(split_seeds("test", seeds),
                                                                   range(3000, 3000 + seeds), with_churn=True)
    print(f"consequence scores, held out (synth2 test seeds 5000.., renderer seeds 3000..; fitted on the dev "
          f"seeds: {ccal.provenance.get('examples', '?')} detections)")
    _print_reliability("  raw detector scores", raw, right)
    # with the tracker's churn when each was settled (the cap outside the fit's support, as the
    # plugin applies it; the generators keep every object in view, so no border flag is set)
    p = np.array([float(ccal(k, s, n, ch)) for k, s, n, ch in zip(kinds, raw, spans, churn)])
    cece = _print_reliability("  calibrated (with the churn cap)", p, right)
    kept = p >= 0.5
    print(f"  reported (p >= 0.5): {int(kept.sum())} of {len(p)}, right {int(right[kept].sum())} "
          f"(precision {right[kept].mean() if kept.any() else float('nan'):.2f} against "
          f"{right.mean() if len(right) else float('nan'):.2f} for all); abstained {int((~kept).sum())}, "
          f"of which right {int(right[~kept].sum())}")
    for src in ("synth2", "renderer"):
        sel = source == src
        if sel.any():
            e, _ = _ece(p[sel], right[sel])
            print(f"  ECE on {src} alone: {e:.3f} (n={int(sel.sum())})")
    print("  per kind (n, right, mean calibrated p): " + ", ".join(
        f"{k} {int((kinds == k).sum())}/{int(right[kinds == k].sum())}/"
        f"{p[kinds == k].mean() if (kinds == k).any() else float('nan'):.2f}" for k in KINDS))
    return int(ece > 0.15) + int(cece > 0.15) + int(gece > 0.15)


def _grasp_reliability(models, naming, quick: bool) -> float:
    """The grasp triplets' calibration on held-out episodes (``calibrate.GRASP_HELD_OUT``: renderer
    seeds 4500.., as rendered and tinted, synth2 test), against the naming calibration's P as the
    lab gave it before (naming P x holding x agreement)."""
    from perception_plugins.pipelines.calibrate import (
        GRASP_HELD_OUT,
        grasp_examples,
        grasp_scenes,
    )
    from perception_plugins.pipelines.confidence import grasp_calibration
    gcal = grasp_calibration()
    kitchen, other, split = GRASP_HELD_OUT
    scenes = grasp_scenes(kitchen[:8] if quick else kitchen, other[:1] if quick else other, split, 2 if quick else 6)
    with tempfile.TemporaryDirectory(prefix="bench-grasp-") as tmp:
        x, y, src, cand = grasp_examples(models, scenes, tmp)
    agrees = cand != ""
    p = np.where(agrees, gcal(*x.T), 0.0)
    before = np.where(agrees, naming(x[:, 0], x[:, 1]) * x[:, 2] * x[:, 3], 0.0)
    print(f"grasp triplets (held out: {len(scenes)} episodes, renderer {kitchen.start}.. as rendered and tinted, "
          f"synth2 {split}; fitted on {gcal.provenance.get('examples', '?')} grasps of other seeds)")
    _print_reliability("  before: naming calibration x holding x agreement", before, y)
    gece = _print_reliability("  grasp calibration", p, y)
    for s_ in ("synth", "tinted", "synth2"):
        sel = src == s_
        if sel.any():
            print(f"  {s_}: n={int(sel.sum())}, right={int(y[sel].sum())}, named (p >= 0.5) {int((p[sel] >= 0.5).sum())} "
                  f"of which right {int(y[sel & (p >= 0.5)].sum())}; before: named {int((before[sel] >= 0.5).sum())} "
                  f"of which right {int(y[sel & (before >= 0.5)].sum())}")
    return gece


def _streamed(source):
    """(detections, stats) of ``stream_consequences`` on ``source``: the stats hold the churn and
    border flag of each detection, which the calibration caps P with (as the plugin does)."""
    from perception_plugins.consequences import stream_consequences
    stats: dict = {}
    return list(stream_consequences(source, stats=stats)), stats


def _reported(dets, stats):
    """The detections as the plugin reports them: calibrated with the tracker's churn and the
    border flags, those under 0.5 left out."""
    from perception_plugins.consequences.calibrate import calibrated
    return list(calibrated(dets, min_confidence=0.5, churn=stats["churn"], border=stats["border"]))


def _synth2_runs(split: str, n: int, codec: str):
    """(events, detections, stats) of every synth2 scene of ``split`` (n seeds × 6 kinds), via a file."""
    from perception_plugins.synth2 import KINDS, make_scene, split_seeds, write_scene
    with tempfile.TemporaryDirectory() as tmp:
        for seed in split_seeds(split, n):
            for kind in KINDS:
                s = make_scene(kind, seed)
                path = write_scene(s, Path(tmp) / f"{kind}_{seed}.{'avi' if codec == 'mjpg' else 'mp4'}", codec)
                yield (s.events, *_streamed(str(path)))


def _pr_table(title: str, runs) -> dict:
    from perception_plugins.synth2 import score_runs
    print(f"{title}")
    print(f"  {'kind':9s} {'hits':>4s} {'false':>5s} {'missed':>6s} {'precision':>9s} {'recall':>6s}")
    out = {}
    for k, (h, fa, m, prec, rec) in score_runs(runs).items():
        out[k] = (prec, rec)
        print(f"  {k:9s} {h:4d} {fa:5d} {m:6d} {prec:9.2f} {rec:6.2f}")
    return out


def consequences(data: Path, quick: bool) -> int:
    """Per-kind precision and recall per generator (held-out seeds) and on the real clips."""
    from perception_plugins.synth import render_scene
    from perception_plugins.synth2 import GTEvent, h264_available
    n = 2 if quick else 5
    failed = 0

    def both(title, runs):
        """The raw detections' table, then the plugin's (calibrated with churn and border caps,
        abstaining below 0.5)."""
        runs = list(runs)
        _pr_table(f"{title}: raw detections", [(events, dets) for events, dets, _ in runs])
        return _pr_table(f"{title}: as reported (calibrated p >= 0.5)",
                         [(events, _reported(dets, stats)) for events, dets, stats in runs])
    res = both(f"synth2 test split (seeds 5000..{5000 + n - 1}, MJPG)", _synth2_runs("test", n, "mjpg"))
    failed += sum(1 for p, r in res.values() if not (p >= 0.8 and r >= 0.8))
    if h264_available():
        both(f"synth2 test split (seeds 5000..{5000 + n - 1}, H.264 crf 26)", _synth2_runs("test", n, "h264"))
    else:
        print("synth2 H.264: skipped (PyAV with libx264 not installed; the local OpenCV cannot write H.264)")

    def synth_runs():
        for seed in range(3000, 3000 + n):
            for kind in ("divide", "assemble", "create", "consume", "transfer", "deform"):
                r = render_scene(kind, seed=seed)
                events = [GTEvent(e.kind, e.objects, e.start, e.end) for e in r.truth.events]
                yield (events, *_streamed(list(r.frames)))
    both(f"project renderer (perception_plugins.synth, seeds 3000..{3000 + n - 1})", synth_runs())
    print("real clips (clip level: the kinds the MANIFEST action implies, see REAL_KINDS)")
    for clip in _clips(data):
        want = REAL_KINDS.get(clip.name)
        if want is None:
            continue
        raw, stats = _streamed(str(clip))
        for label, dets in (("raw", raw), ("reported", _reported(raw, stats))):
            kinds = sorted({d.kind.value for d in dets})
            right = [d for d in dets if d.kind.value in want]
            prec = len(right) / len(dets) if dets else float("nan")
            rec = len(want & set(kinds)) / len(want) if want else float("nan")
            print(f"  {clip.name:28s} {label:8s} expected {sorted(want) or 'nothing'}; found {len(dets)}: {kinds}; "
                  f"precision {prec:.2f}, kinds recalled {rec:.2f}")
    return failed


SECTIONS = {"video": video, "calibration": calibration, "consequences": consequences}
