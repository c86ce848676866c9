"""Cues for "does this hand hold something?" measured on a real photograph, for held-out tests of
whether holding can be read from them (``evaluate.leave_one_source_out``; ``benchmarks/bench_real.py``
section ``holding``).

Two kinds, per hand with 21 keypoints:

- finger geometry from MediaPipe's metric 3-D world keypoints (``FLEXION`` … ``TIPS_PALM``): each
  digit's flexion (the sum of its three joint bends, degrees), thumb-tip to index-tip distance and the
  mean thumb-tip to fingertip distance over palm length, and the fingertips' distance to the palm
  centre over palm length (a hand closed around something vs a fist around nothing);
- object evidence in the image next to the hand (``GAP`` … ``PINCH_GAP``): the hand's own colour is
  learnt from its palm and knuckles (robust median and spread in CIELAB: a glove or a grey image works
  too); the hand's silhouette is drawn from its bones (``BONE_WIDTH`` × palm length thick). The
  *gap* is what lies inside the keypoints' convex hull but off the silhouette (an object between
  fingers and palm, or background between spread fingers); the *ring* is a band just outside the
  hull (the background, or the object's far side). Measured: the gap's share of the hull, the share
  of gap and ring pixels unlike the hand's colour, the gap's colour distance to the ring over the
  hand's distance to it, the Canny edge density of the gap minus the ring's, and the same unlike-hand
  share and gap share for the region between thumb and index finger; the *object* shares: gap and
  thumb-index pixels unlike both the hand's colour and the ring's (robust median and spread of the ring in
  CIELAB: something neither hand nor local background), and the gap's texture against the ring's (log of
  mean Sobel gradient magnitude, gap over ring).

Nothing here is fitted; what a model fitted on these cues does on real photographs from sources it
was not fitted on is in ``benchmarks/bench_real.py`` (section ``holding``).
"""
from __future__ import annotations

import cv2
import numpy as np

__all__ = ["FEATURE_NAMES", "GEOMETRY", "IMAGE", "PERSON", "finger_geometry", "hand_features", "image_evidence",
           "person_ring"]

GEOMETRY = ("flex_thumb", "flex_index", "flex_middle", "flex_ring", "flex_pinky", "thumb_index", "thumb_tips",
            "tips_palm")
IMAGE = ("gap", "gap_unlike_hand", "ring_unlike_hand", "gap_vs_ring", "gap_edges", "pinch_unlike_hand",
         "pinch_gap", "gap_object", "pinch_object", "gap_texture")
PERSON = ("person_ring",)
FEATURE_NAMES = GEOMETRY + IMAGE + PERSON

_CHAINS = ((0, 1, 2, 3, 4), (0, 5, 6, 7, 8), (0, 9, 10, 11, 12), (0, 13, 14, 15, 16), (0, 17, 18, 19, 20))
_BONES = ((0, 1), (1, 2), (2, 3), (3, 4), (0, 5), (5, 6), (6, 7), (7, 8), (5, 9), (9, 10), (10, 11), (11, 12),
          (9, 13), (13, 14), (14, 15), (15, 16), (13, 17), (0, 17), (17, 18), (18, 19), (19, 20))
_PALM = (0, 5, 9, 13, 17)
_TIPS = (8, 12, 16, 20)
#: silhouette thickness of a bone, × palm length (wrist to middle knuckle) in pixels
BONE_WIDTH = 0.22
#: a pixel is unlike the hand when its robust z-distance to the hand's colour exceeds this
UNLIKE = 3.0
#: ``person_ring``: the ring's width, × palm length (wrist to middle knuckle; half the box's side without
#: keypoints), and the mask value from which a pixel is person
RING = 0.5
PERSON_MASK = 0.5


def _bend(a, b, c) -> float:
    u, v = a - b, c - b
    cos = float(u @ v / (np.linalg.norm(u) * np.linalg.norm(v) + 1e-12))
    return 180.0 - float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def finger_geometry(world) -> np.ndarray:
    """(len(GEOMETRY),) of one hand's (21, 3) metric keypoints; NaN where they are unusable."""
    w = np.asarray(world, dtype=float)
    palm = float(np.linalg.norm(w[9] - w[0]))
    if w.shape != (21, 3) or not np.isfinite(w).all() or palm < 1e-9:
        return np.full(len(GEOMETRY), np.nan)
    flex = [sum(_bend(w[c[i - 1]], w[c[i]], w[c[i + 1]]) for i in range(1, 4)) for c in _CHAINS]
    centre = w[list(_PALM)].mean(axis=0)
    return np.array([*flex, np.linalg.norm(w[4] - w[8]) / palm,
                     np.mean([np.linalg.norm(w[4] - w[t]) for t in _TIPS]) / palm,
                     np.mean([np.linalg.norm(w[t] - centre) for t in _TIPS]) / palm])


def image_evidence(image: np.ndarray, keypoints) -> np.ndarray:
    """(len(IMAGE),) of one hand in a BGR uint8 image from its (21, 2) pixel keypoints; NaN when the
    hand is too small or off the image to measure."""
    nan = np.full(len(IMAGE), np.nan)
    kp = np.asarray(keypoints, dtype=float)[:, :2]
    if kp.shape != (21, 2) or not np.isfinite(kp).all():
        return nan
    h, w = image.shape[:2]
    palm = float(np.linalg.norm(kp[9] - kp[0]))
    if palm < 4:
        return nan
    lo = np.maximum(np.floor(kp.min(axis=0) - palm), 0).astype(int)
    hi = np.minimum(np.ceil(kp.max(axis=0) + palm), [w, h]).astype(int)
    if (hi - lo < 8).any():
        return nan
    patch = image[lo[1]:hi[1], lo[0]:hi[0]]
    lab = cv2.cvtColor(patch, cv2.COLOR_BGR2LAB).astype(np.float32)
    pts = np.round(kp - lo).astype(np.int32)
    shape = patch.shape[:2]
    width = max(2, round(BONE_WIDTH * palm))
    hand = np.zeros(shape, np.uint8)
    for a, b in _BONES:
        cv2.line(hand, tuple(map(int, pts[a])), tuple(map(int, pts[b])), 1, width)
    cv2.fillPoly(hand, [pts[[0, 1, 5, 9, 13, 17]]], 1)
    core = np.zeros(shape, np.uint8)                      # surely the hand: palm and first phalanges
    cv2.fillPoly(core, [pts[list(_PALM)]], 1)
    for a, b in ((5, 6), (9, 10), (13, 14), (17, 18)):
        cv2.line(core, tuple(map(int, pts[a])), tuple(map(int, pts[b])), 1, max(1, width // 2))
    hull = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(hull, cv2.convexHull(pts), 1)
    grow = np.ones((int(0.6 * palm) + 1,) * 2, np.uint8)
    near = np.ones((int(0.2 * palm) + 1,) * 2, np.uint8)
    ring = (cv2.dilate(hull, grow) > 0) & ~(cv2.dilate(hull, near) > 0)
    gap = (hull > 0) & (hand == 0)
    skin = lab[core > 0]
    if len(skin) < 5 or not ring.any():
        return nan
    mu = np.median(skin, axis=0)
    spread = 1.4826 * np.median(np.abs(skin - mu), axis=0) + 4.0
    unlike = np.sqrt((((lab - mu) / spread) ** 2).sum(axis=-1)) > UNLIKE
    ring_mu = np.median(lab[ring], axis=0)
    ring_spread = 1.4826 * np.median(np.abs(lab[ring] - ring_mu), axis=0) + 4.0
    unlike_ring = np.sqrt((((lab - ring_mu) / ring_spread) ** 2).sum(axis=-1)) > UNLIKE
    thing = unlike & unlike_ring                           # neither the hand's colour nor the local background's
    gap_mu = np.median(lab[gap], axis=0) if gap.any() else mu
    grey = cv2.cvtColor(patch, cv2.COLOR_BGR2GRAY)
    edges = cv2.Canny(grey, 50, 150) > 0
    grad = np.hypot(cv2.Sobel(grey, cv2.CV_32F, 1, 0), cv2.Sobel(grey, cv2.CV_32F, 0, 1))
    pinch = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(pinch, cv2.convexHull(pts[[2, 3, 4, 8, 7, 6, 5]]), 1)
    pinch_gap = (pinch > 0) & (hand == 0)
    return np.array([
        gap.sum() / max(int(hull.sum()), 1),
        unlike[gap].mean() if gap.any() else 0.0,
        unlike[ring].mean(),
        np.linalg.norm(gap_mu - ring_mu) / (np.linalg.norm(mu - ring_mu) + 5.0),
        (edges[gap].mean() if gap.any() else 0.0) - edges[ring].mean(),
        unlike[pinch_gap].mean() if pinch_gap.any() else 0.0,
        pinch_gap.sum() / max(int(pinch.sum()), 1),
        thing[gap].mean() if gap.any() else 0.0,
        thing[pinch_gap].mean() if pinch_gap.any() else 0.0,
        np.log((grad[gap].mean() + 1.0) / (grad[ring].mean() + 1.0)) if gap.any() else 0.0,
    ])


def person_ring(mask: np.ndarray, keypoints=None, box=None) -> float:
    """The share of person pixels (``mask`` >= ``PERSON_MASK``, an (H, W) person mask) in a ring
    ``RING`` × palm length wide around the hand: outside the convex hull of its (21, 2) pixel
    ``keypoints``, or outside its ``box`` (x0, y0, x1, y1) when it has none. NaN when the ring has no
    pixel in the image or neither is given."""
    h, w = mask.shape[:2]
    hull = np.zeros((h, w), np.uint8)
    if keypoints is not None and np.isfinite(np.asarray(keypoints, dtype=float)[:, :2]).all():
        kp = np.asarray(keypoints, dtype=float)[:, :2]
        cv2.fillConvexPoly(hull, cv2.convexHull(np.round(kp).astype(np.int32)), 1)
        palm = float(np.linalg.norm(kp[9] - kp[0]))
    elif box is not None:
        x0, y0, x1, y1 = (int(v) for v in box)
        cv2.rectangle(hull, (x0, y0), (x1, y1), 1, -1)
        palm = max(x1 - x0, y1 - y0, 4) / 2.0
    else:
        return float("nan")
    r = max(2, int(RING * palm))
    ring = (cv2.dilate(hull, np.ones((2 * r + 1, 2 * r + 1), np.uint8)) > 0) & (hull == 0)
    if not ring.any():
        return float("nan")
    return float((mask[ring] >= PERSON_MASK).mean())


def hand_features(image: np.ndarray, keypoints, world, mask: np.ndarray | None = None) -> np.ndarray:
    """(len(FEATURE_NAMES),): ``finger_geometry``, ``image_evidence``, then ``person_ring`` of one hand
    (NaN without a person ``mask`` of the image)."""
    person = person_ring(mask, keypoints) if mask is not None else float("nan")
    return np.concatenate([finger_geometry(world), image_evidence(image, keypoints), [person]])
