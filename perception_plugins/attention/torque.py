"""The image torque operator (SPEC §7), vectorised with box filters.

For a patch P centred at p and an edge pixel q with unit tangent t_q, τ_pq = ‖r_pq‖ sin θ_pq is
the 2-D cross product r_pq × t_q = (q_x − p_x) t_y − (q_y − p_y) t_x. Summed over the patch it
splits into four box sums of per-pixel maps, Σ e·x·t_y − p_x Σ e·t_y − Σ e·y·t_x + p_y Σ e·t_x,
so every patch of every size is one unnormalised box filter (an integral image) per map. The
tangent is the intensity gradient turned by +90°, so a bright disc on a dark ground and a dark
disc on a bright ground get opposite signs. τ_P = Σ τ_pq / (2|P|); a disc of radius R in a patch
of side 2R has τ = π/4 whatever R, so values compare across scales.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from reasoner.errors import PerceptionError

__all__ = ["TorqueMap", "Fixation", "colour_gradient", "edge_tangents", "torque_map", "fixations", "check_fixation"]


@dataclass(frozen=True, eq=False)
class TorqueMap:
    """Per-pixel torque at the best patch: ``value`` (signed, H×W float32), ``width`` and
    ``height`` of the patch that gave the largest |τ| (H×W int32), and the patch sides tried."""
    value: np.ndarray
    width: np.ndarray
    height: np.ndarray
    scales: tuple[int, ...]
    aspects: tuple[float, ...] = (1.0,)

    @property
    def scale(self) -> np.ndarray:
        """The longer side of the winning patch."""
        return np.maximum(self.width, self.height)


@dataclass(frozen=True)
class Fixation:
    """A candidate fixation point: pixel (x, y), the winning patch's longer side ``scale`` and its
    ``shape`` (width, height), and the signed torque."""
    x: int
    y: int
    scale: int
    torque: float
    shape: tuple[int, int] | None = None

    @property
    def radius(self) -> float:
        """Half the shorter side of the patch: the size of the object's core."""
        w, h = self.shape or (self.scale, self.scale)
        return 0.5 * min(w, h)


def _grey(image: np.ndarray) -> np.ndarray:
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    if image.dtype != np.uint8:
        lo, hi = float(np.min(image)), float(np.max(image))
        image = ((image - lo) * (255.0 / max(hi - lo, 1e-9))).astype(np.uint8)
    return image


def colour_gradient(image: np.ndarray, blur: float = 1.0, chroma_gain: int = 2):
    """Sobel gradient (dx, dy as int16) of the YCrCb channel with the largest (L1) magnitude at
    each pixel (chroma channels amplified by ``chroma_gain``, an integer): isoluminant colour
    borders stay edges."""
    if image.ndim == 2:
        g = cv2.GaussianBlur(image, (0, 0), blur) if blur else image
        return cv2.Sobel(g, cv2.CV_16S, 1, 0, ksize=3), cv2.Sobel(g, cv2.CV_16S, 0, 1, ksize=3)
    lab = cv2.cvtColor(image, cv2.COLOR_BGR2YCrCb)  # opponent channels, cheap (CIELAB costs 15× more)
    if blur:
        lab = cv2.GaussianBlur(lab, (0, 0), blur)
    dx = cv2.Sobel(lab, cv2.CV_16S, 1, 0, ksize=3)
    dy = cv2.Sobel(lab, cv2.CV_16S, 0, 1, ksize=3)
    gain = np.int16(chroma_gain)
    gx, gy = dx[:, :, 0], dy[:, :, 0]
    best = np.abs(gx).astype(np.int32) + np.abs(gy)
    for c in (1, 2):
        cx, cy = dx[:, :, c] * gain, dy[:, :, c] * gain
        mag = np.abs(cx).astype(np.int32) + np.abs(cy)
        sel = mag > best
        gx, gy, best = np.where(sel, cx, gx), np.where(sel, cy, gy), np.where(sel, mag, best)
    return np.ascontiguousarray(gx, np.int16), np.ascontiguousarray(gy, np.int16)


def edge_tangents(image: np.ndarray, low: float = 40, high: float = 100, blur: float = 1.0):
    """Canny edge pixels (on the colour gradient) and unit tangents (the gradient turned by +90°):
    ``(edges bool, tx, ty)``."""
    gx, gy = colour_gradient(image, blur)
    edges = cv2.Canny(gx, gy, low, high, L2gradient=True) > 0
    fx, fy = gx.astype(np.float32), gy.astype(np.float32)
    mag = np.sqrt(fx * fx + fy * fy) + 1e-9
    return edges, -fy / mag, fx / mag


def torque_map(image: np.ndarray, scales=None, edges=None, aspects=(1.0,)) -> TorqueMap:
    """Torque of the patch centred at every pixel, for each patch side in ``scales`` (default:
    sides from 1/40 to 1/2.5 of the shorter image side, 12% apart) and each aspect ratio in
    ``aspects`` (width/height; 1 = the SPEC's square patches, others find elongated objects);
    keeps the patch of largest |τ|. ``edges`` may pass a precomputed ``(edges, tx, ty)`` triple."""
    h, w = image.shape[:2]
    if scales is None:
        short = min(h, w)
        lo, hi = max(5.0, short / 40), max(7.0, short / 2.5)
        scales = np.unique(np.geomspace(lo, hi, int(np.ceil(np.log(hi / lo) / np.log(1.12))) + 1).astype(int) | 1)
    scales = tuple(int(s) for s in scales)
    if not scales or min(scales) < 3:
        raise PerceptionError(f"torque patch sides must be ≥ 3 pixels, got {scales}")
    if not aspects or min(aspects) <= 0:
        raise PerceptionError(f"patch aspect ratios must be positive, got {aspects}")
    e, tx, ty = edges if edges is not None else edge_tangents(image)
    ef = e.astype(np.float32)
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    ety, etx = ef * ty, ef * tx
    maps = (ety * xs, ety, etx * ys, etx)
    best = np.zeros((h, w), np.float32)
    best_w = np.full((h, w), scales[0], np.int32)
    best_h = np.full((h, w), scales[0], np.int32)
    for aspect in aspects:
        for side in scales:
            pw, ph = (side, max(3, int(side / aspect) | 1)) if aspect >= 1 else (max(3, int(side * aspect) | 1), side)
            if pw > 2 * w or ph > 2 * h:
                continue
            a, b, c, d = (cv2.boxFilter(m, cv2.CV_32F, (pw, ph), normalize=False, borderType=cv2.BORDER_CONSTANT)
                          for m in maps)
            tau = (a - xs * b - c + ys * d) / (2.0 * pw * ph)
            better = np.abs(tau) > np.abs(best)
            best = np.where(better, tau, best)
            best_w = np.where(better, pw, best_w)
            best_h = np.where(better, ph, best_h)
    return TorqueMap(best, best_w, best_h, scales, tuple(aspects))


def fixations(source, k: int = 10, min_torque: float = 0.15, exclude: np.ndarray | None = None,
              scales=None) -> list[Fixation]:
    """Up to ``k`` fixation points: local extrema of |τ| (non-maximum suppression over a quarter
    of the winning patch's longer side) with |τ| ≥ ``min_torque``, strongest first. ``source`` is an image or a
    ``TorqueMap``; ``exclude`` (H×W bool) removes points inside it (e.g. hands)."""
    tm = source if isinstance(source, TorqueMap) else torque_map(source, scales)
    mag = np.abs(tm.value)
    big = tm.scale
    out: list[Fixation] = []
    for side in np.unique(big):
        r = max(1, int(side) // 4)
        local = cv2.dilate(mag, cv2.getStructuringElement(cv2.MORPH_RECT, (2 * r + 1, 2 * r + 1)))
        peak = (mag >= local) & (mag >= min_torque) & (big == side) & (mag > 0)
        if exclude is not None:
            peak &= ~exclude
        ys, xs = np.nonzero(peak)
        out += [Fixation(int(x), int(y), int(side), float(tm.value[y, x]),
                         (int(tm.width[y, x]), int(tm.height[y, x]))) for x, y in zip(xs, ys)]
    out.sort(key=lambda f: (-abs(f.torque), f.y, f.x))
    kept: list[Fixation] = []
    for f in out:  # across scales: keep a point only if no stronger one covers it
        if all((f.x - g.x) ** 2 + (f.y - g.y) ** 2 > max(f.radius, g.radius) ** 2 for g in kept):
            kept.append(f)
        if len(kept) >= k:
            break
    return kept


def check_fixation(x: float, y: float, size: tuple[int, int]) -> tuple[int, int]:
    """Validate a fixation (x, y) against an image of ``size`` (width, height)."""
    w, h = size
    if not (np.isfinite(x) and np.isfinite(y)) or not (0 <= x < w and 0 <= y < h):
        raise PerceptionError(f"fixation ({x}, {y}) lies outside the {w}×{h} image")
    return int(x), int(y)
