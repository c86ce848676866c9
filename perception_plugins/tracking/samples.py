"""The attention field of SPEC §6: a weighted set of N ellipse samples s = {x, y, ẋ, ẏ, Hx, Hy, Ḣx, Ḣy}.

SELECT resamples by π (systematic resampling), PROPAGATE applies the constant-velocity model
s_t = A s_{t−1} + w_{t−1} (or the optical flow in place of the velocity term), OBSERVE weighs each
sample by the Bhattacharyya coefficient of its kernel-weighted histogram against the target
model: π ∝ (1/(√(2π)σ)) exp(−(1 − ρ)/(2σ²)), σ = 0.2.
"""
from __future__ import annotations

import numpy as np

from .colour import batch_similarity

__all__ = ["X", "Y", "VX", "VY", "HX", "HY", "VHX", "VHY", "init_samples", "samples_in_mask", "select", "propagate",
           "observe", "transition_matrix"]

X, Y, VX, VY, HX, HY, VHX, VHY = range(8)


def transition_matrix() -> np.ndarray:
    """The constant-velocity A (8×8): position += velocity, half-axes += their rate."""
    a = np.eye(8)
    a[X, VX] = a[Y, VY] = a[HX, VHX] = a[HY, VHY] = 1.0
    return a


_A_T = transition_matrix().T


def init_samples(rng: np.random.Generator, n: int, centre, axes, velocity=(0.0, 0.0), spread: float = 0.15) -> np.ndarray:
    """N samples around an ellipse: positions spread by ``spread``·axes, sizes by 5%."""
    s = np.zeros((n, 8), np.float64)
    ax, ay = max(float(axes[0]), 1.5), max(float(axes[1]), 1.5)
    s[:, X] = centre[0] + rng.normal(0, spread * ax, n)
    s[:, Y] = centre[1] + rng.normal(0, spread * ay, n)
    s[:, VX], s[:, VY] = velocity
    s[:, HX] = ax * np.exp(rng.normal(0, 0.05, n))
    s[:, HY] = ay * np.exp(rng.normal(0, 0.05, n))
    return s


def samples_in_mask(rng: np.random.Generator, n: int, mask: np.ndarray, axes, offset=(0, 0),
                    velocity=(0.0, 0.0), part: float = 0.35) -> np.ndarray:
    """N samples centred on pixels drawn uniformly from ``mask`` (its (0, 0) at ``offset``), each a
    local ellipse of ``part`` × the object's half-axes: the attention field covers the object, so
    the tracked points seed every part of it (and each piece when it divides)."""
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        raise ValueError("empty mask")
    pick = rng.integers(0, len(xs), n)
    s = np.zeros((n, 8), np.float64)
    s[:, X] = xs[pick] + offset[0] + rng.random(n) - 0.5
    s[:, Y] = ys[pick] + offset[1] + rng.random(n) - 0.5
    s[:, VX], s[:, VY] = velocity
    s[:, HX] = max(1.5, part * float(axes[0])) * np.exp(rng.normal(0, 0.05, n))
    s[:, HY] = max(1.5, part * float(axes[1])) * np.exp(rng.normal(0, 0.05, n))
    return s


def select(rng: np.random.Generator, samples: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Systematic resampling by π."""
    n = len(samples)
    c = np.cumsum(weights)
    c /= c[-1]
    idx = np.searchsorted(c, (rng.random() + np.arange(n)) / n)
    return samples[np.minimum(idx, n - 1)]


def propagate(rng: np.random.Generator, samples: np.ndarray, size: tuple[int, int], pos_noise: float = 0.12,
              vel_noise: float = 0.6, size_noise: float = 0.04, flow: np.ndarray | None = None) -> np.ndarray:
    """s_t = A s_{t−1} + w. With ``flow`` (H×W×2), the velocity term is the flow at each sample."""
    w, h = size
    s = samples.copy()
    if flow is not None:
        xi = np.clip(s[:, X].astype(int), 0, w - 1)
        yi = np.clip(s[:, Y].astype(int), 0, h - 1)
        s[:, VX], s[:, VY] = flow[yi, xi, 0], flow[yi, xi, 1]
    s = s @ _A_T
    n = len(s)
    scale = 0.5 * (s[:, HX] + s[:, HY])
    s[:, X] += rng.normal(0, 1, n) * (pos_noise * scale + 0.5)
    s[:, Y] += rng.normal(0, 1, n) * (pos_noise * scale + 0.5)
    s[:, VX] += rng.normal(0, vel_noise, n)
    s[:, VY] += rng.normal(0, vel_noise, n)
    s[:, HX] *= np.exp(rng.normal(0, size_noise, n))
    s[:, HY] *= np.exp(rng.normal(0, size_noise, n))
    s[:, VHX] *= 0.5
    s[:, VHY] *= 0.5
    s[:, HX] = np.clip(s[:, HX], 1.5, 0.5 * w)
    s[:, HY] = np.clip(s[:, HY], 1.5, 0.5 * h)
    s[:, X] = np.clip(s[:, X], 0, w - 1)
    s[:, Y] = np.clip(s[:, Y], 0, h - 1)
    return s


def observe(samples: np.ndarray, bins: np.ndarray, model_hist: np.ndarray, sigma: float = 0.2):
    """Bhattacharyya ρ of every sample and the normalised weights π (returns ``(rho, pi)``)."""
    rho = np.clip(batch_similarity(bins, samples[:, [X, Y, HX, HY]], model_hist), 0.0, 1.0)
    pi = np.exp(-(1.0 - rho) / (2 * sigma * sigma)) / (np.sqrt(2 * np.pi) * sigma)
    total = pi.sum()
    pi = pi / total if total > 0 else np.full(len(pi), 1.0 / len(pi))
    return rho, pi
