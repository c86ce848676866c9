"""The video sections of ``bench_real.py`` (issue 23, items 5–7); each takes (data, quick) and
returns the number of failed goals it checks.

- ``video``: every real clip of ``videos/`` through ``mirror observe consequences`` and
  ``mirror observe lab`` (streaming, internal working resolution) at its own resolution: frames,
  frames per second by wall time and by process CPU time, the load average beside them, peak
  memory, what was found, and for the lab the triplets with confidence ≥ 0.5 whose object is a
  vocabulary name that the clip's MANIFEST objects do not include (goal: none).
- ``calibration``: the naming calibration's reliability diagram and expected calibration error
  (ECE) on held-out scenes (renderer seeds 3000 + i, synth2 test split), and the ECE of the
  consequence detector's raw scores (a detection is right when it hits an event of its kind).
- ``consequences``: per-kind precision and recall of the consequence detector on the synth2
  held-out test split (MJPG and, when PyAV has libx264, H.264), on the project's renderer, and,
  per clip, on the real clips against the kinds their MANIFEST action implies.
"""
from __future__ import annotations

import csv
import os
import resource
import tempfile
import time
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


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def video(data: Path, quick: bool) -> int:
    """Real clips end to end: fps (wall and CPU) at native resolution, memory, what is found."""
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.pipelines.lab import LabPipeline
    from perception_plugins.video import open_video
    manifest = _manifest(data)
    failed = 0
    limit = 90 if quick else None
    print(f"{'clip':28s} {'size':>9s} {'frames':>6s} {'pipeline':>12s} {'fps wall':>8s} {'fps cpu':>8s} "
          f"{'load1':>5s} {'peak MB':>7s}  found")
    for clip in _clips(data):
        v = open_video(clip)
        size = f"{v.size[0]}x{v.size[1]}"
        frames = [f.image for f in v] if limit else None
        src = frames[:limit] if limit else str(clip)
        st: dict = {}
        found = list(stream_consequences(src, stats=st))
        print(f"{clip.name:28s} {size:>9s} {st['frames']:6d} {'consequences':>12s} "
              f"{st['frames'] / st['wall_seconds']:8.1f} {st['frames'] / st['cpu_seconds']:8.1f} "
              f"{os.getloadavg()[0]:5.1f} {_rss_mb():7.0f}  "
              + (", ".join(f"{c}@{c.start}-{c.end}:{c.score:.2f}" for c in found) or "nothing"))
        c0, w0 = time.process_time(), time.perf_counter()
        triplets = list(LabPipeline().observe(src))
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        n = st["frames"]
        objects = manifest.get(f"videos/{clip.name}", {}).get("objects", "").lower()
        allowed = {name for word, name in VOCABULARY_WORDS.items() if word in objects}
        vocab = set(VOCABULARY_WORDS.values()) | {"BreadB"}
        wrong = [t for t in triplets if t.confidence >= 0.5 and
                 any(e in vocab and e not in allowed for e in (t.subject, t.patient))]
        print(f"{'':28s} {'':>9s} {n:6d} {'lab':>12s} {n / wall:8.1f} {n / cpu:8.1f} "
              f"{os.getloadavg()[0]:5.1f} {_rss_mb():7.0f}  "
              + ("; ".join(f"{t.subject} {t.action} {t.patient}@{t.start}:{t.confidence:.2f}" for t in triplets)
                 or "no triplet"))
        if wrong:
            failed += 1
            print(f"{'':28s} FAIL: {len(wrong)} wrong triplet(s) with confidence >= 0.5")
    print("(fps: frames / seconds of the whole pipeline from the file; cpu = process CPU time, which a "
          "shared machine's load does not inflate; the lab reads the video once more for its consequences)")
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
    from perception_plugins.pipelines.training import default_lab_models
    from perception_plugins.synth2 import split_seeds
    models = default_lab_models(0, cache=os.environ.get("MIRROR_CACHE", ".mirror-cache"))
    cal = naming_calibration()
    x, y, _ = naming_examples(models, [3000] if quick else [3000, 3001], split_seeds("test", 1 if quick else 2))
    p = cal(x[:, 0], x[:, 1])
    ece = _print_reliability("object naming (held out: renderer seeds 3000.., synth2 test)", p, y)
    named = p >= 0.5
    print(f"  named (p >= 0.5): {int(named.sum())}, of which right {int(y[named].sum())}; "
          f"abstained: {int((~named).sum())}, of which a right name was withheld {int(y[~named].sum())}")
    ps, ys = [], []
    for scene, dets in _synth2_runs("test", 1 if quick else 3, "mjpg"):
        for d in dets:
            ps.append(d.score)
            ys.append(_hits(scene, d))
    cece = _print_reliability("consequence scores (synth2 test, raw detector scores)", ps, ys)
    return int(ece > 0.15) + int(cece > 0.15)


def _hits(scene_events, d) -> bool:
    k = d.kind.value
    return any(e.kind == k and d.start <= e.end + 8 and d.end >= e.start - 8 for e in scene_events)


def _synth2_runs(split: str, n: int, codec: str):
    """(events, detections) of every synth2 scene of ``split`` (n seeds × 6 kinds), via a file."""
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.synth2 import KINDS, make_scene, split_seeds, write_scene
    with tempfile.TemporaryDirectory() as tmp:
        for seed in split_seeds(split, n):
            for kind in KINDS:
                s = make_scene(kind, seed)
                path = write_scene(s, Path(tmp) / f"{kind}_{seed}.{'avi' if codec == 'mjpg' else 'mp4'}", codec)
                yield s.events, list(stream_consequences(str(path)))


def _pr_table(title: str, runs) -> dict:
    from perception_plugins.synth2 import KINDS, score_scene
    tot = {k: [0, 0, 0] for k in KINDS}
    for events, dets in runs:
        for k, v in score_scene(events, dets).items():
            for i in range(3):
                tot[k][i] += v[i]
    print(f"{title}")
    print(f"  {'kind':9s} {'hits':>4s} {'false':>5s} {'missed':>6s} {'precision':>9s} {'recall':>6s}")
    out = {}
    for k, (h, fa, m) in tot.items():
        prec = h / (h + fa) if h + fa else float("nan")
        rec = h / (h + m) if h + m else float("nan")
        out[k] = (prec, rec)
        print(f"  {k:9s} {h:4d} {fa:5d} {m:6d} {prec:9.2f} {rec:6.2f}")
    return out


def consequences(data: Path, quick: bool) -> int:
    """Per-kind precision and recall per generator (held-out seeds) and on the real clips."""
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.synth import render_scene
    from perception_plugins.synth2 import GTEvent, h264_available
    n = 2 if quick else 5
    failed = 0
    res = _pr_table(f"synth2 test split (seeds 5000..{5000 + n - 1}, MJPG)", _synth2_runs("test", n, "mjpg"))
    failed += sum(1 for p, r in res.values() if not (p >= 0.8 and r >= 0.8))
    if h264_available():
        _pr_table(f"synth2 test split (seeds 5000..{5000 + n - 1}, H.264 crf 26)", _synth2_runs("test", n, "h264"))
    else:
        print("synth2 H.264: skipped (PyAV with libx264 not installed; the local OpenCV cannot write H.264)")

    def synth_runs():
        for seed in range(3000, 3000 + n):
            for kind in ("divide", "assemble", "create", "consume", "transfer", "deform"):
                r = render_scene(kind, seed=seed)
                events = [GTEvent(e.kind, e.objects, e.start, e.end) for e in r.truth.events]
                yield events, list(stream_consequences(list(r.frames)))
    _pr_table(f"project renderer (perception_plugins.synth, seeds 3000..{3000 + n - 1})", synth_runs())
    print("real clips (clip level: the kinds the MANIFEST action implies, see REAL_KINDS)")
    for clip in _clips(data):
        want = REAL_KINDS.get(clip.name)
        if want is None:
            continue
        dets = list(stream_consequences(str(clip)))
        kinds = sorted({d.kind.value for d in dets})
        right = [d for d in dets if d.kind.value in want]
        prec = len(right) / len(dets) if dets else float("nan")
        rec = len(want & set(kinds)) / len(want) if want else float("nan")
        print(f"  {clip.name:28s} expected {sorted(want) or 'nothing'}; found {len(dets)}: {kinds}; "
              f"precision {prec:.2f}, kinds recalled {rec:.2f}")
    return failed


SECTIONS = {"video": video, "calibration": calibration, "consequences": consequences}
