"""The weighted graph cut of SPEC §6, solved with PyMaxflow (Boykov–Kolmogorov max-flow).

Q(f) = Σ_x U_x(l_x) + λ Σ_(x,y)∈Ω V_xy δ(l_x ≠ l_y), V_xy = exp(−η I_E,xy) + k,
I_E,xy = (I_E(x)/R_x + I_E(y)/R_y)/2 with I_E a probabilistic Canny edge map and R the distance
to the centre of the tracked set. Tracked points pay U(outside) = N·π⁽ⁿ⁾; the border of the cut
window pays U(inside) = W. Constants default to the SPEC's (λ = 1, η = 1000, k = 1e−16, W = 1e10).

The cut runs on a window around the attention field, not the whole frame: outside it nothing
is seeded, so the SPEC's frame-border term moves to the window's border. Large windows are
solved on a grid of ``step``-pixel cells (edge strength max-pooled, so thin contours survive,
and V scaled by ``step`` so the energy keeps pixel units).
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import maxflow
import numpy as np

from reasoner.errors import PerceptionError

from ..attention.torque import colour_gradient

__all__ = ["CutParams", "probabilistic_edges", "cut_window", "fill_holes", "graph_cut"]

_RIGHT = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 0]])
_DOWN = np.array([[0, 0, 0], [0, 0, 0], [0, 1, 0]])


@dataclass(frozen=True)
class CutParams:
    """Constants of the cut energy and the grid budget."""
    lam: float = 1.0
    eta: float = 1000.0
    k: float = 1e-16
    border_weight: float = 1e10
    max_nodes: int = 6000          # the window is subsampled to stay under this many nodes
    fill_holes: bool = True


def probabilistic_edges(image: np.ndarray, low: float = 30, high: float = 170, blur: float = 1.0) -> np.ndarray:
    """I_E in [0, 1]: Canny's thin edges at the low hysteresis threshold, each weighted by how far
    its gradient magnitude rises from ``low`` to ``high`` (a soft Canny: the probability that a
    detector with a threshold drawn uniformly in [low, high] keeps the pixel). H×W float32."""
    gx, gy = colour_gradient(image, blur)
    edges = cv2.Canny(gx, gy, low, low * 2.0, L2gradient=True) > 0
    fx, fy = gx.astype(np.float32), gy.astype(np.float32)
    mag = cv2.magnitude(fx, fy)
    return np.where(edges, np.clip((mag - low) / (high - low), 0.0, 1.0), 0.0).astype(np.float32)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """``scipy.ndimage.binary_fill_holes`` (background not 4-connected to the border becomes
    inside), by one flood fill from a one-pixel frame of background around the mask."""
    h, w = mask.shape
    bg = np.ones((h + 2, w + 2), np.uint8)
    bg[1:-1, 1:-1] = ~mask
    cv2.floodFill(bg, None, (0, 0), 2, flags=4)
    return bg[1:-1, 1:-1] != 2


def cut_window(size: tuple[int, int], centre, extent, margin: float = 1.6, min_half: int = 6):
    """The window (x0, y0, x1, y1) of half-size ``margin·extent`` around ``centre``, clipped."""
    w, h = size
    hx, hy = max(min_half, margin * extent[0]), max(min_half, margin * extent[1])
    x0, x1 = int(max(0, centre[0] - hx)), int(min(w, centre[0] + hx + 1))
    y0, y1 = int(max(0, centre[1] - hy)), int(min(h, centre[1] + hy + 1))
    if x1 - x0 < 3 or y1 - y0 < 3:
        raise PerceptionError(f"cut window around ({centre[0]:.0f}, {centre[1]:.0f}) lies outside the image")
    return x0, y0, x1, y1


def graph_cut(edges: np.ndarray, points: np.ndarray, weights: np.ndarray, centre, window,
              params: CutParams = CutParams(), frame_border: bool = True) -> np.ndarray:
    """Segment the window: ``points`` (N×2 x, y pixels) with ``weights`` (U(outside) = weight);
    ``centre`` of the tracked set for R. Returns the inside mask of the window (bool, window shape).

    ``frame_border``: whether window sides lying on the frame border are forced outside too (the
    SPEC's frame border); sides inside the frame always are.
    """
    x0, y0, x1, y1 = window
    H, W = edges.shape
    ww, wh = x1 - x0, y1 - y0
    step = max(1, int(np.ceil(np.sqrt(ww * wh / max(params.max_nodes, 16)))))
    gh, gw = -(-wh // step), -(-ww // step)
    if step == 1:
        pb = edges[y0:y1, x0:x1]
    else:   # max-pooled over step×step cells (rows, then columns: contiguous reductions)
        pad = np.zeros((gh * step, gw * step), np.float32)
        pad[:wh, :ww] = edges[y0:y1, x0:x1]
        pb = pad.reshape(gh, step, gw * step).max(axis=1).reshape(gh, gw, step).max(axis=2)
    px = x0 + (np.arange(gw, dtype=np.float32) + 0.5) * step             # cell centres, 1×gw
    py = y0 + (np.arange(gh, dtype=np.float32)[:, None] + 0.5) * step    # and gh×1
    R = np.maximum(np.hypot(px - centre[0], py - centre[1]), 1.0)
    ie = pb / R
    ie_r = np.zeros_like(ie)
    ie_r[:, :-1] = 0.5 * (ie[:, :-1] + ie[:, 1:])
    ie_d = np.zeros_like(ie)
    ie_d[:-1, :] = 0.5 * (ie[:-1, :] + ie[1:, :])
    scale = params.lam * step
    v_r = (np.exp(-params.eta * ie_r) + params.k) * scale
    v_d = (np.exp(-params.eta * ie_d) + params.k) * scale
    pts = np.asarray(points, np.float32)
    if len(pts):    # the seeds' weights summed per cell (in order, as np.add.at would)
        ix = ((pts[:, 0] - x0) // step).astype(np.int64)
        iy = ((pts[:, 1] - y0) // step).astype(np.int64)
        ok = (ix >= 0) & (ix < gw) & (iy >= 0) & (iy < gh)
        src = np.bincount(iy[ok] * gw + ix[ok], weights=np.asarray(weights, np.float64)[ok],
                          minlength=gh * gw).reshape(gh, gw)
    else:
        src = np.zeros((gh, gw), np.float64)
    sink = np.zeros((gh, gw), np.float64)
    if y0 > 0 or frame_border:
        sink[0, :] = params.border_weight
    if y1 < H or frame_border:
        sink[-1, :] = params.border_weight
    if x0 > 0 or frame_border:
        sink[:, 0] = params.border_weight
    if x1 < W or frame_border:
        sink[:, -1] = params.border_weight
    g = maxflow.Graph[float]()
    ids = g.add_grid_nodes((gh, gw))
    g.add_grid_edges(ids, weights=v_r, structure=_RIGHT, symmetric=True)
    g.add_grid_edges(ids, weights=v_d, structure=_DOWN, symmetric=True)
    g.add_grid_tedges(ids, src, sink)
    g.maxflow()
    inside = ~g.get_grid_segments(ids)
    if params.fill_holes and inside.any():
        inside = fill_holes(inside)
    if step > 1:
        inside = np.repeat(np.repeat(inside, step, axis=0), step, axis=1)
    return inside[:wh, :ww]
