"""Hand detection on the four labelled photograph sets at once (issue 23): the development photographs
(``../shared/realdata`` + ``realdata_extra``), held-out sets 1, 2 and 3 (``benchmarks/realdata_heldout.tsv``,
``realdata_heldout2.tsv``, ``realdata_heldout3.tsv``; all seen and now development data). Held-out set 4 is never
read here.

    python benchmarks/hands_sets.py [--data ../shared/realdata] [--sets dev h1 h2 h3] [--out FILE.json]
                                    [--passes ...] [--cache FILE.pickle]

Prints per set and per source: hands found / labelled, precision and recall (count match, as
``bench_real.py``: ``realhands.evaluate``), and the detector's CPU seconds a photograph (``time.process_time``:
all of MediaPipe's threads, so not inflated by other users' load as wall time is). ``--out`` writes every
image's hands (box, view, votes, score, side) as JSON, for looking at each false and missed hand. Photos are read
as ``mirror hands`` reads them (``images.read_photo``: a JPEG over the pixel limit decoded smaller, its hands mapped
back to the original's pixels).

``--cache FILE``: every MediaPipe model call (palm detector + keypoints, keypoint model on a crop, body pose) is
kept in FILE keyed by the exact input pixels, so a run after a change to the rules that combine them calls the
models only for inputs never seen before: the hands are the same as without the cache, but the CPU seconds printed
are then those of the rules (and of the new calls) only.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

DEFAULT_DATA = HERE.parent.parent / "shared" / "realdata"
#: set name → (image folder beside the data folder or None for the data folder itself, label file or None
#: for its MANIFEST.tsv)
SETS = {"dev": [(None, None), ("realdata_extra", HERE / "realdata_extra.tsv")],
        "h1": [("realdata_heldout", HERE / "realdata_heldout.tsv")],
        "h2": [("realdata_heldout2", HERE / "realdata_heldout2.tsv")],
        "h3": [("realdata_heldout3", HERE / "realdata_heldout3.tsv")]}


def set_items(data: Path, name: str):
    """[(label, image path)] of one set (images present only; semi-synthetic files left out)."""
    from perception_plugins.realhands.evaluate import read_manifest
    out = []
    for folder, labels in SETS[name]:
        root = data if folder is None else data.parent / folder
        if labels is not None and not labels.is_file():
            continue
        for label in read_manifest(root, labels):
            if "semi-synthetic" not in label.source and (root / label.file).is_file():
                out.append((label, root / label.file))
    return out


class CallCache:
    """MediaPipe model calls kept by their input's exact bytes (``--cache``): a wrapper for each model that calls
    the real one (built on first need) only for an input it has not seen. Stored as a pickle in ``path``."""

    def __init__(self, path: Path):
        import pickle
        self.path = Path(path)
        self.calls: dict = pickle.loads(self.path.read_bytes()) if self.path.is_file() else {}
        self.misses = self.saved = 0

    def key(self, kind: str, arr) -> tuple:
        import hashlib
        return kind, arr.shape, hashlib.blake2b(memoryview(arr.tobytes()), digest_size=16).hexdigest()

    def wrap(self, kind: str, make):
        cache, model = self, []

        class Cached:
            calls = 0

            def __call__(self, arr):
                import numpy as np
                k = cache.key(kind, np.ascontiguousarray(arr))
                if k not in cache.calls:
                    if not model:
                        model.append(make())
                    cache.calls[k] = model[0](arr)
                    cache.misses += 1
                self.calls += 1
                return cache.calls[k]

            def persons(self, rgb, max_persons=4, *, visible=0.5):
                from perception_plugins.realhands.landmarker import PoseLandmarker
                return PoseLandmarker.persons(self, rgb, max_persons, visible=visible)
        return Cached()

    def detector(self, passes):
        from perception_plugins.realhands import HandDetector
        from perception_plugins.realhands.landmarker import (
            CropLandmarker,
            Landmarker,
            PoseLandmarker,
        )
        return HandDetector(passes, landmarker=self.wrap("hands", Landmarker),
                            crop_landmarker=self.wrap("crop", CropLandmarker),
                            pose_landmarker=self.wrap("pose", PoseLandmarker))

    def save(self) -> None:
        import pickle

        from reasoner.fileio import atomic_write
        if self.misses > self.saved:
            self.saved = self.misses
            atomic_write(self.path, pickle.dumps(self.calls, protocol=pickle.HIGHEST_PROTOCOL))


def detect_photo(detector, path: Path):
    """(hands in the original's pixels, CPU seconds of the detector) of one photo, read as ``mirror hands`` does."""
    from perception_plugins.realhands.images import read_photo
    image, scale = read_photo(path)
    t = time.process_time()
    hands = detector.detect(image)
    cpu = time.process_time() - t
    return (hands if scale == (1.0, 1.0) else tuple(h.scaled(*scale) for h in hands)), cpu


def hand_record(hand) -> dict:
    return {"box": list(hand.box), "view": hand.view, "votes": hand.votes, "score": round(hand.score, 3),
            "side": hand.side.value, "side_from": hand.side_from, "size": int(hand.size), "keypoints": hand.keypoints is not None}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--sets", nargs="*", choices=sorted(SETS), default=sorted(SETS))
    ap.add_argument("--passes", nargs="*", default=None, help="detector passes (default: DEFAULT_PASSES)")
    ap.add_argument("--out", type=Path, help="write every image's hands as JSON here")
    ap.add_argument("--cache", type=Path, help="keep MediaPipe's model calls in this file (see the module doc)")
    args = ap.parse_args()
    from perception_plugins.realhands import DEFAULT_PASSES, HandDetector
    passes = tuple(args.passes) if args.passes else DEFAULT_PASSES
    cache = CallCache(args.cache) if args.cache else None
    detector = cache.detector(passes) if cache else HandDetector(passes)
    records = {}
    print(f"{'set':4s} {'source':44s} {'photos':>6s} {'found':>6s} {'labelled':>8s} {'false':>5s} "
          f"{'precision':>9s} {'recall':>7s} {'CPU s/photo':>11s}")
    models = [m for m in (detector.landmarker, detector.crop_landmarker, detector.pose_landmarker) if m is not None]
    for name in args.sets:
        per = {}
        calls0 = [m.calls for m in models]
        for label, path in set_items(args.data, name):
            hands, cpu = detect_photo(detector, path)
            records[f"{name}:{label.file}"] = {"labelled": label.hands, "cpu": round(cpu, 3),
                                               "hands": [hand_record(h) for h in hands]}
            p = per.setdefault(label.source, [0, 0, 0, 0, 0.0])
            p[0] += 1
            p[1] += len(hands)
            p[2] += label.hands
            p[3] += min(len(hands), label.hands)
            p[4] += cpu
        rows = sorted(per.items()) + [("ALL", [sum(v[i] for v in per.values()) for i in range(5)])]
        for source, (n, found, labelled, tp, cpu) in rows:
            prec = f"{100 * tp / found:5.1f}%" if found else "  n/a"
            rec = f"{100 * tp / labelled:5.1f}%" if labelled else "  n/a"
            print(f"{name:4s} {source[:44]:44s} {n:6d} {found:6d} {labelled:8d} {found - tp:5d} {prec:>9s} "
                  f"{rec:>7s} {cpu / max(n, 1):11.2f}", flush=True)
        n_photos = max(sum(v[0] for v in per.values()), 1)
        print(f"{name:4s} model calls a photo (palm+keypoints, keypoints on a crop, body pose): " + ", ".join(
            f"{(m.calls - c) / n_photos:.1f}" for m, c in zip(models, calls0)), flush=True)
        if cache is not None:
            cache.save()
    if cache is not None:
        print(f"model calls not in the cache: {cache.misses}")
    if args.out:
        from reasoner.fileio import atomic_write
        atomic_write(args.out, json.dumps(records, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
