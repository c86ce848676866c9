"""The kernel-weighted HSV colour model of SPEC §6 (8×8×4 bins, +8 depth bins).

p(u) = γ Σ_i k(‖(x_i − y)/a‖) δ[h(x_i) − u] with the Epanechnikov profile k(r) = 1 − r² (r < 1),
over the pixels of an ellipse (centre y, half-axes a) or of a segment (its moment ellipse). The
many candidate ellipses of the particle filter are evaluated on a fixed pattern of points in the
unit disc (``DISC``): one gather and one ``bincount`` give all their histograms at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from reasoner.errors import PerceptionError

__all__ = ["HSV_BINS", "DEPTH_BINS", "bin_image", "n_bins", "ellipse_histogram", "mask_histogram",
           "batch_histograms", "batch_similarity", "bhattacharyya", "hue_saturation", "ColourModel", "DISC"]

HSV_BINS = (8, 8, 4)
DEPTH_BINS = 8


def _disc_pattern(n_rings: int = 5, per_ring: int = 12) -> np.ndarray:
    """A fixed, evenly spread set of points in the unit disc (Vogel spiral), shape (M, 2)."""
    m = n_rings * per_ring
    i = np.arange(m) + 0.5
    r = np.sqrt(i / m)
    th = i * np.pi * (3 - np.sqrt(5))
    return np.stack([r * np.cos(th), r * np.sin(th)], axis=1).astype(np.float32)


DISC = _disc_pattern()
_DISC_K = (1.0 - (DISC ** 2).sum(axis=1)).astype(np.float32)


def n_bins(depth: bool) -> int:
    return int(np.prod(HSV_BINS)) * (DEPTH_BINS if depth else 1)


def bin_image(image: np.ndarray, depth: np.ndarray | None = None,
              depth_range: tuple[float, float] | None = None) -> np.ndarray:
    """The histogram bin of every pixel (H×W int32): HSV quantised 8×8×4, times 8 depth bins."""
    if image.ndim != 3 or image.shape[2] != 3:
        raise PerceptionError(f"colour model needs an H×W×3 BGR image, got shape {image.shape}")
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    h = (hsv[:, :, 0].astype(np.int32) * HSV_BINS[0]) // 180
    s = (hsv[:, :, 1].astype(np.int32) * HSV_BINS[1]) // 256
    v = (hsv[:, :, 2].astype(np.int32) * HSV_BINS[2]) // 256
    b = (h * HSV_BINS[1] + s) * HSV_BINS[2] + v
    if depth is not None:
        if depth.shape != image.shape[:2]:
            raise PerceptionError(f"depth is {depth.shape[1]}×{depth.shape[0]}, image is "
                                  f"{image.shape[1]}×{image.shape[0]}")
        d = np.nan_to_num(depth.astype(np.float32), nan=0.0)
        lo, hi = depth_range if depth_range else (float(d.min()), float(d.max()))
        q = np.clip(((d - lo) / max(hi - lo, 1e-9) * DEPTH_BINS).astype(np.int32), 0, DEPTH_BINS - 1)
        b = b * DEPTH_BINS + q
    return b


_DISC_K64: dict[int, np.ndarray] = {}


def _disc_weights(n: int) -> np.ndarray:
    """The kernel weights of ``n`` ellipses' pattern points, flat (float64, as ``bincount`` wants)."""
    k = _DISC_K64.get(n)
    if k is None:
        k = np.tile(_DISC_K.astype(np.float64), n)
        k.setflags(write=False)
        if len(_DISC_K64) < 16:     # a few sample-set sizes recur (the tracker's N, a fixation's)
            _DISC_K64[n] = k
    return k


def _batch_counts(bins: np.ndarray, ellipses: np.ndarray, nb: int) -> np.ndarray:
    """Unnormalised kernel-weighted histograms of the ellipses' pattern points, (N, nb) float64."""
    h, w = bins.shape
    e = np.asarray(ellipses, np.float32)
    xs = np.clip((e[:, 0:1] + e[:, 2:3] * DISC[None, :, 0]).astype(np.int32), 0, w - 1)
    ys = np.clip((e[:, 1:2] + e[:, 3:4] * DISC[None, :, 1]).astype(np.int32), 0, h - 1)
    # one gather from the flat bins (the same values as bins[ys, xs], without 2-D fancy indexing)
    flat = bins.reshape(-1)
    idx = flat.take(ys * np.int32(w) + xs) + (np.arange(len(e), dtype=np.int32) * nb)[:, None]
    return np.bincount(idx.ravel(), weights=_disc_weights(len(e)), minlength=len(e) * nb).reshape(len(e), nb)


def batch_histograms(bins: np.ndarray, ellipses: np.ndarray, nb: int) -> np.ndarray:
    """Kernel-weighted histograms of many ellipses ``(x, y, hx, hy)`` rows: shape (N, nb), rows sum to 1."""
    hist = _batch_counts(bins, ellipses, nb)
    hist /= hist.sum(axis=1, keepdims=True)
    return hist


def batch_similarity(bins: np.ndarray, ellipses: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``bhattacharyya(batch_histograms(bins, ellipses, len(q)), q)`` (the same numbers) without
    the copies: the histograms are normalised and square-rooted in place."""
    hist = batch_histograms(bins, ellipses, len(q))
    np.sqrt(hist, out=hist)         # the histograms are ≥ 0: bhattacharyya's clip changes nothing
    return hist @ np.sqrt(np.clip(q, 0, None))


def ellipse_histogram(bins: np.ndarray, centre, axes, nb: int) -> np.ndarray:
    """Kernel-weighted histogram of every pixel inside one ellipse (exact, not the pattern)."""
    h, w = bins.shape
    cx, cy = centre
    ax, ay = max(float(axes[0]), 1.0), max(float(axes[1]), 1.0)
    x0, x1 = max(0, int(cx - ax)), min(w, int(cx + ax) + 1)
    y0, y1 = max(0, int(cy - ay)), min(h, int(cy + ay) + 1)
    if x1 <= x0 or y1 <= y0:
        raise PerceptionError(f"ellipse at ({cx:.1f}, {cy:.1f}) lies outside the {w}×{h} image")
    ys, xs = np.mgrid[y0:y1, x0:x1]
    r2 = ((xs - cx) / ax) ** 2 + ((ys - cy) / ay) ** 2
    k = np.clip(1.0 - r2, 0.0, None)
    hist = np.bincount(bins[y0:y1, x0:x1].ravel(), weights=k.ravel(), minlength=nb)
    total = hist.sum()
    if total <= 0:
        raise PerceptionError("empty ellipse: no pixel inside")
    return hist / total


def mask_pixels(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.nonzero(mask)`` of a 2-D mask (the same arrays, in the same row-major order), found in
    the mask's bounding box: a segment covers a small part of the frame."""
    m8 = np.ascontiguousarray(mask != 0 if mask.dtype != np.bool_ else mask).view(np.uint8)
    x, y, w, h = cv2.boundingRect(m8)
    if w == 0 or h == 0:
        return np.nonzero(mask)
    ys, xs = np.nonzero(mask[y:y + h, x:x + w])
    ys += y
    xs += x
    return ys, xs


def mask_histogram(bins: np.ndarray, mask: np.ndarray, nb: int) -> np.ndarray:
    """Kernel-weighted histogram of a segment: the kernel is its moment ellipse (2σ half-axes)."""
    ys, xs = mask_pixels(mask)
    if len(xs) == 0:
        raise PerceptionError("empty segment: cannot build a colour model")
    cx, cy = xs.mean(), ys.mean()
    cov = np.cov(np.stack([xs - cx, ys - cy])) if len(xs) > 2 else np.eye(2)
    cov = cov + np.eye(2) * 0.25
    inv = np.linalg.inv(4.0 * cov)  # half-axes 2σ
    dx, dy = xs - cx, ys - cy
    r2 = inv[0, 0] * dx * dx + 2 * inv[0, 1] * dx * dy + inv[1, 1] * dy * dy
    k = np.clip(1.0 - r2, 0.0, None) + 1e-3  # pixels of the segment beyond 2σ still count a little
    hist = np.bincount(bins[ys, xs], weights=k, minlength=nb)
    return hist / hist.sum()


def hue_saturation(hist: np.ndarray) -> np.ndarray:
    """The colour histogram summed over its brightness bins (and depth, if any): appearance
    change compared this way ignores a lighting drift."""
    h, s, v = HSV_BINS
    return hist.reshape(h, s, v, -1).sum(axis=(2, 3)).ravel()


def bhattacharyya(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """ρ[p, q] = Σ_u √(p(u) q(u)); ``p`` may be a batch (N, nb)."""
    return np.sqrt(np.clip(p, 0, None)) @ np.sqrt(np.clip(q, 0, None))


@dataclass(frozen=True, eq=False)
class ColourModel:
    """A target colour model q (normalised histogram), with or without the depth channel."""
    hist: np.ndarray
    depth: bool = False

    @classmethod
    def from_mask(cls, bins: np.ndarray, mask: np.ndarray, depth: bool = False) -> "ColourModel":
        return cls(mask_histogram(bins, mask, n_bins(depth)), depth)

    @classmethod
    def from_ellipse(cls, bins: np.ndarray, centre, axes, depth: bool = False) -> "ColourModel":
        return cls(ellipse_histogram(bins, centre, axes, n_bins(depth)), depth)

    def similarity(self, hist: np.ndarray) -> np.ndarray:
        """Bhattacharyya coefficient of one histogram or a batch against this model."""
        return bhattacharyya(hist, self.hist)

    def updated(self, hist: np.ndarray, rate: float) -> "ColourModel":
        """(1 − rate)·q + rate·p: the model update that lets the tracker follow appearance change."""
        if not 0.0 <= rate <= 1.0:
            raise PerceptionError(f"model update rate must be in [0, 1], got {rate}")
        h = (1.0 - rate) * self.hist + rate * hist
        return ColourModel(h / h.sum(), self.depth)

    def backproject(self, bins: np.ndarray) -> np.ndarray:
        """q(h(x)) for every pixel: how likely each pixel's colour is under the model."""
        return self.hist[bins].astype(np.float32)
