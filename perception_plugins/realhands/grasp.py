"""Grasp type and "holding" from 21 real keypoints, with a classifier trained only on the
project's generated 3-D hands (``hands.poses``: posture means + joint noise through the kinematic
chain, random size and orientation).

Features: the 8 skeleton arch features of ``hands.skeleton`` (finger longitudinal arches, thumb
oblique arches) plus 4 palm-closure features (each fingertip's distance to the palm centre over
palm length): a fist and a hand closed around a handle share their arches, they differ in how far
the fingertips stay from the palm. Classes: the 6 robot grasp types (PoS PoL PoP PrS PrL Rest, the
postures of ``hands.poses.ROBOT_POSTURES``); the Rest class also gets the gestures of
``gestures.json`` (fist, thumbs-up, OK sign, victory, pointing), which close the fingers but hold
nothing. Scaler → Gaussian naive Bayes (the skeleton classifier's model). ``holding`` is the mass
off Rest. Nothing here was fitted to a real photograph.

On real photographs this does not transfer (``benchmarks/bench_real.py``): MediaPipe's keypoints of
hands that hold a spoon, a phone, a purse or a fork fall among those of relaxed hands and gestures in
these 12 features, and on the 40 holding-labelled real images (29 photographs, 18 clip frames; 16
holding) the holding accuracy is 24/40, that of answering "not holding" every time. Fitting on the
real hands themselves does no better once the test source is held out (section ``holding``: a
logistic regression on the cues of ``evidence`` fitted on the other repositories' hands): finger
geometry from the 3-D keypoints 26/40, object evidence next to the hand (the gap between fingers and
palm unlike the hand's colour, its edges, its colour against the background ring) 19/40, both 21/40,
thumb flexion alone 27/40; with the 12 ``[extra]`` photographs held out, 8-10 of 12 against 8 for
always-no. Power vs precision is no more separable: on the 12 labelled power/precision images the
thumb-index distance and finger flexion of cup-wrapping hands (power) and block- or stone-pinching
hands (precision) overlap. The signal is not in these keypoints or these colour cues: telling an
object in the hand needs an object detector or segmentation, and none ships offline. What the
classifier does tell apart is a fist or thumbs-up (not holding) from a hand around something large.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch
from sklearn.naive_bayes import GaussianNB
from sklearn.preprocessing import StandardScaler

from reasoner.observations import Belief, GraspClass, RobotGrasp, grasp_class

from ..hands.kinematics import DIGITS, LANDMARK_NAMES, landmarks
from ..hands.poses import (
    ROBOT_POSTURES,
    PoseNoise,
    generate_poses,
    place,
)
from ..hands.skeleton import arch_features, check_keypoints

__all__ = ["GraspEstimate", "KeypointGraspModel", "closure_features", "default_grasp_model", "grasp_features"]

_L = {n: i for i, n in enumerate(LANDMARK_NAMES)}
_TIPS = ("index_tip", "middle_tip", "ring_tip", "pinky_tip")
_PALM = ("wrist", "index_mcp", "middle_mcp", "ring_mcp", "pinky_mcp")
CODES = tuple(g.code for g in RobotGrasp)


def closure_features(keypoints) -> np.ndarray:
    """(T, 4): each fingertip's distance to the palm centre (mean of wrist and MCPs) / palm length."""
    kp, ok = check_keypoints(keypoints)
    centre = kp[:, [_L[n] for n in _PALM]].mean(axis=1)
    palm = np.linalg.norm(kp[:, _L["middle_mcp"]] - kp[:, _L["wrist"]], axis=1)
    palm = np.where(palm > 1e-9, palm, np.nan)
    d = np.stack([np.linalg.norm(kp[:, _L[t]] - centre, axis=1) for t in _TIPS], axis=1) / palm[:, None]
    d[~ok] = np.nan
    return d


def grasp_features(keypoints) -> np.ndarray:
    """(T, 12): arch features then closure features."""
    return np.concatenate([arch_features(keypoints), closure_features(keypoints)], axis=1)


@lru_cache(maxsize=1)
def gesture_postures() -> dict[str, np.ndarray]:
    raw = json.loads(Path(__file__).with_name("gestures.json").read_text(encoding="utf-8"))
    return {name: np.radians(np.array([a for d in DIGITS for a in digits[d]], dtype=float))
            for name, digits in raw.items() if not name.startswith("_")}


def _gesture_poses(n: int, seed: int, noise: PoseNoise) -> np.ndarray:
    """n generated gesture poses (3-D), drawn uniformly among ``gestures.json``."""
    rng = np.random.default_rng(seed)
    table = gesture_postures()
    names = sorted(table)
    mean = np.stack([table[names[i]] for i in rng.integers(0, len(names), size=n)])
    angles = np.clip(mean + rng.normal(scale=np.radians(noise.joint_noise_deg), size=mean.shape),
                     np.radians(-30), np.radians(120))
    return place(landmarks(torch.from_numpy(angles)).numpy(), rng, noise, 3)


@dataclass(frozen=True)
class GraspEstimate:
    """One hand's grasp: a 6-type code, its belief, whether it holds something (and how sure)."""
    grasp: str
    p: float
    holding: bool
    p_holding: float
    belief: Belief

    @property
    def grasp_class(self) -> GraspClass:
        return grasp_class(next(g for g in RobotGrasp if g.code == self.grasp))


@dataclass(frozen=True, eq=False)
class KeypointGraspModel:
    scaler: StandardScaler
    bayes: GaussianNB

    def predict_proba(self, keypoints) -> np.ndarray:
        """(T, 6) beliefs over ``CODES`` (NaN rows where the keypoints are unusable)."""
        f = grasp_features(keypoints)
        ok = np.isfinite(f).all(axis=1)
        out = np.full((len(f), len(CODES)), np.nan)
        if ok.any():
            p = self.bayes.predict_proba(self.scaler.transform(f[ok]))
            order = [list(self.bayes.classes_).index(c) for c in CODES]
            out[ok] = p[:, order]
        return out

    def estimate(self, keypoints) -> GraspEstimate | None:
        """The grasp of one hand (21, 2|3) keypoints; None when they are unusable."""
        p = self.predict_proba(keypoints)[0]
        if not np.isfinite(p).all():
            return None
        i = int(np.argmax(p))
        rest = float(p[CODES.index("Rest")])
        return GraspEstimate(CODES[i], float(p[i]), rest < 0.5, 1.0 - rest,
                             Belief({c: float(v) for c, v in zip(CODES, p)}))


@lru_cache(maxsize=2)
def default_grasp_model(seed: int = 0, n_per_class: int = 400) -> KeypointGraspModel:
    """Trained on generated 3-D hands (``ROBOT_POSTURES`` + gestures as Rest), cached per process."""
    noise = PoseNoise(max_rotation_deg=180.0)
    kp, labels = generate_poses(ROBOT_POSTURES, n_per_class, seed=seed, dims=3, noise=noise)
    gestures = _gesture_poses(n_per_class, seed + 1, noise)
    x = grasp_features(np.concatenate([kp, gestures]))
    y = np.array([g.code for g in labels] + ["Rest"] * len(gestures))
    ok = np.isfinite(x).all(axis=1)
    scaler = StandardScaler().fit(x[ok])
    bayes = GaussianNB().fit(scaler.transform(x[ok]), y[ok])
    return KeypointGraspModel(scaler, bayes)
