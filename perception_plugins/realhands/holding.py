"""Does a hand hold something? A logistic regression on two cues of one real hand, fitted on the
project's labelled real photographs and clip frames (``benchmarks/bench_real.py``):

- ``person_ring`` (``evidence.person_ring``): the share of person pixels in MediaPipe's selfie
  segmentation in a ring around the hand. A held cup, ball, fork or bag is mostly masked with the
  person; the background around a hand held up to show a gesture is not;
- ``flex_thumb`` (``evidence.finger_geometry``): the thumb's flexion from the 3-D keypoints.

The generated-hands classifier (``grasp``) alone does no better than answering "not holding" on real
photographs; what it still says is the grasp type, so ``combine`` keeps its belief over the five
holding types and puts this model's probability on holding. Out of sample (leave one repository out:
fitted on the other repositories' hands, ``bench_real.py --section holding``) the two cues give 19/28
photographs (always-no 18/28) and 10/12 clip frames (5/12): better, not good. The coefficients in
``holding.json`` are the fit on all labelled hands (``bench_real.py --write-holding``; the figures above are what a fit
that has not seen a repository does on it). (Those figures were on the development set alone. Fitted on the
development set and the first two held-out sets together (``bench_real._pool_items``), the two cues separate
nothing: coefficients ~0.00 and 0.02, p ~0.5 for every hand, and under leave one repository out over the three
sets the keypoint method holds 36/103 images right against always-no 47/103 (``bench_real.py --section learnt``);
``realhands.learnt`` is what ``mirror hands`` reads by default. Refitted on held-out set 3 too (172 images, 41
repositories, 13:10 UTC): coefficients 0.07 and 0.19, still weak; keypoint method under leave one repository out
83/159 against always-no 68/159 and always-yes 91/159.)
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.fileio import atomic_write, read_text
from reasoner.observations import Belief

from .evidence import GEOMETRY, finger_geometry, person_ring

__all__ = ["COLUMNS", "HoldingModel", "combine", "default_holding_model", "hand_cues", "person_mask"]

COLUMNS = ("person_ring", "flex_thumb")
MODEL_FILE = Path(__file__).with_name("holding.json")


def hand_cues(keypoints, world, mask: np.ndarray | None) -> np.ndarray:
    """(len(COLUMNS),) cues of one hand: NaN where a cue cannot be measured (no keypoints, no mask)."""
    ring = person_ring(mask, keypoints) if mask is not None and keypoints is not None else float("nan")
    geometry = finger_geometry(world) if world is not None else np.full(len(GEOMETRY), np.nan)
    return np.array([ring, geometry[GEOMETRY.index("flex_thumb")]], dtype=float)


@dataclass(frozen=True, eq=False)
class HoldingModel:
    """Standardised cues → logistic regression: ``p(row)`` the probability that the hand holds."""
    columns: tuple[str, ...]
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float
    note: str = ""

    @classmethod
    def fit(cls, x, y, columns=COLUMNS, note: str = "", C: float = 1.0, balanced: bool = True) -> HoldingModel:
        """Standardised cues (scikit-learn's ``StandardScaler``: a constant column gets scale 1) + logistic
        regression on hand rows ``x`` (n, len(columns)) and labels ``y`` (1: holds): the minimum of
        C · Σ weight · log-loss + ½‖coef‖² (L2 on the coefficients, not the intercept; weights
        n / (2 · count of the row's class) when ``balanced``, else 1): scikit-learn's ``LogisticRegression``
        objective (``class_weight="balanced"``), solved here by Newton's method in numpy (a few milliseconds:
        the grouped cross-validation fits it thousands of times; ``test_realhands_learnt_choice`` checks it
        against scikit-learn's to 1e-6)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=int)
        if x.ndim != 2 or x.shape[1] != len(columns) or len(x) != len(y) or len(set(y.tolist())) != 2:
            raise PerceptionError(f"holding model: need rows of {len(columns)} cues and both labels, got "
                                  f"{x.shape} and labels {sorted(set(y.tolist()))}")
        if not np.isfinite(x).all() or not C > 0:
            raise PerceptionError(f"holding model: cues must be finite and C > 0 (C {C})")
        mean = x.mean(axis=0)
        scale = x.std(axis=0)
        scale = np.where(scale > 10 * np.finfo(float).eps * np.maximum(np.abs(mean), 1.0), scale, 1.0)
        z = np.hstack([(x - mean) / scale, np.ones((len(x), 1))])
        counts = np.bincount(y, minlength=2).astype(float)
        weight = len(y) / (2.0 * counts[y]) if balanced else np.ones(len(y))
        reg = np.eye(z.shape[1])
        reg[-1, -1] = 0.0
        theta = np.zeros(z.shape[1])

        def loss(t):
            m = z @ t
            return C * float(weight @ (np.logaddexp(0.0, m) - y * m)) + 0.5 * float(t[:-1] @ t[:-1])

        current = loss(theta)
        for _ in range(100):
            p = 1.0 / (1.0 + np.exp(-(z @ theta)))
            grad = C * z.T @ (weight * (p - y)) + reg @ theta
            if np.abs(grad).max() < 1e-10:
                break
            hess = C * (z * (weight * p * (1 - p))[:, None]).T @ z + reg
            step = np.linalg.solve(hess + 1e-12 * np.eye(len(theta)), grad)
            for _ in range(50):                                   # halve the step until the loss falls
                trial = theta - step
                value = loss(trial)
                if value <= current:
                    break
                step = step / 2.0
            theta, current = trial, value
        return cls(tuple(columns), mean, scale, theta[:-1].copy(), float(theta[-1]), note)

    def p_many(self, x) -> np.ndarray:
        """(n,) probabilities of (n, len(columns)) rows; NaN for a row with a NaN cue."""
        x = np.asarray(x, dtype=float).reshape(-1, len(self.columns))
        z = ((x - self.mean) / self.scale) @ self.coef + self.intercept
        return 1.0 / (1.0 + np.exp(-z))

    def shifted(self, threshold: float) -> HoldingModel:
        """The same model with its decision moved: the new p is >= 0.5 exactly where the old one is >=
        ``threshold`` (the intercept less logit(threshold)); a score, no longer a calibrated probability."""
        if not 0.0 < threshold < 1.0:
            raise PerceptionError(f"holding model: threshold {threshold} is not between 0 and 1")
        return HoldingModel(self.columns, self.mean, self.scale, self.coef,
                            self.intercept - float(np.log(threshold / (1.0 - threshold))), self.note)

    def p(self, row) -> float | None:
        """The probability that a hand with these cues holds something; None when a cue is missing."""
        row = np.asarray(row, dtype=float)
        if row.shape != (len(self.columns),) or not np.isfinite(row).all():
            return None
        return float(self.p_many(row)[0])

    def to_json(self) -> str:
        return json.dumps({"format": "mirror-holding-1", "columns": list(self.columns), "mean": self.mean.tolist(),
                           "scale": self.scale.tolist(), "coef": self.coef.tolist(), "intercept": self.intercept,
                           "note": self.note}, indent=1) + "\n"

    @classmethod
    def from_json(cls, text: str, source: str = "<holding model>") -> HoldingModel:
        try:
            d = json.loads(text)
            if d.get("format") != "mirror-holding-1":
                raise ValueError(f"format {d.get('format')!r}, expected 'mirror-holding-1'")
            columns = tuple(d["columns"])
            arrays = [np.asarray(d[k], dtype=float) for k in ("mean", "scale", "coef")]
            intercept = float(d["intercept"])
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise PerceptionError(f"not a holding model: {exc}", source=source) from None
        if any(a.shape != (len(columns),) or not np.isfinite(a).all() for a in arrays) or (arrays[1] <= 0).any():
            raise PerceptionError("holding model: arrays of the wrong shape or values", source=source)
        return cls(columns, *arrays, intercept, str(d.get("note", "")))


@lru_cache(maxsize=1)
def default_holding_model() -> HoldingModel:
    """The model of ``holding.json`` (the fit on all the project's labelled real hands)."""
    model = HoldingModel.from_json(read_text(MODEL_FILE), str(MODEL_FILE))
    if model.columns != COLUMNS:
        raise PerceptionError(f"holding model: columns {model.columns}, expected {COLUMNS}", source=str(MODEL_FILE))
    return model


def write_model(model: HoldingModel, path=MODEL_FILE) -> Path:
    return atomic_write(path, model.to_json())


@lru_cache(maxsize=1)
def _segmenter():
    from .landmarker import PersonSegmenter
    return PersonSegmenter()


def person_mask(image: np.ndarray) -> np.ndarray:
    """The person mask of a BGR uint8 image (``landmarker.PersonSegmenter``, one per process)."""
    return _segmenter()(np.ascontiguousarray(image[:, :, ::-1]))


def combine(estimate, p_holding: float):
    """A ``grasp.GraspEstimate`` whose holding is ``p_holding`` (this model's) and whose belief over the
    five holding types is the keypoint classifier's, renormalised (uniform when it gave them nothing):
    Rest gets 1 - p_holding; the type said is ``grasp.grasp_code``'s (one of the five when holding)."""
    from .grasp import CODES, GraspEstimate, grasp_code
    held = [c for c in CODES if c != "Rest"]
    mass = np.array([estimate.belief[c] for c in held], dtype=float)
    share = mass / mass.sum() if mass.sum() > 0 and np.isfinite(mass).all() else np.full(len(held), 1.0 / len(held))
    belief = {"Rest": 1.0 - p_holding, **{c: float(p_holding * s) for c, s in zip(held, share)}}
    code = grasp_code(belief, p_holding >= 0.5)
    return GraspEstimate(code, float(belief[code]), p_holding >= 0.5, float(p_holding), Belief(belief))
