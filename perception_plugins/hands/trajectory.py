"""Trajectory action features (SPEC §8): per hand the first 4 real Fourier coefficients of x, y, z
(24-d for two hands) plus the mean frame-to-frame velocity per axis (6-d): 30-d, classified into
actions (Cut, Saw, ...) by an RBF support-vector machine on standardised features.

"Real Fourier coefficient" is read as the magnitude of the k-th DFT term (k = 1..4) of the
mean-removed coordinate, divided by the number of frames: invariant to where the action happens
and to its phase. 2-D tracks get z = 0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from reasoner.errors import PerceptionError

N_COEFFS = 4
FEATURE_DIM = 2 * (3 * N_COEFFS + 3)


def _track(track, where: str) -> np.ndarray:
    arr = np.asarray(track, dtype=float)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise PerceptionError(f"{where}: a hand track must have shape (frames, 2|3), got {arr.shape}")
    if arr.shape[0] < 2:
        raise PerceptionError(f"{where}: a hand track needs at least 2 frames, got {arr.shape[0]}")
    if arr.shape[1] == 2:
        arr = np.concatenate([arr, np.zeros((arr.shape[0], 1))], axis=1)
    ok = np.isfinite(arr).all(axis=1)
    if ok.sum() < 2:
        raise PerceptionError(f"{where}: fewer than 2 finite frames")
    if not ok.all():  # occluded frames: linear interpolation over time
        t = np.arange(arr.shape[0])
        arr = np.stack([np.interp(t, t[ok], arr[ok, k]) for k in range(3)], axis=1)
    return arr


def hand_features(track) -> np.ndarray:
    """15-d features of one hand track (frames, 2|3): 12 Fourier magnitudes + 3 mean velocities."""
    arr = _track(track, "hand track")
    n = arr.shape[0]
    spec = np.abs(np.fft.rfft(arr - arr.mean(axis=0), axis=0)) / n
    coeffs = np.zeros((N_COEFFS, 3))
    k = min(N_COEFFS, spec.shape[0] - 1)
    coeffs[:k] = spec[1:k + 1]
    velocity = np.diff(arr, axis=0).mean(axis=0)
    return np.concatenate([coeffs.T.ravel(), velocity])


def trajectory_features(left_track, right_track) -> np.ndarray:
    """The 30-d feature of both hands between grasp onset and release."""
    return np.concatenate([hand_features(left_track), hand_features(right_track)])


@dataclass(frozen=True, eq=False)
class ActionClassifier:
    """Standardiser + RBF SVM over 30-d trajectory features."""
    model: object
    actions: tuple[str, ...]

    def predict(self, features) -> list[str]:
        x = np.atleast_2d(np.asarray(features, dtype=float))
        if x.shape[1] != FEATURE_DIM:
            raise PerceptionError(f"action classifier: features must be {FEATURE_DIM}-d, got {x.shape[1]}")
        return [str(a) for a in self.model.predict(x)]


def fit_action_classifier(features, actions, *, seed: int = 0) -> ActionClassifier:
    x = np.asarray(features, dtype=float)
    if x.ndim != 2 or x.shape[1] != FEATURE_DIM:
        raise PerceptionError(f"action classifier: features must be (n, {FEATURE_DIM}), got {x.shape}")
    if len(set(actions)) < 2:
        raise PerceptionError("action classifier: need examples of at least 2 actions")
    model = make_pipeline(StandardScaler(), SVC(kernel="rbf", C=10.0, random_state=seed))
    model.fit(x, list(actions))
    return ActionClassifier(model, tuple(str(c) for c in model.classes_))


# ------------------------------------------------------------------ generated trajectories

# Tool-hand motion per action: (axis weights of the oscillation, strokes per second, amplitude m,
# drift m/s per axis); the other hand holds the patient nearly still. Our choice of prototypes:
# cut = vertical strokes, saw = strokes along the blade (x, y), stir = circles in the table plane,
# spread = slow wide strokes across (x), pour = lift then tilt forward, transfer = carry along x.
ACTION_MOTIONS = {
    "Cut": dict(osc=((0, 0, 1),), freq=1.6, amp=0.05, drift=(0.0, 0.0, 0.0)),
    "Saw": dict(osc=((1, 0.6, 0),), freq=2.0, amp=0.05, drift=(0.0, 0.0, 0.0)),
    "Stir": dict(osc=((1, 0, 0), (0, 1, 0)), freq=1.0, amp=0.05, drift=(0.0, 0.0, 0.0)),
    "Spread": dict(osc=((1, 0, 0),), freq=0.7, amp=0.08, drift=(0.0, 0.0, 0.0)),
    "Pour": dict(osc=((0, 0, 1),), freq=0.25, amp=0.08, drift=(0.0, 0.04, 0.0)),
    "Transfer": dict(osc=(), freq=0.0, amp=0.0, drift=(0.15, 0.0, 0.05)),
}


def generate_trajectory(action: str, *, frames: int = 60, fps: float = 30.0, seed: int = 0,
                        noise: float = 0.004, tool_hand: str = "right") -> tuple[np.ndarray, np.ndarray]:
    """(left, right) tracks of ``frames`` 3-D positions (m) for a generated ``action``: the tool hand
    moves by the prototype with random frequency (±50%), amplitude (±30%), phase and start; the
    other hand holds still; both get N(0, noise) jitter."""
    if action not in ACTION_MOTIONS:
        raise PerceptionError(f"unknown generated action {action!r} (known: {', '.join(ACTION_MOTIONS)})")
    spec = ACTION_MOTIONS[action]
    rng = np.random.default_rng(seed)
    t = np.arange(frames) / fps
    freq = spec["freq"] * rng.uniform(0.5, 1.5)
    amp = spec["amp"] * rng.uniform(0.7, 1.3)
    phase = rng.uniform(0, 2 * np.pi)
    tool = np.tile(rng.uniform(-0.2, 0.2, size=3), (frames, 1))
    for i, axis in enumerate(spec["osc"]):
        wave = np.sin(2 * np.pi * freq * t + phase + i * np.pi / 2)
        tool += amp * wave[:, None] * np.asarray(axis, float)[None]
    tool += np.asarray(spec["drift"])[None] * t[:, None] * rng.uniform(0.7, 1.3)
    other = np.tile(rng.uniform(-0.2, 0.2, size=3), (frames, 1))
    tool += rng.normal(scale=noise, size=tool.shape)
    other += rng.normal(scale=noise, size=other.shape)
    return (other, tool) if tool_hand == "right" else (tool, other)


def generated_action_set(actions=("Cut", "Saw", "Stir", "Spread", "Pour", "Transfer"), n_per_action: int = 40,
                         *, seed: int = 0, plane: str = "xyz", frames=(40, 91)) -> tuple[np.ndarray, list[str]]:
    """Features and labels of generated trajectories (lengths uniform in ``frames``). ``plane``
    "xz" keeps what a camera facing the table sees (x across, z up) as 2-D tracks."""
    if plane not in ("xyz", "xz"):
        raise PerceptionError(f"plane must be 'xyz' or 'xz', got {plane!r}")
    rng = np.random.default_rng(seed)
    feats, labels = [], []
    for a in actions:
        for _ in range(n_per_action):
            left, right = generate_trajectory(a, frames=int(rng.integers(*frames)), seed=int(rng.integers(1 << 31)))
            if plane == "xz":
                left, right = left[:, [0, 2]], right[:, [0, 2]]
            feats.append(trajectory_features(left, right))
            labels.append(a)
    return np.stack(feats), labels
