"""Honest confidence for the lab pipeline (issue 23, item 6): working-resolution frames kept
compressed (lossless), lazily computed object maps, calibrated object naming and abstention.

An object is named only when the colour kNN's calibrated probability that the name is right
is at least one half; otherwise it is ``unknown_<id>_<colour>_<shape>``: the tracker's id (or
the grasp's) and a description read from its pixels (the dominant hue's name, or white / grey /
black, and round / square / long / irregular from its outline). The probability is a logistic
function of the Hellinger distance to the nearest example, fitted on held-out data by
``perception_plugins.pipelines.calibrate`` and stored in ``naming_calibration.json`` beside
this module (with its provenance); a triplet's confidence is its event confidence times the
naming probability of its objects, so a triplet about an ``unknown_`` object (an abstention)
keeps a low confidence.
"""
from __future__ import annotations

import json
import warnings
from collections import Counter
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.fileio import read_text
from reasoner.observations import RobotGrasp, Triplet

from ..consequences.pipeline import Progress, scaled_frame, working_scale
from ..objects.colour_knn import object_map
from ..tracking.colour import bin_image, mask_histogram, n_bins
from ..video import open_video

__all__ = [
    "CALIBRATION_PATH",
    "LazyObjectMaps",
    "NamingCalibration",
    "ObjectViews",
    "WorkingFrames",
    "describe",
    "honest_triplets",
    "name_votes",
    "naming_calibration",
    "object_names",
    "read_working_frames",
]

CALIBRATION_PATH = Path(__file__).with_name("naming_calibration.json")


class WorkingFrames:
    """Frames at working resolution, PNG-compressed in memory (lossless: the pipeline sees exactly
    the downscaled frames), decoded on access: a sequence (``len``, indexing, iteration) of BGR arrays."""

    def __init__(self, level: int = 1):
        self._packed: list[bytes] = []
        self.level = level
        self.scale = 1.0
        self.size: tuple[int, int] | None = None

    def append(self, image: np.ndarray) -> None:
        ok, buf = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, self.level])
        if not ok:
            raise PerceptionError("lab: cannot compress a frame")
        self._packed.append(buf.tobytes())
        self.size = (int(image.shape[1]), int(image.shape[0]))

    def __len__(self) -> int:
        return len(self._packed)

    def __getitem__(self, t: int) -> np.ndarray:
        return _decode(self._packed[t])

    def __iter__(self):
        return (_decode(b) for b in self._packed)

    @property
    def nbytes(self) -> int:
        return sum(len(b) for b in self._packed)


def _decode(b: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(b, np.uint8), cv2.IMREAD_COLOR)


def read_working_frames(source, work_pixels: int | None, max_frames: int = 5400,
                        progress: bool = False) -> WorkingFrames:
    """Read ``source`` once, downscaling frames above ``work_pixels`` pixels (INTER_AREA); at most
    ``max_frames`` are kept (a warning says where a longer video was cut)."""
    video = open_video(source)
    scale = working_scale(video.size, work_pixels)
    out = WorkingFrames()
    out.scale = scale
    bar = Progress(video.frame_count, "lab: reading", force=progress)
    for frame in video:
        if len(out) >= max_frames:
            warnings.warn(f"lab: {video.source}: only the first {max_frames} frames are analysed", RuntimeWarning,
                          stacklevel=2)
            break
        out.append(scaled_frame(frame, scale).image)
        bar.update(len(out))
    bar.done()
    if not len(out):
        raise PerceptionError("lab: the video has no frames", source=video.source)
    return out


class LazyObjectMaps:
    """``object_map`` of frame t, computed when first asked for (a few hundred frames are kept)."""

    def __init__(self, frames, recogniser, only=None, keep: int = 256):
        self.frames, self.recogniser, self.only = frames, recogniser, only
        self._get = lru_cache(maxsize=keep)(self._compute)

    def _compute(self, t: int) -> np.ndarray:
        return object_map(self.frames[t], self.recogniser, only=self.only)

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, t: int) -> np.ndarray:
        return self._get(int(t))


# --------------------------------------------------------------------------- descriptions

_HUES = ((10, "red"), (22, "orange"), (34, "yellow"), (85, "green"), (100, "cyan"), (130, "blue"),
         (160, "purple"), (180, "red"))


def describe(image: np.ndarray, mask: np.ndarray) -> str:
    """``<colour>_<shape>`` of the pixels under ``mask``: the median hue's name (white, grey or
    black when unsaturated) and round / square / long / irregular from the outline."""
    if not mask.any():
        return "unseen"
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)[mask]
    h, s, v = (float(np.median(hsv[:, i])) for i in range(3))
    if s < 50:
        colour = "white" if v > 180 else "black" if v < 60 else "grey"
    else:
        colour = next(name for top, name in _HUES if h < top)
    m = mask.astype(np.uint8)
    cs, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    c = max(cs, key=cv2.contourArea)
    area, perim = cv2.contourArea(c), cv2.arcLength(c, True)
    (_, (w, hh), _) = cv2.minAreaRect(c)
    elong = max(w, hh) / max(1.0, min(w, hh))
    compact = 4 * np.pi * area / max(perim * perim, 1e-9)
    if elong >= 2.2:
        shape = "long"
    elif compact >= 0.8:
        shape = "round"
    elif area >= 0.8 * w * hh:
        shape = "square"
    else:
        shape = "irregular"
    return f"{colour}_{shape}"


# --------------------------------------------------------------------------- calibration

class NamingCalibration:
    """P(name right | d, share) = 1 / (1 + exp(−(a + b·d + c·share))): ``d`` the Hellinger
    distance of the name's votes to their nearest examples (median), ``share`` the name's share
    of the votes (1 for a single view); fitted on held-out data."""

    def __init__(self, a: float, b: float, c: float = 0.0, provenance: dict | None = None):
        self.a, self.b, self.c, self.provenance = float(a), float(b), float(c), provenance or {}

    def __call__(self, distance, share=1.0) -> np.ndarray:
        z = self.a + self.b * np.asarray(distance, float) + self.c * np.asarray(share, float)
        return 1.0 / (1.0 + np.exp(-z))

    def to_json(self) -> str:
        return json.dumps({"a": self.a, "b": self.b, "c": self.c, "provenance": self.provenance}, indent=1)

    @classmethod
    def load(cls, path=CALIBRATION_PATH) -> NamingCalibration:
        try:
            data = json.loads(read_text(path))
            return cls(data["a"], data["b"], data.get("c", 0.0), data.get("provenance"))
        except (KeyError, TypeError, ValueError) as exc:
            raise PerceptionError(f"naming calibration is malformed: {exc}", source=str(path)) from None


@lru_cache(maxsize=1)
def naming_calibration() -> NamingCalibration:
    """The stored calibration (an error naming the file and the command that makes it if absent)."""
    if not CALIBRATION_PATH.exists():
        raise PerceptionError("the naming calibration is missing: run python -m perception_plugins.pipelines.calibrate",
                              source=str(CALIBRATION_PATH))
    return NamingCalibration.load()


class ObjectViews:
    """What the lab keeps of each tracked object: colour histograms of some of its frames (every
    second one, thinned to at most ``cap``) and its largest mask (for the description)."""

    def __init__(self, cap: int = 300):
        self.hists: dict[str, list] = {}
        self.masks: dict[str, tuple[float, np.ndarray]] = {}
        self.cap = cap

    def __call__(self, tf, image=None) -> None:
        if tf.index % 2:
            return
        for o in tf.objects:
            if o.missing or o.segment_hist is None:
                continue
            hs = self.hists.setdefault(o.id, [])
            hs.append(np.asarray(o.hist, np.float32))
            if len(hs) > self.cap:
                del hs[::2]
            if o.area > self.masks.get(o.id, (0.0, None))[0]:
                self.masks[o.id] = (float(o.area), o.mask)


def name_votes(hists, models) -> tuple[str | None, float, float]:
    """(majority name, median distance of its votes, its share of the votes) of an object's views."""
    res = models.objects.recognise(np.stack(hists))
    votes = Counter(n for n, _ in res if n)
    if not votes:
        return None, float(np.median([d for _, d in res])), 0.0
    name, k = votes.most_common(1)[0]
    return name, float(np.median([dist for n, dist in res if n == name])), k / len(res)


def object_names(seen: ObjectViews, models, calibration: NamingCalibration | None = None) -> dict:
    """id -> (name, P(name right)) for tracked objects: the kNN's majority name over the kept
    views with the median distance of its votes; below one half the name is
    ``unknown_<id>_<description>`` (an abstention: its confidence stays the low P)."""
    cal = calibration or naming_calibration()
    out = {}
    for oid, hists in sorted(seen.hists.items()):
        name, d, share = name_votes(hists, models)
        p = float(cal(d, share)) if name is not None else 0.0
        if name is not None and p >= 0.5:
            out[oid] = (name, p)
        else:
            out[oid] = (f"unknown_{oid}_{_describe_hist(np.mean(hists, axis=0), seen.masks[oid][1])}", p)
    return out


def _describe_hist(hist: np.ndarray, mask: np.ndarray) -> str:
    """A description from a colour histogram (8×8×4 HSV bins) and a mask (shape only)."""
    from ..tracking.colour import HSV_BINS
    h, s, v = HSV_BINS
    hs = np.asarray(hist).reshape(h, s, v, -1).sum(axis=3)
    hh, ss, vv = np.unravel_index(int(np.argmax(hs)), hs.shape)
    img = np.zeros((1, 1, 3), np.uint8)
    img[0, 0] = ((hh + 0.5) * 180 / h, (ss + 0.5) * 256 / s, (vv + 0.5) * 256 / v)
    bgr = cv2.cvtColor(img, cv2.COLOR_HSV2BGR)
    patch = np.broadcast_to(bgr, mask.shape + (3,)).copy()
    return describe(patch, mask)


def honest_triplets(triplets, models, frames, result, calibration: NamingCalibration | None = None) -> list[Triplet]:
    """The lab triplets with calibrated confidence: each hand event's object is recognised again
    from its own pixels (the component of its class nearest the palm, at the event's frame); its
    confidence is the naming probability times the grasp CNN's probability that the hand holds
    (not Rest) over the grasp's first frames; a name below P = ½ becomes
    ``unknown_g<frame>_<description>`` (the same for its Ungrasp)."""
    cal = calibration or naming_calibration()
    names = models.objects.classes
    nb = n_bins(False)
    renamed: dict[tuple, tuple[str, float]] = {}
    for hand, obj, start, _end in result.get("held", ()):
        obs = result["tracks"][hand][start]
        if obj not in names or obs is None:
            continue
        img = frames[start]
        omap = object_map(img, models.objects)
        comp = _component_near(omap == names.index(obj), obs.centre)
        if comp is None:
            renamed[(hand.value, obj, start)] = (f"unknown_g{start}_unseen", 0.0)
            continue
        (_, d), = models.objects.recognise(mask_histogram(bin_image(img), comp, nb)[None])
        p = float(cal(d)) * _holding(result, hand, start)
        renamed[(hand.value, obj, start)] = (obj, p) if p >= 0.5 else (f"unknown_g{start}_{describe(img, comp)}", p)
    out, current = [], {}
    for t in triplets:
        key = None
        if t.action == "Grasp":
            key = (t.subject, t.patient, t.start)
            current[t.subject] = key
        elif t.action == "Ungrasp":
            key = current.pop(t.subject, None)
        if key in renamed:
            name, p = renamed[key]
            out.append(t.model_copy(update={"patient": name, "confidence": float(t.confidence * p)}))
        else:
            out.append(t)
    return out


def _holding(result, hand, start: int) -> float:
    """The grasp CNN's mean probability that the hand is not at rest over the first ``min_run``
    frames of a grasp (1 when the probabilities are not known)."""
    if hand not in result.get("probs", {}):
        return 1.0
    idx, p = result["probs"][hand]
    classes = list(result["classes"])
    if RobotGrasp.REST.value not in classes:
        return 1.0
    rest = classes.index(RobotGrasp.REST.value)
    sel = [i for i, t in enumerate(idx) if start <= t < start + result.get("min_run", 8)]
    return float(np.mean(1.0 - p[sel, rest])) if sel else 1.0


def _component_near(mask: np.ndarray, point) -> np.ndarray | None:
    n, lab = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return None
    x, y = round(point[0]), round(point[1])
    ys, xs = np.nonzero(lab)
    i = int(np.argmin((xs - x) ** 2 + (ys - y) ** 2))
    return lab == lab[ys[i], xs[i]]

