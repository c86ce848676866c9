"""Per-clip beliefs and intention (SPEC §8, thesis 2.3.4 and 7.3.1.2).

Clip belief: sum the per-frame classifier outputs over time and normalise (frames with NaN
outputs, e.g. an undetected hand, are skipped and counted). Intention: both hands' 7-way grasp
beliefs concatenated (14-d) → linear SVM → force / skill / casual.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sklearn.svm import LinearSVC

from reasoner.errors import PerceptionError
from reasoner.observations import Belief, GraspClass, ImageGrasp, grasp_class

INTENTIONS = ("force", "skill", "casual")
_INTENTION_OF = {GraspClass.POWER: "force", GraspClass.PRECISION: "skill", GraspClass.REST: "casual"}
IMAGE_CLASSES = tuple(g.value for g in ImageGrasp)


@dataclass(frozen=True)
class ClipBelief:
    belief: Belief
    frames_used: int
    frames_skipped: int


def clip_belief(frame_outputs, classes) -> ClipBelief:
    """Sum of per-frame probability vectors (T, K), normalised, as a Belief over ``classes``."""
    p = np.asarray(frame_outputs, dtype=float)
    if p.ndim != 2 or p.shape[1] != len(classes):
        raise PerceptionError(f"clip belief: outputs must be (frames, {len(classes)}), got {p.shape}")
    ok = np.isfinite(p).all(axis=1)
    if not ok.any():
        raise PerceptionError(f"clip belief: none of the {len(p)} frames has a usable output")
    if (p[ok] < 0).any():
        raise PerceptionError("clip belief: negative classifier output")
    total = p[ok].sum(axis=0)
    if total.sum() <= 0:
        raise PerceptionError("clip belief: outputs sum to zero")
    return ClipBelief(Belief({str(c): float(v) for c, v in zip(classes, total)}), int(ok.sum()), int((~ok).sum()))


def intention_of(left: ImageGrasp, right: ImageGrasp) -> str:
    """The generator's rule (thesis 2.3.3: force ≈ power, skill ≈ precision, casual ≈ rest): the
    stronger class of the two hands, power over precision over rest."""
    classes = {grasp_class(left), grasp_class(right)}
    for c in (GraspClass.POWER, GraspClass.PRECISION, GraspClass.REST):
        if c in classes:
            return _INTENTION_OF[c]
    raise AssertionError("unreachable")


def belief_vector(belief: Belief | dict, classes=IMAGE_CLASSES) -> np.ndarray:
    b = belief if isinstance(belief, Belief) else Belief(belief)
    return np.array([b[c] for c in classes])


@dataclass(frozen=True, eq=False)
class IntentionClassifier:
    svm: LinearSVC
    classes: tuple[str, ...] = IMAGE_CLASSES

    def predict(self, left_beliefs, right_beliefs) -> list[str]:
        x = self.features(left_beliefs, right_beliefs)
        return [str(v) for v in self.svm.predict(x)]

    def features(self, left_beliefs, right_beliefs) -> np.ndarray:
        left = np.atleast_2d(np.asarray(left_beliefs, dtype=float))
        right = np.atleast_2d(np.asarray(right_beliefs, dtype=float))
        k = len(self.classes)
        if left.shape[1:] != (k,) or right.shape != left.shape:
            raise PerceptionError(f"intention: each hand needs a {k}-way grasp belief, got {left.shape} and {right.shape}")
        return np.concatenate([left, right], axis=1)


def fit_intention(left_beliefs, right_beliefs, intentions, *, seed: int = 0, C: float = 1.0) -> IntentionClassifier:
    bad = sorted(set(intentions) - set(INTENTIONS))
    if bad:
        raise PerceptionError(f"intention: unknown labels {bad} (known: {', '.join(INTENTIONS)})")
    clf = IntentionClassifier(LinearSVC(C=C, random_state=seed))
    clf.svm.fit(clf.features(left_beliefs, right_beliefs), list(intentions))
    return clf


def generated_intention_set(n: int, *, seed: int = 0, confusion: float = 0.5, hard: bool = False):
    """Generated (left beliefs, right beliefs, intentions): each hand's true 7-type grasp drawn
    uniformly, the intention by ``intention_of``; a hand's belief is a Dirichlet draw whose mass
    on the true type is ``1 - confusion`` on average (the rest spread over the others), the
    kind of output a 59%-accurate grasp CNN gives. ``hard`` replaces each belief by its argmax
    one-hot (the thesis's "hard labels" comparison)."""
    rng = np.random.default_rng(seed)
    k = len(IMAGE_CLASSES)
    grasps = list(ImageGrasp)
    out_l, out_r, labels = [], [], []
    for _ in range(n):
        gl, gr = grasps[rng.integers(k)], grasps[rng.integers(k)]
        labels.append(intention_of(gl, gr))
        for g, out in ((gl, out_l), (gr, out_r)):
            alpha = np.full(k, confusion * 6.0 / (k - 1))
            alpha[grasps.index(g)] = (1 - confusion) * 6.0
            b = rng.dirichlet(alpha)
            if hard:
                b = np.eye(k)[np.argmax(b)]
            out.append(b)
    return np.array(out_l), np.array(out_r), labels
