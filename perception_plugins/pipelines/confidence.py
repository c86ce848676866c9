"""Honest confidence for the lab pipeline (issue 23, item 6): calibrated object naming and
abstention.

An object is named only when the colour kNN's calibrated probability that the name is right
is at least one half; otherwise it is ``unknown_<id>_<colour>_<shape>``: the tracker's id (or
the grasp's) and a description read from its pixels (the dominant hue's name, or white / grey /
black, and round / square / long / irregular from its outline). The probability is a logistic
function of the Hellinger distance to the nearest example, fitted on held-out data by
``perception_plugins.pipelines.calibrate`` and stored in ``naming_calibration.json`` beside
this module (with its provenance); a triplet's confidence is its event confidence times the
naming probability of its objects, so a triplet about an ``unknown_`` object (an abstention)
keeps a low confidence.

A grasp triplet's object has its own calibration (``grasp_naming_calibration.json``,
``GraspCalibration``): a logistic function of all the evidence the lab has at a grasp — the
kNN distance and vote share of the grasped region's views, the grasp CNN's belief that the hand
holds, and the share of the views whose object map puts that class within reach of the palm —
fitted by ``calibrate --grasp`` on lab runs over generated episodes (renderer seeds 4000..,
synth2 dev seeds) and scored on others (renderer 4500.., synth2 test). The naming calibration,
fitted on whole objects' views, was under-confident on grasps it named rightly (0.5–0.8 for
grasps right 95–100 % of the time) and over-confident on a short spurious grasp of a hand
passing by (0.5–0.6 for grasps never right): ECE 0.28 on 99 grasps of the fitting episodes.
"""
from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.fileio import read_text

from ..objects.colour_knn import BACKGROUND
from ..tracking.colour import bin_image, mask_histogram, n_bins

__all__ = [
    "CALIBRATION_PATH",
    "GRASP_CALIBRATION_PATH",
    "GRASP_FEATURES",
    "GraspCalibration",
    "GraspEvidence",
    "NamingCalibration",
    "ObjectViews",
    "describe",
    "grasp_calibration",
    "grasp_evidence",
    "grasp_name",
    "grasp_regions",
    "name_votes",
    "naming_calibration",
    "object_names",
]

CALIBRATION_PATH = Path(__file__).with_name("naming_calibration.json")
GRASP_CALIBRATION_PATH = Path(__file__).with_name("grasp_naming_calibration.json")
#: the evidence a grasp's name is judged on, in the order of ``GraspCalibration.weights``
GRASP_FEATURES = ("distance", "share", "holding", "agreement")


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


class GraspCalibration:
    """P(a grasp triplet's object is right | evidence) = 1 / (1 + exp(−(a + w·x))), ``x`` the
    ``GRASP_FEATURES`` of a ``GraspEvidence`` (distance, share, holding, agreement); fitted on
    lab runs over held-out episodes (``calibrate --grasp``)."""

    def __init__(self, a: float, weights, provenance: dict | None = None):
        w = tuple(float(v) for v in weights)
        if len(w) != len(GRASP_FEATURES) or not all(np.isfinite([a, *w])):
            raise PerceptionError(f"grasp calibration needs {len(GRASP_FEATURES)} finite weights "
                                  f"({', '.join(GRASP_FEATURES)}) and a finite intercept, got a={a!r}, weights={weights!r}")
        self.a, self.weights, self.provenance = float(a), w, provenance or {}

    def __call__(self, distance, share, holding, agreement) -> np.ndarray:
        x = (distance, share, holding, agreement)
        z = self.a + sum(w * np.asarray(v, float) for w, v in zip(self.weights, x))
        return 1.0 / (1.0 + np.exp(-z))

    def to_json(self) -> str:
        return json.dumps({"a": self.a, "weights": dict(zip(GRASP_FEATURES, self.weights)),
                           "provenance": self.provenance}, indent=1)

    @classmethod
    def load(cls, path=GRASP_CALIBRATION_PATH) -> GraspCalibration:
        try:
            data = json.loads(read_text(path))
            w = data["weights"]
            return cls(data["a"], [w[k] for k in GRASP_FEATURES], data.get("provenance"))
        except PerceptionError as exc:
            raise PerceptionError(f"grasp calibration is malformed: {exc.args[0]}", source=str(path)) from None
        except (KeyError, TypeError, ValueError) as exc:
            raise PerceptionError(f"grasp calibration is malformed: {exc!r}", source=str(path)) from None


@lru_cache(maxsize=1)
def grasp_calibration() -> GraspCalibration:
    """The stored grasp calibration (an error naming the file and the command that makes it if absent)."""
    if not GRASP_CALIBRATION_PATH.exists():
        raise PerceptionError("the grasp calibration is missing: run python -m perception_plugins.pipelines.calibrate "
                              "--grasp", source=str(GRASP_CALIBRATION_PATH))
    return GraspCalibration.load()


class ObjectViews:
    """What the lab keeps of each tracked object: colour histograms of some of its frames (every
    second one, thinned to at most ``cap``), its largest mask and its description (fixed when
    first asked for: one name per unnamed object, ``unknown_<id>_<description>``, whichever
    triplet names it); and, for the last ``keep`` frames, where each object was (a label map
    thinned to about ``MAP_PIXELS`` pixels), so that a grasp can be matched to the tracked object
    it takes (``track_of``)."""

    MAP_PIXELS = 20000
    REACQUIRED = 30        # frames: a track first seen this soon after another was last seen may continue it

    def __init__(self, cap: int = 300, keep: int = 96):
        self.hists: dict[str, list] = {}
        self.masks: dict[str, tuple[float, np.ndarray]] = {}
        self.cap, self.keep = cap, keep
        self.described: dict[str, str] = {}
        self.maps: dict[int, tuple[np.ndarray, tuple[str, ...]]] = {}
        self.stride = None
        self.first: dict[str, tuple] = {}      # id -> (frame, centroid, bbox, area) where first seen
        self.last: dict[str, tuple] = {}       # id -> the same where last seen
        self._votes: dict[str, tuple[int, str | None]] = {}

    def __call__(self, tf, image=None) -> None:
        self._record(tf)
        for o in tf.objects:
            if not o.missing:
                seen = (tf.index, tuple(o.centroid), tuple(o.bbox), float(o.area))
                self.first.setdefault(o.id, seen)
                self.last[o.id] = seen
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

    def _record(self, tf) -> None:
        """Frame ``tf.index``'s label map (1 + the index of the object in its id tuple; 0 none)."""
        seen = [o for o in tf.objects if not o.missing][:255]
        if self.stride is None:
            if not seen:
                return
            h, w = seen[0].mask.shape
            self.stride = max(1, round(float(np.sqrt(h * w / self.MAP_PIXELS))))
        s = self.stride
        lab = None
        for i, o in enumerate(seen, start=1):
            m = o.mask[::s, ::s]
            if lab is None:
                lab = np.zeros(m.shape, np.uint8)
            lab[m] = i
        if lab is not None:
            self.maps[tf.index] = (lab, tuple(o.id for o in seen))
        self.maps.pop(tf.index - self.keep, None)

    def _class(self, oid: str, models) -> str | None:
        """The colour kNN's majority name over the views of ``oid`` (before any calibration)."""
        n = len(self.hists.get(oid, ()))
        if oid not in self._votes or self._votes[oid][0] != n:
            self._votes[oid] = (n, name_votes(self.hists[oid], models)[0] if n else None)
        return self._votes[oid][1]

    def lineage(self, models) -> dict[str, str]:
        """id -> the id of the earliest track it continues: a track first seen where another of the
        same colour class (``_class``) was last seen, lost (not seen since) at most
        ``REACQUIRED`` frames before, is that object tracked again (the tracker gives an object it
        lost and finds again a new id: a knife after the cut it hid). "Where": the new track's
        first centroid within the longer side of the lost one's last box, its area within a
        factor 2. One-to-one: tracks in order of first sight, each takes the most recently lost
        candidate not yet taken (ties: the nearer)."""
        links: dict[str, str] = {}
        taken: set[str] = set()
        for b in sorted(self.first, key=lambda k: (self.first[k][0], k)):
            fb, cb, _, ab = self.first[b]
            best = None
            for a, (fa, ca, (x0, y0, x1, y1), aa) in self.last.items():
                if a == b or a in taken or not 0 < fb - fa <= self.REACQUIRED:
                    continue
                d = float(np.hypot(cb[0] - ca[0], cb[1] - ca[1]))
                if d > max(x1 - x0, y1 - y0) or not 0.5 <= ab / max(aa, 1e-9) <= 2.0:
                    continue
                key = (-fa, d)
                if (best is None or key < best[0]) and self._class(a, models) is not None \
                        and self._class(a, models) == self._class(b, models):
                    best = (key, a)
            if best is not None:
                taken.add(best[1])
                links[b] = links.get(best[1], best[1])
        return links

    def description(self, oid: str) -> str:
        """``<colour>_<shape>`` of a tracked object, from its views when first asked for, then fixed."""
        if oid not in self.described:
            self.described[oid] = _describe_hist(np.mean(self.hists[oid], axis=0), self.masks[oid][1])
        return self.described[oid]

    def track_of(self, queries, min_share: float = 0.3) -> tuple[str, str] | None:
        """(id, description) of the tracked object that covers most of the regions ``queries``
        ((frame, mask at the tracker's size) pairs: a grasped object's region over the grasp's
        first frames), when it covers ``min_share`` of them or more and has views; else None."""
        overlap: Counter = Counter()
        total = 0
        for t, region in queries:
            if t not in self.maps or self.stride is None:
                continue
            lab, ids = self.maps[t]
            r = np.asarray(region, bool)[::self.stride, ::self.stride]
            if r.shape != lab.shape:
                continue
            total += int(r.sum())
            for i, n in zip(*np.unique(lab[r], return_counts=True)):
                if i:
                    overlap[ids[i - 1]] += int(n)
        best = [(n, oid) for oid, n in overlap.items() if oid in self.hists]
        if not best or total == 0:
            return None
        n, oid = max(best)
        return (oid, self.description(oid)) if n >= min_share * total else None


def name_votes(hists, models) -> tuple[str | None, float, float]:
    """(majority name, median distance of its votes, its share of the votes) of an object's views."""
    res = models.objects.recognise(np.stack(hists))
    votes = Counter(n for n, _ in res if n)
    if not votes:
        return None, float(np.median([d for _, d in res])), 0.0
    name, k = votes.most_common(1)[0]
    return name, float(np.median([dist for n, dist in res if n == name])), k / len(res)


def object_names(seen: ObjectViews, models, calibration: NamingCalibration | None = None, ids=None) -> dict:
    """id -> (name, P(name right)) for tracked objects (those of ``ids`` when given): the kNN's
    majority name over the kept views with the median distance of its votes; below one half the
    name is ``unknown_<id>_<description>`` (an abstention: its confidence stays the low P)."""
    cal = calibration or naming_calibration()
    out = {}
    for oid, hists in sorted(seen.hists.items()):
        if ids is not None and oid not in ids:
            continue
        name, d, share = name_votes(hists, models)
        p = float(cal(d, share)) if name is not None else 0.0
        if name is not None and p >= 0.5:
            out[oid] = (name, p)
        else:
            out[oid] = (f"unknown_{oid}_{seen.description(oid)}", p)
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


def grasp_regions(views, obj: str, classes) -> list[tuple[np.ndarray, np.ndarray, int]]:
    """(image, region, frame) of each view (image, object map, hand observation) in which
    ``obj``'s class has a component: the one nearest the palm joined with the object pixels of
    any class touching it (``grasp_name``)."""
    regions = []
    for image, omap, obs in views:
        comp = _component_near(omap == classes.index(obj), obs.centre) if obj in classes else None
        if comp is not None:
            regions.append((image, _object_region(omap, comp), obs.frame))
    return regions


@dataclass(frozen=True)
class GraspEvidence:
    """What the lab knows when it names the object a hand grasps: ``obj`` the class the object
    maps put within reach of the palm (the candidate), ``knn`` the colour kNN's majority over the
    grasped region's views (``name_votes``; None when no view shows a region of ``obj``),
    ``distance`` and ``share`` of those votes, ``holding`` the grasp CNN's probability that the
    hand holds, ``agreement`` the share of the views whose map put ``obj`` in reach, ``views``
    how many views showed a region."""
    obj: str
    knn: str | None
    distance: float
    share: float
    holding: float
    agreement: float
    views: int

    def features(self) -> tuple[float, float, float, float]:
        return (self.distance, self.share, self.holding, self.agreement)


def grasp_evidence(regions, obj: str, models, holding: float = 1.0, agreement: float = 1.0) -> GraspEvidence:
    """The ``GraspEvidence`` of a grasp from its ``grasp_regions``."""
    if not regions:
        return GraspEvidence(obj, None, float("inf"), 0.0, float(holding), float(agreement), 0)
    nb = n_bins(False)
    name, d, share = name_votes([mask_histogram(bin_image(im), r, nb) for im, r, _ in regions], models)
    return GraspEvidence(obj, name, float(d), float(share), float(holding), float(agreement), len(regions))


def grasp_name(views, obj: str, models, holding: float = 1.0,
               calibration: GraspCalibration | None = None, frame: int | None = None,
               track: tuple[str, str] | None = None, agreement: float = 1.0) -> tuple[str, float, GraspEvidence]:
    """The name of the object a hand grasps, P(it is right) and the evidence, from the grasp's
    first frames: ``views`` holds (image, object map, hand observation) of each, the grasp's own
    frame first (``frame``, default the first view's, names an abstention).
    In each, the component of ``obj``'s class (in the map) nearest the palm, with the object
    pixels of any class joined to it (the per-pixel map splits one object into classes: a
    hand-covered knife's handle edge is Knife, its pale blade Book; the edge alone, a few
    pixels, gave a histogram far from every example), is recognised again from its own pixels;
    the views vote as in ``object_names`` (``name_votes``: majority, median distance, share).
    P = the grasp calibration of that, ``holding`` (the grasp CNN's probability that the hand
    holds) and ``agreement`` (the share of the views whose map put ``obj`` in reach) when the
    kNN's majority is ``obj``, else 0. Below P = ½ the name is an abstention:
    ``unknown_<id>_<description>`` of ``track`` ((id, description): the tracked object under the
    region, ``ObjectViews.track_of``, so the grasp and the consequences of that object give it
    one name), else ``unknown_g<frame>_<description>`` (no tracker: the grasp is its only sighting)."""
    cal = calibration or grasp_calibration()
    if frame is None and views:
        frame = views[0][2].frame
    regions = grasp_regions(views, obj, models.objects.classes)
    ev = grasp_evidence(regions, obj, models, holding, agreement)
    if not regions:
        return (f"unknown_{track[0]}_{track[1]}" if track else f"unknown_g{frame}_unseen"), 0.0, ev
    p = float(cal(*ev.features())) if ev.knn == obj else 0.0
    if p >= 0.5:
        return obj, p, ev
    return (f"unknown_{track[0]}_{track[1]}" if track else f"unknown_g{frame}_{describe(*regions[0][:2])}"), p, ev


def _object_region(omap: np.ndarray, comp: np.ndarray) -> np.ndarray:
    """The 8-connected region of object pixels (any class, not BACKGROUND) that holds ``comp``."""
    _, lab = cv2.connectedComponents((omap != BACKGROUND).astype(np.uint8), connectivity=8)
    ids = np.unique(lab[comp])
    return np.isin(lab, ids[ids > 0]) | comp


def _component_near(mask: np.ndarray, point) -> np.ndarray | None:
    n, lab = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return None
    x, y = round(point[0]), round(point[1])
    ys, xs = np.nonzero(lab)
    i = int(np.argmin((xs - x) ** 2 + (ys - y) ** 2))
    return lab == lab[ys[i], xs[i]]

