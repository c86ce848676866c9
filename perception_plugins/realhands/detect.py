"""Hands in a photograph: MediaPipe's landmarker run on the whole image and on candidate views,
the results mapped back and merged.

MediaPipe's palm detector sees the image at 192×192: small hands (a skier's fists in a 640 px
photo) and hands closed around an object (whose palm is hidden) are often missed. Candidate views
give it more chances, each a square crop warped to ``VIEW_SIZE`` pixels:

- ``full``: the whole image (alone, this is "MediaPipe alone" in the benchmark);
- ``rotated``: the whole image turned by 90°, 180° and 270° (hands pointing down or sideways),
  zoomed out (1.5× its side, for a hand filling the frame) and downscaled to 256 and 512 pixels;
- ``tiles``: square windows of 0.75 and 0.5 of the longer side, half a window apart (small hands);
- ``fine``: windows of 0.35 of the longer side (smaller hands; as many calls as all the rest);
- ``skin``: a square around each skin-coloured region (``attention.skin_mask``), at 0° and 180°.

The default is ``full`` + ``tiles`` (``DEFAULT_PASSES``): on the 35 real photographs and frames of
the benchmark (50 labelled hands) MediaPipe alone found 32 hands, the default 35 with 9 calls per
image, all views 36 with 32 calls per image (none a false count; see ``benchmarks/bench_real.py``).

A detection in any view is mapped back to image pixels; detections of one hand (mean keypoint
distance under ``SAME_HAND`` of its size) are merged, keeping the one with the best handedness
score, and counted as ``votes``. A hand that only one extra view found must have a handedness score
of at least ``LONE_SCORE`` (one-view detections on skin-like texture are the common false alarm).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Hand

from .landmarker import Landmarker, RawHand, quiet

__all__ = ["DEFAULT_PASSES", "MEDIAPIPE_ALONE", "PASSES", "DetectedHand", "HandDetector"]

PASSES = ("full", "rotated", "tiles", "fine", "skin")
#: the default views (see the module doc for what the others add and cost)
DEFAULT_PASSES = ("full", "tiles")
MEDIAPIPE_ALONE = ("full",)
VIEW_SIZE = 384
SAME_HAND = 0.35
LONE_SCORE = 0.8
MAX_SKIN_REGIONS = 6
PART_OF = 0.6
#: smallest hand kept (longer side of its keypoint box, pixels): below it the 21 keypoints are a pixel
#: or two apart, and magnified skin crops (a face, an elbow) turn into hands
MIN_HAND_PX = 24
TILE_SIDES = (0.75, 0.5)
FINE_SIDES = (0.35,)


@dataclass(frozen=True, eq=False)
class DetectedHand:
    """One hand: the person's ``side``, ``box`` (x0, y0, x1, y1) pixels around its keypoints,
    ``keypoints`` (21, 2) image pixels in MediaPipe's layout (``hands.kinematics.LANDMARK_NAMES``),
    ``world`` (21, 3) metres, the handedness ``score``, how many views found it and the first."""
    side: Hand
    box: tuple[int, int, int, int]
    keypoints: np.ndarray = field(repr=False)
    world: np.ndarray = field(repr=False)
    score: float
    votes: int
    view: str

    @property
    def size(self) -> float:
        x0, y0, x1, y1 = self.box
        return float(max(x1 - x0, y1 - y0, 1))


@dataclass(frozen=True)
class _View:
    name: str
    matrix: np.ndarray          # 2×3 affine: image pixels → view pixels
    size: tuple[int, int]       # view (width, height)


def _full_views(w: int, h: int, rotations: bool) -> list[_View]:
    views = [_View("full", np.array([[1.0, 0, 0], [0, 1.0, 0]]), (w, h))]
    if rotations:
        for angle in (90, 180, 270):
            views.append(_rotated(angle, w, h))
        # zoomed out: a hand filling the frame, cut by its border, gets the context the palm detector expects
        views.append(_square(w / 2.0, h / 2.0, 1.5 * max(w, h), "zoomout"))
        # whole image at a long side of 256 and 512 pixels (the landmark crop then differs, and so does the result)
        for target in (256, 512):
            if max(w, h) > 1.25 * target:
                s = target / max(w, h)
                views.append(_View(f"scale{target}", np.array([[s, 0, 0], [0, s, 0]]),
                                   (max(1, round(w * s)), max(1, round(h * s)))))
    return views


def _rotated(angle: int, w: int, h: int) -> _View:
    c = (w / 2.0, h / 2.0)
    m = cv2.getRotationMatrix2D(c, angle, 1.0)
    nw, nh = (h, w) if angle in (90, 270) else (w, h)
    m[0, 2] += nw / 2.0 - c[0]
    m[1, 2] += nh / 2.0 - c[1]
    return _View(f"rotated{angle}", m, (nw, nh))


def _square(cx: float, cy: float, side: float, name: str, angle: float = 0.0) -> _View:
    """A square of ``side`` pixels centred at (cx, cy), turned by ``angle``, warped to VIEW_SIZE."""
    s = VIEW_SIZE / max(side, 1.0)
    m = cv2.getRotationMatrix2D((cx, cy), angle, s)
    m[0, 2] += VIEW_SIZE / 2.0 - cx
    m[1, 2] += VIEW_SIZE / 2.0 - cy
    return _View(name, m, (VIEW_SIZE, VIEW_SIZE))


def _centres(extent: int, side: float) -> np.ndarray:
    """Window centres along one axis: half a window apart, the windows inside [0, extent]."""
    if extent <= side:
        return np.array([extent / 2.0])
    n = int(np.ceil((extent - side) / (side / 2))) + 1
    return np.linspace(side / 2, extent - side / 2, n)


def _tile_views(w: int, h: int, sides=TILE_SIDES) -> list[_View]:
    """Square windows of ``sides`` × the image's longer side, half a window apart, inside it."""
    views = []
    for frac in sides:
        side = frac * max(w, h)
        if side >= 64:
            views += [_square(x, y, side, "tiles") for y in _centres(h, side) for x in _centres(w, side)]
    return views


def _skin_views(image: np.ndarray) -> list[_View]:
    from ..attention import skin_mask
    h, w = image.shape[:2]
    mask = skin_mask(image).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    min_area = max(64, int(0.0005 * w * h))
    regions = sorted((stats[i] for i in range(1, n) if stats[i, cv2.CC_STAT_AREA] >= min_area),
                     key=lambda s: -int(s[cv2.CC_STAT_AREA]))[:MAX_SKIN_REGIONS]
    views = []
    for x, y, bw, bh, _ in regions:
        side = max(1.6 * max(bw, bh), 48.0)
        if side >= 0.9 * max(w, h):
            continue                            # the whole image: the full view covers it
        for angle in (0, 180):
            views.append(_square(x + bw / 2.0, y + bh / 2.0, side, "skin", angle))
    return views


class HandDetector:
    """Detect hands in BGR images with the views of ``passes`` (a subset of ``PASSES``)."""

    def __init__(self, passes=DEFAULT_PASSES, *, landmarker: Landmarker | None = None):
        bad = sorted(set(passes) - set(PASSES))
        if bad or not passes:
            raise PerceptionError(f"hand detector: unknown passes {bad} (known: {', '.join(PASSES)})")
        if "full" not in passes:
            raise PerceptionError("hand detector: the 'full' pass is always needed")
        self.passes = tuple(p for p in PASSES if p in passes)
        self.landmarker = landmarker or Landmarker()

    def views(self, image: np.ndarray) -> list[_View]:
        h, w = image.shape[:2]
        views = _full_views(w, h, "rotated" in self.passes)
        if "tiles" in self.passes:
            views += _tile_views(w, h)
        if "fine" in self.passes:
            views += _tile_views(w, h, FINE_SIDES)
        if "skin" in self.passes:
            views += _skin_views(image)
        return views

    def detect(self, image: np.ndarray) -> tuple[DetectedHand, ...]:
        """Hands in one BGR uint8 image, sorted left to right (then top to bottom)."""
        if not isinstance(image, np.ndarray) or image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise PerceptionError(f"hand detector: need an H×W×3 uint8 BGR image, got "
                                  f"{getattr(image, 'shape', None)} {getattr(image, 'dtype', None)}")
        with quiet():
            return self._detect(image)

    def _detect(self, image: np.ndarray) -> tuple[DetectedHand, ...]:
        rgb = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
        found: list[tuple[str, RawHand, np.ndarray]] = []
        for view in self.views(image):
            if view.name == "full":
                warped = rgb
            else:
                warped = cv2.warpAffine(rgb, view.matrix, view.size, flags=cv2.INTER_LINEAR,
                                        borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0))
            inverse = cv2.invertAffineTransform(view.matrix)
            for raw in self.landmarker(warped):
                pts = raw.keypoints[:, :2] @ inverse[:, :2].T + inverse[:, 2]
                found.append((view.name, raw, pts))
        return _merge(found, image.shape[1], image.shape[0])


def _box(pts: np.ndarray, w: int, h: int) -> tuple[int, int, int, int]:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.1 * float(max(hi - lo))
    x0, y0 = np.floor(lo - pad).astype(int)
    x1, y1 = np.ceil(hi + pad).astype(int)
    return (int(np.clip(x0, 0, w)), int(np.clip(y0, 0, h)), int(np.clip(x1, 0, w)), int(np.clip(y1, 0, h)))


def _drop_parts(groups):
    """Drop a group whose keypoint box lies mostly (``PART_OF``) inside a group found by more views:
    a zoomed view sees a fist or a finger of a hand as a hand of its own."""
    def box(g):
        pts = g[0][2]
        return pts.min(axis=0), pts.max(axis=0)
    keep = []
    for g in groups:
        lo, hi = box(g)
        area = float(np.prod(np.maximum(hi - lo, 1e-6)))
        part = False
        for other in groups:
            if other is g or len(other) < len(g):
                continue
            olo, ohi = box(other)
            inter = float(np.prod(np.clip(np.minimum(hi, ohi) - np.maximum(lo, olo), 0, None)))
            oarea = float(np.prod(np.maximum(ohi - olo, 1e-6)))
            if inter >= PART_OF * area and area < oarea:
                part = True
                break
        if not part:
            keep.append(g)
    return keep


def _merge(found, w: int, h: int) -> tuple[DetectedHand, ...]:
    groups: list[list[tuple[str, RawHand, np.ndarray]]] = []
    for item in found:
        pts = item[2]
        size = float(max(np.ptp(pts, axis=0)))
        for g in groups:
            ref = g[0][2]
            scale = max(size, float(max(np.ptp(ref, axis=0))), 1.0)
            if float(np.linalg.norm(pts - ref, axis=1).mean()) < SAME_HAND * scale:
                g.append(item)
                break
        else:
            groups.append([item])
    groups = _drop_parts(groups)
    hands = []
    for g in groups:
        views = {name for name, _, _ in g}
        best = max(g, key=lambda it: (it[0] == "full", it[1].score))
        if len(views) == 1 and "full" not in views and best[1].score < LONE_SCORE:
            continue
        # the side: handedness scores summed over the group's detections (views disagree on hard hands)
        votes = {Hand.LEFT: 0.0, Hand.RIGHT: 0.0}
        for _, raw, _ in g:
            votes[raw.side] += raw.score
        side = max(votes, key=lambda s: (votes[s], s.value))
        pts = best[2]
        if float(max(np.ptp(pts, axis=0))) < MIN_HAND_PX:
            continue
        if not np.isfinite(pts).all() or not (pts[:, 0].max() > 0 and pts[:, 0].min() < w
                                              and pts[:, 1].max() > 0 and pts[:, 1].min() < h):
            continue
        hands.append(DetectedHand(side, _box(pts, w, h), pts, best[1].world, best[1].score, len(g), best[0]))
    return tuple(sorted(hands, key=lambda d: (d.box[0], d.box[1])))
