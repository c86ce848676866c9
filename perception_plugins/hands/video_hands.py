"""Hands in video: skin-colour localisation (YCrCb box, from the attention module) and CamShift
tracking started from the first detection, yielding per-frame palm centres, boxes and patches.

Localisation: each skin component of enough area is an arm+hand; it enters the frame at a
border (its border pixels' mean is the entry point) and its palm is the component's pixel
farthest from the entry (a component inside the frame: its centroid). A hand is Left or Right by
the side of its entry point. Tracking: each hand's skin-hue histogram (OpenCV ``calcHist`` over
its first palm box) is back-projected every frame and ``cv2.CamShift`` follows the palm window;
when skin localisation finds the hand the window is re-centred on it, when it does not (merged
or occluded skin) the CamShift window is the estimate, marked ``tracked``.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Hand

from ..attention import skin_mask


@dataclass(frozen=True)
class HandObservation:
    """One hand in one frame: palm centre (x, y) pixels, box (x0, y0, x1, y1), palm radius, and how
    it was found (``skin`` detection or ``tracked`` by CamShift alone)."""
    hand: Hand
    frame: int
    centre: tuple[float, float]
    box: tuple[int, int, int, int]
    radius: float
    source: str


def _components(mask: np.ndarray, min_area: int):
    """(pixel rows, pixel columns, each pixel's distance to the nearest pixel outside the component,
    area, centroid) of every 8-connected component of ``mask`` of ``min_area`` pixels or more. The
    pixels are found within the component's bounding box, in the row-major order ``np.nonzero`` of
    the whole frame gives them. One distance transform of the whole mask serves every component:
    a component's pixels have no 8-neighbour in another component, so their distances to the
    nearest zero of the mask are those to the nearest pixel outside the component (OpenCV gives
    the same float32 values as for the component alone; a transform of the box alone can differ
    in the last bit, another code path)."""
    m = mask.astype(np.uint8)
    n, lab, stats, cents = cv2.connectedComponentsWithStats(m, connectivity=8)
    dist = None
    for i in range(1, n):
        x, y, bw, bh, area = (int(v) for v in stats[i])
        if area < min_area:
            continue
        if dist is None:
            dist = cv2.distanceTransform(m, cv2.DIST_L2, 3)
        yl, xl = np.nonzero(lab[y:y + bh, x:x + bw] == i)
        ys, xs = yl + y, xl + x
        yield ys, xs, dist[ys, xs], area, cents[i]


def locate_hands(image: np.ndarray, *, min_area: int = 80, index: int = 0,
                 skin: np.ndarray | None = None) -> dict[Hand, HandObservation]:
    """Skin-colour hand localisation in one BGR frame (see the module doc); ``skin``: the frame's
    ``skin_mask`` when the caller has it already (computed here otherwise)."""
    if not isinstance(image, np.ndarray) or image.ndim != 3 or image.shape[2] != 3:
        raise PerceptionError(f"hand localisation needs an H×W×3 BGR image, got {getattr(image, 'shape', None)}")
    h, w = image.shape[:2]
    skin = skin_mask(image) if skin is None else skin
    found: dict[Hand, tuple[int, HandObservation]] = {}
    for ys, xs, depth, area, centroid in _components(skin, min_area):
        # the component's pixels on the frame's border (row-major, as np.nonzero of a border mask)
        on_border = (ys == 0) | (ys == h - 1) | (xs == 0) | (xs == w - 1)
        if on_border.any():
            by, bx = ys[on_border], xs[on_border]
            ex, ey = bx.mean(), by.mean()
            far = np.argmax((xs - ex) ** 2 + (ys - ey) ** 2)
            px, py = float(xs[far]), float(ys[far])
            side_x = ex
        else:
            px, py = float(centroid[0]), float(centroid[1])
            side_x = px
        # palm radius: the largest inscribed circle of the skin near the extremity (``depth``: each
        # pixel's distance to the nearest pixel outside the component)
        win = 0.08 * max(h, w)
        near = ((xs - px) ** 2 + (ys - py) ** 2) <= (3 * win) ** 2
        r = float(depth[near].max()) if near.any() else 3.0
        # move the extremity inward to the palm centre: the deepest point within 2r of it
        sel = ((xs - px) ** 2 + (ys - py) ** 2) <= (2.5 * r) ** 2
        if not sel.any():    # a ring or a C inside the frame, its centroid off it: from its pixel nearest that
            j = np.argmin((xs - px) ** 2 + (ys - py) ** 2)
            sel = ((xs - xs[j]) ** 2 + (ys - ys[j]) ** 2) <= (2.5 * r) ** 2
        k = np.argmax(depth[sel])
        cx, cy = float(xs[sel][k]), float(ys[sel][k])
        half = 2.2 * r
        box = (max(0, int(cx - half)), max(0, int(cy - half)), min(w, int(cx + half) + 1), min(h, int(cy + half) + 1))
        hand = Hand.LEFT if side_x < w / 2 else Hand.RIGHT
        obs = HandObservation(hand, index, (cx, cy), box, r, "skin")
        if hand not in found or found[hand][0] < area:
            found[hand] = (area, obs)
    return {hd: o for hd, (_, o) in found.items()}


def _skin_hist(image: np.ndarray, box, skin: np.ndarray | None = None) -> np.ndarray:
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    x0, y0, x1, y1 = box
    mask = np.zeros(image.shape[:2], np.uint8)
    mask[y0:y1, x0:x1] = (skin_mask(image) if skin is None else skin)[y0:y1, x0:x1].astype(np.uint8)
    hist = cv2.calcHist([hsv], [0, 1], mask, [16, 16], [0, 180, 0, 256])
    cv2.normalize(hist, hist, 0, 255, cv2.NORM_MINMAX)
    return hist


class HandTracker:
    """``track_hands`` one frame at a time: ``step(image, t)`` returns each hand's observation in
    that frame (None before the hand is first seen, or when lost); the state is the two skin
    histograms and CamShift windows, so a video of any length is tracked in constant memory."""

    def __init__(self, *, min_area: int = 80):
        self.min_area = min_area
        self.hists: dict[Hand, np.ndarray] = {}
        self.windows: dict[Hand, tuple] = {}
        self.last: dict[Hand, HandObservation] = {}
        self.frames = 0

    def step(self, image: np.ndarray, t: int, skin: np.ndarray | None = None) -> dict[Hand, HandObservation | None]:
        """``skin``: the frame's ``skin_mask`` when the caller has it (the lab shares it with the tracker)."""
        crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 1)
        self.frames += 1
        found = locate_hands(image, min_area=self.min_area, index=t, skin=skin)
        hists, windows = self.hists, self.windows
        out: dict[Hand, HandObservation | None] = {}
        hsv = None
        for hand in (Hand.LEFT, Hand.RIGHT):
            obs = found.get(hand)
            if obs is not None:
                if hand not in hists:
                    hists[hand] = _skin_hist(image, obs.box, skin)
                x0, y0, x1, y1 = obs.box
                windows[hand] = (x0, y0, max(1, x1 - x0), max(1, y1 - y0))
                out[hand] = self.last[hand] = obs
                continue
            out[hand] = None
            if hand not in hists or hand not in windows:
                continue
            hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV) if hsv is None else hsv
            back = cv2.calcBackProject([hsv], [0, 1], hists[hand], [0, 180, 0, 256], 1)
            x, y, bw, bh = windows[hand]
            if back[y:y + bh, x:x + bw].sum() <= 0:   # nothing skin-like left in the window: lost
                windows.pop(hand)
                continue
            rot, win = cv2.CamShift(back, windows[hand], crit)
            windows[hand] = tuple(int(v) for v in win)
            (cx, cy), _, _ = rot
            last = self.last.get(hand)
            r = last.radius if last else 5.0
            H, W = image.shape[:2]
            half = 2.2 * r
            box = (max(0, int(cx - half)), max(0, int(cy - half)), min(W, int(cx + half) + 1), min(H, int(cy + half) + 1))
            out[hand] = self.last[hand] = HandObservation(hand, t, (float(cx), float(cy)), box, r, "tracked")
        return out


def track_hands(frames, *, min_area: int = 80) -> dict[Hand, list[HandObservation | None]]:
    """Per hand, one observation per frame (None before the hand is first seen, or when lost)."""
    tracks: dict[Hand, list] = {Hand.LEFT: [], Hand.RIGHT: []}
    tracker = HandTracker(min_area=min_area)
    for t, image in enumerate(frames):
        for hand, obs in tracker.step(image, t).items():
            tracks[hand].append(obs)
    if tracker.frames == 0:
        raise PerceptionError("hand tracking: the video has no frames")
    return tracks


def hand_patch(image: np.ndarray, obs: HandObservation, size: int = 32, scale: float = 1.0,
               skin_only: bool = False) -> np.ndarray:
    """The square grey patch around a hand (box side × ``scale``), resized to ``size``×``size``.
    ``skin_only`` paints mid-grey every pixel but the skin component nearest the centre, leaving
    the hand's silhouette and shading (the grasp is in the hand's shape; backgrounds, held
    objects and the other hand vary)."""
    x0, y0, x1, y1 = obs.box
    cx, cy = obs.centre
    half = max(x1 - x0, y1 - y0) * scale / 2
    h, w = image.shape[:2]
    # the crop of the frame padded by ``pad`` pixels on every side (replicated edge pixels; the skin
    # mask padded with zeros), read from the window of the frame it covers: the rows and columns
    # of the padded frame it takes, as frame indices (outside the frame: clipped to its edge)
    pad = int(half) + 2
    side = max(2, round(2 * half))
    ya, xa = round(cy - half) + pad, round(cx - half) + pad
    rows = np.arange(ya, min(ya + side, h + 2 * pad)) - pad
    cols = np.arange(xa, min(xa + side, w + 2 * pad)) - pad
    r0, r1 = int(np.clip(rows[0], 0, h - 1)), int(np.clip(rows[-1], 0, h - 1)) + 1
    c0, c1 = int(np.clip(cols[0], 0, w - 1)), int(np.clip(cols[-1], 0, w - 1)) + 1
    ri, ci = np.clip(rows, 0, h - 1) - r0, np.clip(cols, 0, w - 1) - c0
    win = image[r0:r1, c0:c1]
    grey = cv2.cvtColor(win, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else win
    crop = grey[np.ix_(ri, ci)]
    if skin_only and image.ndim == 3:
        # no opening and a 1-pixel dilation: thin fingers survive video compression's chroma blur
        # (the window and a 1-pixel margin, clipped to the frame: the dilation sees what it sees in the whole frame)
        m0, m1, n0, n1 = max(0, r0 - 1), min(h, r1 + 1), max(0, c0 - 1), min(w, c1 + 1)
        skin = cv2.dilate(skin_mask(image[m0:m1, n0:n1], open_px=0).astype(np.uint8), np.ones((3, 3), np.uint8))
        inside = ((rows >= 0) & (rows < h))[:, None] & ((cols >= 0) & (cols < w))[None, :]
        skin = np.where(inside, skin[np.ix_(ri + r0 - m0, ci + c0 - n0)], np.uint8(0)).astype(np.uint8)
        crop = np.where(_own_component(skin), crop, np.uint8(128))
    return cv2.resize(crop, (size, size), interpolation=cv2.INTER_AREA)


def _own_component(skin: np.ndarray) -> np.ndarray:
    """The skin component nearest the crop's centre (the other hand, when close, is dropped)."""
    n, lab = cv2.connectedComponents(skin, connectivity=8)
    if n <= 1:
        return skin.astype(bool)
    ys, xs = np.nonzero(lab)
    c = (skin.shape[1] / 2, skin.shape[0] / 2)
    k = np.argmin((xs - c[0]) ** 2 + (ys - c[1]) ** 2)
    return lab == lab[ys[k], xs[k]]
