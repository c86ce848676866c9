"""Shape context (Belongie, Malik & Puzicha) for the DEFORM measure: log-polar histograms of the
contour points relative to each point, matched with the Hungarian algorithm (scipy); the mean
χ² matching cost lies in [0, 1]."""
from __future__ import annotations

import cv2
import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["contour_points", "elongation", "shape_context", "shape_distance"]


def contour_points(mask: np.ndarray, n: int = 32) -> np.ndarray | None:
    """``n`` points evenly spaced along the outer contour of the largest component (n×2 float),
    or None for an empty mask."""
    cs, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not cs:
        return None
    c = max(cs, key=cv2.contourArea)[:, 0, :].astype(np.float64)
    if len(c) < 3:
        return None
    seg = np.sqrt((np.diff(np.vstack([c, c[:1]]), axis=0) ** 2).sum(axis=1))
    arc = np.concatenate([[0], np.cumsum(seg)])
    t = np.linspace(0, arc[-1], n, endpoint=False)
    closed = np.vstack([c, c[:1]])
    return np.stack([np.interp(t, arc, closed[:, 0]), np.interp(t, arc, closed[:, 1])], axis=1)


def shape_context(points: np.ndarray, n_r: int = 5, n_theta: int = 12) -> np.ndarray:
    """Normalised log-polar histograms (n × n_r·n_theta); radii scaled by the mean distance, so
    the descriptor is invariant to translation and scale."""
    d = points[:, None, :] - points[None, :, :]
    r = np.sqrt((d ** 2).sum(axis=2))
    mean = r[r > 0].mean() if (r > 0).any() else 1.0
    r = r / mean
    th = np.arctan2(d[:, :, 1], d[:, :, 0]) % (2 * np.pi)
    edges = np.logspace(np.log10(0.125), np.log10(2.0), n_r)
    rb = np.searchsorted(edges, r)
    tb = np.minimum((th / (2 * np.pi) * n_theta).astype(int), n_theta - 1)
    n = len(points)
    hist = np.zeros((n, n_r * n_theta))
    ok = (rb < n_r) & ~np.eye(n, dtype=bool)
    rows = np.repeat(np.arange(n)[:, None], n, axis=1)[ok]
    np.add.at(hist, (rows, (rb * n_theta + tb)[ok]), 1.0)
    s = hist.sum(axis=1, keepdims=True)
    return hist / np.maximum(s, 1e-9)


def shape_distance(a: np.ndarray | None, b: np.ndarray | None) -> float:
    """Mean χ² cost of the best one-to-one matching of two point sets' shape contexts, in [0, 1]."""
    if a is None or b is None:
        return 0.0
    ha, hb = shape_context(a), shape_context(b)
    num = (ha[:, None, :] - hb[None, :, :]) ** 2
    den = ha[:, None, :] + hb[None, :, :]
    cost = 0.5 * np.where(den > 0, num / np.maximum(den, 1e-12), 0.0).sum(axis=2)
    rows, cols = linear_sum_assignment(cost)
    return float(np.clip(cost[rows, cols].mean(), 0.0, 1.0))


def elongation(points: np.ndarray | None) -> float:
    """√(λ₁/λ₂) of the contour points' covariance (1: as wide as long; None or a degenerate set: 1)."""
    if points is None or len(points) < 3:
        return 1.0
    lo, hi = np.linalg.eigvalsh(np.cov((points - points.mean(axis=0)).T))
    return float(np.sqrt(hi / lo)) if lo > 1e-9 else 1.0
