"""Holding and power/precision learnt from real photographs (issue 23): two small models (each a logistic
regression, ``holding.HoldingModel``: scaler + L2, class-balanced or not, or a depth-2 ``TreeModel``, as
``STORED`` says) on cues of each found hand, fitted by
``benchmarks/bench_real.py --write-holding`` on the development photographs and clip frames and held-out
sets 1, 2 and 3 (never set 4), stored as plain JSON in ``learnt_hands.json`` (no pickle).

A hand's cues (``FEATURES``; NaN where one cannot be measured: a hand the body pose placed has no
keypoints) are

- ``app_hold``, ``app_power``: the appearance SVM's one-vs-rest decision values on the hand's crop
  (``grasp.AppearanceGraspModel``, rendered hands only): best holding type minus Rest, best power type
  minus best precision type;
- ``kp_hold``, ``kp_power``: the generated-hands keypoint classifier's belief (``grasp.KeypointGraspModel``):
  the logit of its mass off Rest (clipped to ±20), and P(power | holding);
- finger geometry of the ``grasp.retarget``-ed metric keypoints (``evidence.GEOMETRY``: flexions,
  thumb-index gap, thumb-to-tips and tips-to-palm over palm length);
- the image next to the hand (``evidence.IMAGE``, among them the object-in-hand cue: gap and thumb-index
  pixels unlike both the hand's colour and the local background ring's);
- ``person_ring`` (``evidence.person_ring``), ``rel_size`` (the box's side over the image's longer side).

A model uses the columns it names; a NaN cue is replaced by the fit's mean of it (a standardised 0).
The image's answer is ``evaluate.image_truth``'s rule as for every other method (holds when any hand
holds; the class that of the hand most likely to hold). Which hand of a holding image holds is not
labelled: the fit takes the largest found hand as the holder (``HOLDER``; one-hand images only: worse).

Chosen and measured leave one repository out (``bench_real.py --section learnt``, 13:04 UTC, detector frozen by
task B at d686f59: 172 images of the development photos and clip frames and held-out sets 1, 2 and 3, 41
repositories; each image answered by a fit without its repository). What a model is fitted as is a
``LearntChoice``; ``STORED`` is the choice of ``bench_real.LEARNT_GRID`` (holding columns x holder x logistic
balanced / unbalanced / depth-2 tree, then power columns x logistic balanced / unbalanced at thresholds 0.5, 0.3,
0.15 / tree) on the whole pool by 4-fold grouped CV: holding ``app_hold`` + ``kp_hold`` + the object-in-hand cue
(``gap_object``, ``pinch_object``), class-balanced logistic, largest hand as holder; power ``app_power`` +
``kp_power``, logistic without class balance, threshold 0.5. Holding, then power/precision, over all 159 / 77
labelled images: the same choice made again inside each outer fold (NESTED: the honest figure of choosing)
103/159 = 64.8 % and 39/77 = 50.6 %; the stored choice's own grouped CV 105/159 and 38/77 (chosen on these
folds); always-yes 91/159 and 54/77 (power every time), always-no 68/159 and 0/77, the appearance rule 92/159
and 23/77, the keypoint method with person+thumb holding fitted per fold 83/159 and 24/77, the model shipped
before (dev + held-out 1 + 2, in sample there) 108/159 and 36/77. Per set (nested, holding): development photos
15/28 (always-no 18/28), frames 6/12, held-out 1 25/36, held-out 2 17/27 (always-yes 19/27), held-out 3 40/56.
So holding beats both trivial answers pooled but not on every set, and on power/precision nothing beats
always-yes: an image's class counts only when its holding is said too (``evaluate.image_truth``), and always-yes
says holding everywhere. Tried and not kept (same run, grouped CV, the rest as the previous app+kp choice, ALL
holding / power): the previous app+kp itself 108/159 and 39/77 (as good under leave-one-out; the 4-fold grid on
the whole pool preferred the object cue, and choosing between them on these folds would be the selection the
nested row prices); all image cues 108/159 and app+kp+object+person 108/159 likewise; a depth-2 tree for
holding 97/159 (41/77); logistic without class balance 89/159; finger geometry with app+kp 96/159; the person
ring with app+kp 91/159; the object cue alone 101/159; power thresholds 0.3 / 0.15 38/77, the thumb gap 38/77, a
power tree 37/77, the unbalanced kp_power logistic 35/77. The nested choice varied between folds
(app+kp+object or app+kp, logistic or tree): a weak, unstable signal (largest holding AUC of one cue on a
hand, ``gap_vs_ring``, 0.68). The holding figure is far from the 85 % goal; most real hands get p 0.4-0.65.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.fileio import atomic_write, read_text
from reasoner.observations import Belief, GraspClass, RobotGrasp, grasp_class

from .evidence import GEOMETRY, IMAGE, finger_geometry, image_evidence, person_ring
from .holding import HoldingModel

__all__ = [
    "FEATURES",
    "MODEL_FILE",
    "LearntChoice",
    "LearntHands",
    "TreeModel",
    "default_learnt_model",
    "fit_learnt",
    "hand_rows",
    "image_answer",
    "learnt_estimate",
    "learnt_readings",
    "training_hands",
    "write_learnt",
]

FEATURES = ("app_hold", "app_power", "kp_hold", "kp_power") + GEOMETRY + IMAGE + ("person_ring", "rel_size")
MODEL_FILE = Path(__file__).with_name("learnt_hands.json")
#: the regularisation (inverse L2 strength) of the logistic parts
C_HOLDING = 1.0
C_POWER = 1.0
#: which hand of a holding image is taken as the holder when fitting (``training_hands``)
HOLDERS = ("one", "largest")


@dataclass(frozen=True)
class LearntChoice:
    """What a learnt model is fitted as: each part's columns, kind (``KINDS``) and class balance, the holder
    rule, and the power part's threshold (power where its P(power) >= it: see ``fit_learnt``)."""
    holding: tuple[str, ...]
    power: tuple[str, ...]
    holder: str = "largest"
    holding_kind: str = "logistic"
    holding_balanced: bool = True
    power_kind: str = "logistic"
    power_balanced: bool = True
    power_threshold: float = 0.5

    def fit(self, images, note: str = "") -> LearntHands:
        """``fit_learnt`` on ``images`` with this choice."""
        return fit_learnt(images, self.holding, self.power, C_holding=C_HOLDING, C_power=C_POWER, holder=self.holder,
                          note=note, holding_kind=self.holding_kind, power_kind=self.power_kind,
                          holding_balanced=self.holding_balanced, power_balanced=self.power_balanced,
                          power_threshold=self.power_threshold)

    def describe(self) -> str:
        def part(columns, kind, balanced):
            return f"{'+'.join(columns)} ({kind}{', balanced' if balanced else ''})"
        return (f"holding {part(self.holding, self.holding_kind, self.holding_balanced)}, holder {self.holder}; "
                f"power {part(self.power, self.power_kind, self.power_balanced)}, threshold {self.power_threshold:g}")


#: the stored fit's choice, made on the leave-one-repository-out figures of ``bench_real.py`` section ``learnt``
#: only (``bench_real.LEARNT_GRID``)
STORED = LearntChoice(("app_hold", "kp_hold", "gap_object", "pinch_object"), ("app_power", "kp_power"), "largest",
                      "logistic", True, "logistic", False, 0.5)
HOLDING_COLUMNS = STORED.holding
POWER_COLUMNS = STORED.power
HOLDER = STORED.holder
FORMAT = "mirror-learnt-hands-1"
_POWER = tuple(g.code for g in RobotGrasp if grasp_class(g) == GraspClass.POWER)
_PRECISION = tuple(g.code for g in RobotGrasp if grasp_class(g) == GraspClass.PRECISION)


def appearance_scores(look, image: np.ndarray, box) -> dict[str, float]:
    """The appearance SVM's one-vs-rest decision value of each code on the crop of ``box``."""
    import cv2

    from .grasp import hand_crop
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    d = np.asarray(look.hog.svm.decision_function(look.hog.histograms([hand_crop(grey, box)])), float).reshape(-1)
    return dict(zip((str(c) for c in look.hog.svm.classes_), d.tolist()))


def hand_rows(image: np.ndarray, hands, mask: np.ndarray | None, *, look=None, keypoint_model=None,
              scores=None) -> np.ndarray:
    """(len(hands), len(FEATURES)) cues of the found ``hands`` of a BGR uint8 ``image`` (``mask``: its person
    mask, 0/1 or probabilities; None: ``person_ring`` is NaN). ``look``/``keypoint_model``: the appearance and
    keypoint models (default: the cached ones); ``scores``: each hand's ``appearance_scores`` when at hand."""
    from .grasp import CODES, default_appearance_model, default_grasp_model, retarget
    look = look or default_appearance_model()
    keypoint_model = keypoint_model or default_grasp_model()
    side = float(max(image.shape[:2]))
    if scores is None:
        scores = [appearance_scores(look, image, h.box) for h in hands]
    rows = []
    for h, s in zip(hands, scores):
        app = [max(s[c] for c in CODES if c != "Rest") - s["Rest"], max(s[c] for c in _POWER) - max(s[c] for c in _PRECISION)]
        kp, geometry = [np.nan, np.nan], np.full(len(GEOMETRY), np.nan)
        evidence, ring = np.full(len(IMAGE), np.nan), np.nan
        if h.keypoints is not None and h.world is not None:
            p = keypoint_model.predict_proba(h.world)[0]
            if np.isfinite(p).all():
                held = float(np.clip(1.0 - p[CODES.index("Rest")], 1e-9, 1 - 1e-9))
                power = sum(p[CODES.index(c)] for c in _POWER)
                precision = sum(p[CODES.index(c)] for c in _PRECISION)
                kp = [float(np.clip(np.log(held / (1 - held)), -20, 20)),
                      power / (power + precision) if power + precision > 0 else 0.5]
            geometry = finger_geometry(retarget(np.asarray(h.world, float))[0])
            evidence = image_evidence(image, h.keypoints)
            if mask is not None:
                ring = person_ring(mask, h.keypoints)
        elif mask is not None:
            ring = person_ring(mask, box=h.box)
        rows.append(np.concatenate([app, kp, geometry, evidence, [ring, h.size / side]]))
    return np.array(rows, dtype=float).reshape(-1, len(FEATURES))


def training_hands(images, part: str, holder: str = "one") -> tuple[np.ndarray, np.ndarray]:
    """(X (n, len(FEATURES)), y) hand rows of ``images`` = [(PhotoLabel, (hands, len(FEATURES)) rows)...] for
    ``part`` ``"holding"`` (every hand of an image labelled not holding: 0; the hand that holds in a holding
    image: 1) or ``"power"`` (the hand that holds in an image labelled power (1) or precision (0)). Which hand
    holds is not labelled: ``holder`` ``"one"`` takes only images with one found hand, ``"largest"`` also
    takes the largest found hand (``rel_size``) of an image with several (the others left out)."""
    if holder not in HOLDERS:
        raise PerceptionError(f"learnt hands model: holder {holder!r}, expected one of {HOLDERS}")
    x, y = [], []
    size = FEATURES.index("rel_size")
    for label, rows in images:
        rows = np.asarray(rows, dtype=float).reshape(-1, len(FEATURES))
        if part == "holding" and label.holding is False:
            x += list(rows)
            y += [0] * len(rows)
            continue
        if not len(rows) or (len(rows) > 1 and holder == "one"):
            continue
        hand = rows[int(np.argmax(rows[:, size]))]
        if part == "holding" and label.holding is True:
            x.append(hand)
            y.append(1)
        elif part == "power" and label.grasp_class in ("power", "precision"):
            x.append(hand)
            y.append(int(label.grasp_class == "power"))
    return np.array(x, dtype=float).reshape(-1, len(FEATURES)), np.array(y, dtype=int)


#: what a part of the model is: ``"logistic"`` (``holding.HoldingModel``: scaler + L2 logistic regression) or
#: ``"tree"`` (``TreeModel``: a decision tree of depth 2)
KINDS = ("logistic", "tree")
TREE_FORMAT = "mirror-tree-1"
#: the tree's depth and its smallest leaf (hands): few hands, so small trees
TREE_DEPTH = 2
TREE_MIN_LEAF = 5


def _logit(p: np.ndarray) -> np.ndarray:
    p = np.clip(np.asarray(p, dtype=float), 1e-6, 1 - 1e-6)
    return np.log(p / (1.0 - p))


@dataclass(frozen=True, eq=False)
class TreeModel:
    """A decision tree on a hand's cues as plain arrays: node ``k`` splits on ``columns[feature[k]]`` at
    ``threshold[k]`` (``<=`` goes to ``left[k]``, else ``right[k]``; a leaf has ``left[k] == -1``) and ``value[k]``
    is its P(class 1). ``mean``: what a NaN cue is replaced by (the fit's column means)."""
    columns: tuple[str, ...]
    mean: np.ndarray
    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    value: np.ndarray
    note: str = ""

    def __post_init__(self):
        n = len(self.value)
        arrays = (self.feature, self.threshold, self.left, self.right, self.value)
        if (n < 1 or any(np.shape(a) != (n,) for a in arrays) or np.shape(self.mean) != (len(self.columns),)
                or not all(np.isfinite(np.asarray(a, dtype=float)).all() for a in (self.mean, *arrays))
                or ((np.asarray(self.value) < 0) | (np.asarray(self.value) > 1)).any()):
            raise PerceptionError(f"tree model: arrays of the wrong shape or values ({n} nodes, {len(self.columns)} columns)")
        inner = np.asarray(self.left) >= 0
        if (np.asarray(self.right)[inner] < 0).any() or (np.asarray(self.left)[inner] >= n).any() \
                or (np.asarray(self.right)[inner] >= n).any() \
                or ((np.asarray(self.feature)[inner] < 0) | (np.asarray(self.feature)[inner] >= len(self.columns))).any() \
                or (np.asarray(self.left)[inner] <= np.nonzero(inner)[0]).any() \
                or (np.asarray(self.right)[inner] <= np.nonzero(inner)[0]).any():
            raise PerceptionError("tree model: a node points outside the tree, backwards or at an unknown column")

    @classmethod
    def fit(cls, x, y, columns, note: str = "", balanced: bool = True, depth: int = TREE_DEPTH,
            min_leaf: int = TREE_MIN_LEAF) -> TreeModel:
        """scikit-learn's ``DecisionTreeClassifier`` (class-balanced unless ``balanced`` is False, seeded) on rows
        ``x`` (n, len(columns)), read out."""
        from sklearn.tree import DecisionTreeClassifier
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=int)
        if x.ndim != 2 or x.shape[1] != len(columns) or len(x) != len(y) or len(set(y.tolist())) != 2:
            raise PerceptionError(f"tree model: need rows of {len(columns)} cues and both labels, got {x.shape}")
        tree = DecisionTreeClassifier(max_depth=depth, min_samples_leaf=min_leaf, random_state=0,
                                      class_weight="balanced" if balanced else None).fit(x, y).tree_
        value = tree.value[:, 0, :]
        value = value[:, 1] / np.maximum(value.sum(axis=1), 1e-12)
        return cls(tuple(columns), x.mean(axis=0), np.maximum(tree.feature, 0).astype(int), tree.threshold.astype(float),
                   tree.children_left.astype(int), tree.children_right.astype(int), value.astype(float), note)

    def p_many(self, x) -> np.ndarray:
        """(n,) P(class 1) of (n, len(columns)) rows (NaN cues are the caller's to fill)."""
        x = np.asarray(x, dtype=float).reshape(-1, len(self.columns))
        node = np.zeros(len(x), dtype=int)
        for _ in range(len(self.value)):
            inner = self.left[node] >= 0
            if not inner.any():
                break
            go_left = x[np.arange(len(x)), self.feature[node]] <= self.threshold[node]
            node = np.where(inner, np.where(go_left, self.left[node], self.right[node]), node)
        return self.value[node].astype(float)

    def shifted(self, threshold: float) -> TreeModel:
        """The same tree, each leaf's p moved so that it is >= 0.5 exactly where it was >= ``threshold``."""
        if not 0.0 < threshold < 1.0:
            raise PerceptionError(f"tree model: threshold {threshold} is not between 0 and 1")
        value = 1.0 / (1.0 + np.exp(-(_logit(self.value) - float(_logit(threshold)))))
        return TreeModel(self.columns, self.mean, self.feature, self.threshold, self.left, self.right, value, self.note)

    def to_json(self) -> str:
        return json.dumps({"format": TREE_FORMAT, "columns": list(self.columns), "mean": self.mean.tolist(),
                           "feature": self.feature.tolist(), "threshold": self.threshold.tolist(),
                           "left": self.left.tolist(), "right": self.right.tolist(), "value": self.value.tolist(),
                           "note": self.note}, indent=1) + "\n"

    @classmethod
    def from_json(cls, text: str, source: str = "<tree model>") -> TreeModel:
        try:
            d = json.loads(text)
            if d.get("format") != TREE_FORMAT:
                raise ValueError(f"format {d.get('format')!r}, expected {TREE_FORMAT!r}")
            ints = [np.asarray(d[k]) for k in ("feature", "left", "right")]
            if any(a.dtype.kind not in "iu" and a.size for a in ints):
                raise ValueError("node indices are not whole numbers")
            return cls(tuple(d["columns"]), np.asarray(d["mean"], dtype=float), ints[0].astype(int),
                       np.asarray(d["threshold"], dtype=float), ints[1].astype(int), ints[2].astype(int),
                       np.asarray(d["value"], dtype=float), str(d.get("note", "")))
        except PerceptionError as exc:
            raise PerceptionError(exc.message, source=source) from None
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise PerceptionError(f"not a tree model: {exc}", source=source) from None


def _fit_part(x, y, columns, C: float, note: str, kind: str = "logistic", balanced: bool = True):
    """A model of ``kind`` fitted on ``columns`` of rows ``x``, a NaN cue replaced by its column's mean (0 when
    no row has it)."""
    x = x[:, [FEATURES.index(c) for c in columns]]
    with np.errstate(all="ignore"):
        fill = np.nanmean(np.where(np.isfinite(x), x, np.nan), axis=0) if len(x) else np.zeros(len(columns))
    fill = np.where(np.isfinite(fill), fill, 0.0)
    x = np.where(np.isfinite(x), x, fill)
    if kind == "tree":
        return TreeModel.fit(x, y, tuple(columns), note, balanced=balanced)
    return HoldingModel.fit(x, y, tuple(columns), note, C=C, balanced=balanced)


def fit_learnt(images, holding_columns, power_columns, *, C_holding: float = 1.0, C_power: float = 1.0,
               holder: str = "one", note: str = "", holding_kind: str = "logistic", power_kind: str = "logistic",
               holding_balanced: bool = True, power_balanced: bool = True, power_threshold: float = 0.5
               ) -> LearntHands:
    """The two models fitted on ``images`` (see ``training_hands``), each of its ``KINDS`` (class-balanced or
    not); the power part ``shifted`` to ``power_threshold`` (power where the fit's P(power) >= it, so that a
    threshold above 0.5 says precision only when the fit is sure enough). ``PerceptionError`` when a part
    lacks one of its two labels."""
    parts = []
    for part, columns, C, kind, balanced in (("holding", holding_columns, C_holding, holding_kind, holding_balanced),
                                             ("power", power_columns, C_power, power_kind, power_balanced)):
        bad = [c for c in columns if c not in FEATURES]
        if bad or not columns:
            raise PerceptionError(f"learnt hands model ({part}): unknown columns {bad}" if bad else
                                  f"learnt hands model ({part}): no columns")
        if kind not in KINDS:
            raise PerceptionError(f"learnt hands model ({part}): kind {kind!r}, expected one of {KINDS}")
        x, y = training_hands(images, part, holder)
        if len(set(y.tolist())) != 2:
            raise PerceptionError(f"learnt hands model ({part}): {len(y)} training hands, need both labels")
        parts.append(_fit_part(x, y, columns, C, f"{part}: {len(y)} hands, {int(y.sum())} positive", kind, balanced))
    if power_threshold != 0.5:
        parts[1] = parts[1].shifted(power_threshold)
    return LearntHands(*parts, note)


def image_answer(model: LearntHands, rows) -> tuple[bool, str]:
    """(holding, class) of an image from its hands' rows: ``evaluate.image_truth``'s rule on
    ``learnt_estimate``s (holds when a hand has P >= 0.5; class power/precision of the likeliest holder)."""
    rows = np.asarray(rows, dtype=float).reshape(-1, len(FEATURES))
    if not len(rows):
        return False, "rest"
    ph, pp = model.p_holding(rows), model.p_power(rows)
    if not (ph >= 0.5).any():
        return False, "rest"
    best = int(np.argmax(np.where(ph >= 0.5, ph, -1.0)))
    return True, "power" if pp[best] >= 0.5 else "precision"


def _select(rows, model) -> np.ndarray:
    """The model's columns of (n, len(FEATURES)) rows, a NaN cue replaced by the fit's mean."""
    x = np.asarray(rows, dtype=float).reshape(-1, len(FEATURES))[:, [FEATURES.index(c) for c in model.columns]]
    return np.where(np.isfinite(x), x, model.mean)


@dataclass(frozen=True, eq=False)
class LearntHands:
    """``holding``: P(a hand holds) from its cues; ``power``: P(power | holding) (a ``holding.HoldingModel`` or a
    ``TreeModel`` each; >= 0.5 says power, see ``fit_learnt``'s threshold)."""
    holding: HoldingModel | TreeModel
    power: HoldingModel | TreeModel
    note: str = ""

    def p_holding(self, rows) -> np.ndarray:
        return self.holding.p_many(_select(rows, self.holding))

    def p_power(self, rows) -> np.ndarray:
        return self.power.p_many(_select(rows, self.power))

    def to_json(self) -> str:
        return json.dumps({"format": FORMAT, "note": self.note, "holding": json.loads(self.holding.to_json()),
                           "power": json.loads(self.power.to_json())}, indent=1) + "\n"

    @classmethod
    def from_json(cls, text: str, source: str = "<learnt hands model>") -> LearntHands:
        """The model of ``to_json``'s text; ``PerceptionError`` naming ``source`` and what is wrong otherwise."""
        try:
            d = json.loads(text)
        except ValueError as exc:
            raise PerceptionError(f"not JSON: {exc}", source=source) from None
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            got = d.get("format") if isinstance(d, dict) else type(d).__name__
            raise PerceptionError(f"not a learnt hands model: format {got!r}, expected {FORMAT!r}", source=source)
        parts = {}
        for part in ("holding", "power"):
            if not isinstance(d.get(part), dict):
                raise PerceptionError(f"learnt hands model: no {part!r} model", source=source)
            reader = TreeModel if d[part].get("format") == TREE_FORMAT else HoldingModel
            model = reader.from_json(json.dumps(d[part]), f"{source} ({part})")
            unknown = [c for c in model.columns if c not in FEATURES]
            if unknown or not model.columns:
                raise PerceptionError(f"learnt hands model ({part}): unknown columns {unknown}" if unknown else
                                      f"learnt hands model ({part}): no columns", source=source)
            parts[part] = model
        return cls(parts["holding"], parts["power"], str(d.get("note", "")))


@lru_cache(maxsize=1)
def default_learnt_model() -> LearntHands:
    """The model of ``learnt_hands.json``."""
    return LearntHands.from_json(read_text(MODEL_FILE), str(MODEL_FILE))


def write_learnt(model: LearntHands, path=MODEL_FILE) -> Path:
    return atomic_write(path, model.to_json())


def learnt_estimate(p_holding: float, p_power: float, scores: dict[str, float]):
    """A ``grasp.GraspEstimate`` of one hand: Rest gets 1 - ``p_holding``; the holding mass goes
    ``p_power`` to the power types and the rest to the precision types, shared within each class by the
    softmax of the appearance SVM's decision ``scores``; the code said is the best type of the likelier
    class when holding (so the image's class and ``evaluate.power_or_precision`` agree with ``p_power``)."""
    from .grasp import GraspEstimate
    belief = {"Rest": 1.0 - p_holding}
    for codes, mass in ((_POWER, p_holding * p_power), (_PRECISION, p_holding * (1.0 - p_power))):
        e = np.exp(np.array([scores[c] for c in codes]) - max(scores[c] for c in codes))
        belief.update({c: float(mass * v / e.sum()) for c, v in zip(codes, e)})
    holding = p_holding >= 0.5
    if holding:
        codes = _POWER if p_power >= 0.5 else _PRECISION
        code = max(codes, key=lambda c: (belief[c], -codes.index(c)))
    else:
        code = "Rest"
    return GraspEstimate(code, float(belief[code]), holding, float(p_holding), Belief(belief))


def learnt_readings(image: np.ndarray, hands, *, mask: np.ndarray | None = None, model: LearntHands | None = None):
    """``HandReading`` of each found hand, holding and type from ``model`` (default ``learnt_hands.json``)
    on its cues (``holding_from`` ``"learnt"``). ``mask``: the image's person mask when at hand."""
    from . import HandReading
    from .grasp import default_appearance_model
    from .holding import person_mask
    hands = tuple(hands)
    if not hands:
        return ()
    model = model or default_learnt_model()
    if mask is None:
        mask = person_mask(image)
    look = default_appearance_model()
    scores = [appearance_scores(look, image, h.box) for h in hands]
    rows = hand_rows(image, hands, mask, look=look, scores=scores)
    ph, pp = model.p_holding(rows), model.p_power(rows)
    return tuple(HandReading(h, learnt_estimate(float(a), float(b), s), "learnt") for h, a, b, s in zip(hands, ph, pp, scores))
