"""Fine segmentation by grasp evolution (SPEC §8, thesis 2.3.6): each hand's most likely grasp
per frame, a 1-D mode filter over a window δ, a boundary wherever either hand's label changes;
a detected key frame is correct within ``tolerance`` (10) frames of a true one (one-to-one)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reasoner.errors import PerceptionError

from ..hands.events import mode_filter


def grasp_boundaries(left_labels, right_labels, window: int = 9) -> list[int]:
    """Frames where either hand's mode-filtered label differs from the previous frame's."""
    if len(left_labels) != len(right_labels):
        raise PerceptionError(f"segmentation: hands have {len(left_labels)} and {len(right_labels)} frames")
    lf, rf = mode_filter(list(left_labels), window), mode_filter(list(right_labels), window)
    return [t for t in range(1, len(lf)) if lf[t] != lf[t - 1] or rf[t] != rf[t - 1]]


@dataclass(frozen=True)
class BoundaryScore:
    true_positives: int
    detections: int
    truths: int

    @property
    def precision(self) -> float:
        return self.true_positives / self.detections if self.detections else 0.0

    @property
    def recall(self) -> float:
        return self.true_positives / self.truths if self.truths else 0.0


def score_boundaries(detected, truth, tolerance: int = 10) -> BoundaryScore:
    """Greedy one-to-one matching by distance: a detection is correct when within ``tolerance``
    frames of a still unmatched true key frame."""
    pairs = sorted((abs(d - t), i, j) for i, d in enumerate(detected) for j, t in enumerate(truth)
                   if abs(d - t) <= tolerance)
    used_d, used_t = set(), set()
    for _, i, j in pairs:
        if i not in used_d and j not in used_t:
            used_d.add(i)
            used_t.add(j)
    return BoundaryScore(len(used_d), len(detected), len(truth))


def generated_label_sequences(n_segments: int = 6, *, classes=tuple(range(7)), seed: int = 0,
                              min_len: int = 25, max_len: int = 70, flip: float = 0.2):
    """Two hands' label sequences with true key frames: segments of random length, at each
    boundary one or both hands change grasp; each frame's label is replaced by a random other
    class with probability ``flip`` (classifier noise). Returns (left, right, true boundaries)."""
    rng = np.random.default_rng(seed)
    classes = list(classes)
    left, right, bounds = [], [], []
    gl, gr = rng.choice(classes), rng.choice(classes)
    for s in range(n_segments):
        if s:
            bounds.append(len(left))
            which = rng.integers(3)
            if which in (0, 2):
                gl = rng.choice([c for c in classes if c != gl])
            if which in (1, 2):
                gr = rng.choice([c for c in classes if c != gr])
        n = int(rng.integers(min_len, max_len + 1))
        left += [gl] * n
        right += [gr] * n
    noisy = []
    for seq in (left, right):
        out = list(seq)
        for t in range(len(out)):
            if rng.random() < flip:
                out[t] = rng.choice([c for c in classes if c != out[t]])
        noisy.append([int(v) for v in out])
    return noisy[0], noisy[1], bounds
