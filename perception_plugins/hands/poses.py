"""Generated hand poses: posture means (``postures.json``) + Gaussian joint noise, pushed through
the kinematic chain, then a random hand size, orientation, position and keypoint noise.

How the data is made (stated for every figure that uses it): joint angles ~ N(posture mean,
``joint_noise_deg``) per joint, clipped to [-30°, 120°]; hand length uniform in [0.16, 0.21] m;
orientation a random rotation of at most ``max_rotation_deg`` about a uniformly random axis;
keypoint noise N(0, ``keypoint_noise``·hand length) per coordinate; 2-D poses drop z after
rotation (orthographic camera looking along -z).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from reasoner.observations import ImageGrasp, RobotGrasp, SkeletonGrasp

from .kinematics import DIGITS, JOINTS, landmarks


@lru_cache(maxsize=1)
def postures() -> dict[str, np.ndarray]:
    """Posture name → (20,) mean joint angles in radians, ``JOINTS`` order."""
    raw = json.loads((Path(__file__).with_name("postures.json")).read_text(encoding="utf-8"))
    out = {}
    for name, digits in raw.items():
        if name.startswith("_"):
            continue
        out[name] = np.radians(np.array([a for d in DIGITS for a in digits[d]], dtype=float))
    return out


# Which postures realise each grasp type of the three taxonomies (several: drawn uniformly).
SKELETON_POSTURES = {SkeletonGrasp.REST: ("relaxed",), SkeletonGrasp.FIRM: ("cylindrical",),
                     SkeletonGrasp.DELICATE: ("pinch",), SkeletonGrasp.EXTENSION: ("flat",)}
IMAGE_POSTURES = {ImageGrasp.POWER_CYLINDRICAL: ("cylindrical",), ImageGrasp.POWER_SPHERICAL: ("spherical",),
                  ImageGrasp.POWER_HOOK: ("hook",), ImageGrasp.PRECISION_PINCH: ("pinch",),
                  ImageGrasp.PRECISION_TRIPOD: ("tripod",), ImageGrasp.PRECISION_LUMBRICAL: ("lumbrical",),
                  ImageGrasp.REST: ("relaxed", "flat")}
ROBOT_POSTURES = {RobotGrasp.POWER_SMALL: ("cylindrical",), RobotGrasp.POWER_LARGE: ("large_wrap",),
                  RobotGrasp.POWER_SPHERICAL: ("spherical",), RobotGrasp.PRECISION_SMALL: ("pinch", "tripod"),
                  RobotGrasp.PRECISION_LARGE: ("lumbrical",), RobotGrasp.REST: ("relaxed", "flat")}


@dataclass(frozen=True)
class PoseNoise:
    joint_noise_deg: float = 8.0
    keypoint_noise: float = 0.01
    max_rotation_deg: float = 180.0
    hand_length: tuple[float, float] = (0.16, 0.21)


def random_rotations(n: int, rng: np.random.Generator, max_deg: float) -> np.ndarray:
    """(n, 3, 3) rotations about uniform random axes by angles uniform in [0, max_deg]."""
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = np.radians(rng.uniform(0.0, max_deg, size=n))
    k = np.zeros((n, 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    k = k - k.transpose(0, 2, 1)
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3)[None] + s * k + (1 - c) * (k @ k)


def sample_angles(posture_names, rng: np.random.Generator, noise_deg: float) -> np.ndarray:
    """Joint angles (n, 20) around the named postures' means."""
    table = postures()
    mean = np.stack([table[p] for p in posture_names])
    angles = mean + rng.normal(scale=math.radians(noise_deg), size=mean.shape)
    return np.clip(angles, math.radians(-30), math.radians(120))


def place(points: np.ndarray, rng: np.random.Generator, noise: PoseNoise, dims: int,
          rotations: np.ndarray | None = None, lengths: np.ndarray | None = None,
          shift: np.ndarray | None = None) -> np.ndarray:
    """Scale, rotate, translate unit-hand landmarks (n, 21, 3); add keypoint noise; keep ``dims``."""
    n = points.shape[0]
    lengths = rng.uniform(*noise.hand_length, size=n) if lengths is None else lengths
    rot = random_rotations(n, rng, noise.max_rotation_deg) if rotations is None else rotations
    shift = rng.uniform(-0.3, 0.3, size=(n, 1, 3)) if shift is None else shift
    out = np.einsum("nij,nkj->nki", rot, points) * lengths[:, None, None] + shift
    out = out + rng.normal(scale=1.0, size=out.shape) * noise.keypoint_noise * lengths[:, None, None]
    return out[..., :dims]


def generate_poses(taxonomy: dict, n_per_class: int, *, seed: int = 0, dims: int = 3,
                   noise: PoseNoise = PoseNoise()) -> tuple[np.ndarray, list]:
    """Labelled keypoints (N, 21, dims) and their grasp labels, classes in ``taxonomy`` order."""
    if dims not in (2, 3):
        raise ValueError(f"dims must be 2 or 3, got {dims}")
    rng = np.random.default_rng(seed)
    names, labels = [], []
    for grasp, options in taxonomy.items():
        picks = rng.integers(0, len(options), size=n_per_class)
        names += [options[i] for i in picks]
        labels += [grasp] * n_per_class
    angles = sample_angles(names, rng, noise.joint_noise_deg)
    import torch
    unit = landmarks(torch.from_numpy(angles)).numpy()
    return place(unit, rng, noise, dims), labels


@dataclass(frozen=True)
class PoseSequence:
    """A generated hand sequence: keypoints per frame, true label per frame, true events."""
    keypoints: np.ndarray                 # (T, 21, dims)
    labels: tuple                         # per-frame grasp label (the segment's; transitions split at midpoint)
    events: tuple[tuple[int, str], ...]   # (frame, "Grasp" | "Ungrasp")


def generate_sequence(segments, *, transition: int = 8, seed: int = 0, dims: int = 3,
                      noise: PoseNoise = PoseNoise(), taxonomy: dict = SKELETON_POSTURES,
                      rest=SkeletonGrasp.REST) -> PoseSequence:
    """One hand holding each (grasp, frames) segment in turn, joint angles blended linearly over
    ``transition`` frames between segments; a fixed hand size and a slowly drifting orientation.
    True events: ``Grasp`` at the midpoint of a rest→grasp blend, ``Ungrasp`` at grasp→rest."""
    rng = np.random.default_rng(seed)
    means = [sample_angles([taxonomy[g][0]], rng, noise.joint_noise_deg / 2)[0] for g, _ in segments]
    frames, labels, events = [], [], []
    for i, (grasp, length) in enumerate(segments):
        for t in range(length):
            frames.append(means[i])
            labels.append(grasp)
        if i + 1 < len(segments):
            nxt = segments[i + 1][0]
            for t in range(transition):
                w = (t + 1) / (transition + 1)
                frames.append((1 - w) * means[i] + w * means[i + 1])
                labels.append(grasp if w < 0.5 else nxt)
            mid = len(frames) - transition + (transition - 1) // 2
            if grasp == rest and nxt != rest:
                events.append((mid, "Grasp"))
            elif grasp != rest and nxt == rest:
                events.append((mid, "Ungrasp"))
    angles = np.stack(frames) + rng.normal(scale=math.radians(2.0), size=(len(frames), len(JOINTS)))
    import torch
    unit = landmarks(torch.from_numpy(angles)).numpy()
    n = len(frames)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    base = random_rotations(1, rng, min(noise.max_rotation_deg, 60.0))[0]
    drift = np.stack([_axis_angle(axis, math.radians(20.0) * t / max(n - 1, 1)) @ base for t in range(n)])
    length = np.full(n, rng.uniform(*noise.hand_length))
    kp = place(unit, rng, noise, dims, rotations=drift, lengths=length,
               shift=np.broadcast_to(rng.uniform(-0.3, 0.3, size=(1, 1, 3)), (n, 1, 3)))
    return PoseSequence(kp, tuple(labels), tuple(events))


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)
