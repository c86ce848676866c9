"""Scoring hand detection, holding and grasp class on labelled real photographs
(``../shared/realdata/MANIFEST.tsv``: per file ``n_hands``, ``hand_grasps_object``, ``grasp_kind``).

The labels give counts, not boxes: an image with ``n`` labelled hands and ``k`` found counts
``min(n, k)`` true positives, ``k - n`` false positives when ``k > n`` and ``n - k`` misses when
``k < n`` (a count match, not a location match). Holding per image: labelled ``yes…`` or ``no…``
(``uncertain`` and contact-only labels are left out); predicted holding when any found hand holds
(no hand found: not holding). Grasp class per image: ``power…``/``precision…`` for a holding image,
``rest`` for a labelled non-holding one, others left out; predicted: the class of the most
confident holding hand, else rest. Semi-synthetic files (composited backgrounds) form a source of
their own, outside the real total.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reasoner.errors import PerceptionError

__all__ = ["HeldOut", "ImageResult", "PhotoLabel", "Score", "holding_training_rows", "image_truth", "leave_one_group_out", "leave_one_source_out",
           "power_or_precision", "read_manifest", "repository", "score"]


@dataclass(frozen=True)
class PhotoLabel:
    file: str
    source: str
    hands: int
    holding: bool | None
    grasp_class: str | None        # power / precision / rest, None when not usable


def _holding(text: str) -> bool | None:
    t = text.strip().lower()
    if t.startswith("yes"):
        return True
    if t.startswith("no"):
        return False
    return None


def _grasp_class(kind: str, holding: bool | None) -> str | None:
    k = kind.strip().lower()
    if holding is False:
        return "rest"
    if holding is True and k.startswith("power"):
        return "power"
    if holding is True and k.startswith("precision"):
        return "precision"
    return None


def read_manifest(root, manifest=None) -> tuple[PhotoLabel, ...]:
    """The labelled photographs (``images/…``) of a realdata folder, sorted by file: its
    ``MANIFEST.tsv``, or ``manifest`` (a label file kept elsewhere, e.g. the project's
    ``benchmarks/realdata_extra.tsv``, whose files lie under ``root``). Lines starting with ``#``
    are comments."""
    path = Path(manifest) if manifest is not None else Path(root) / "MANIFEST.tsv"
    if not path.is_file():
        raise PerceptionError("no such label file" if manifest is not None else
                              "no MANIFEST.tsv in the real-data folder", source=str(path if manifest else root))
    out = []
    with path.open(encoding="utf-8", newline="") as f:
        lines = [(n, line) for n, line in enumerate(f, start=1) if not line.startswith("#")]
        numbers = [n for n, _ in lines]
        for k, row in enumerate(csv.DictReader((line for _, line in lines), delimiter="\t"), start=1):
            i = numbers[min(k, len(numbers) - 1)]                         # the row's line in the file
            if not row.get("file", "").startswith("images/"):
                continue
            try:
                n = int(row["n_hands"])
            except (KeyError, ValueError):
                raise PerceptionError(f"n_hands is not a number: {row.get('n_hands')!r}", source=str(path),
                                      line=i) from None
            holding = _holding(row.get("hand_grasps_object", ""))
            source = row.get("source_repo", "?")
            if row.get("realism", "").upper().startswith("SEMI-SYNTHETIC"):
                source += " (semi-synthetic)"
            out.append(PhotoLabel(row["file"], source, n, holding, _grasp_class(row.get("grasp_kind", ""), holding)))
    return tuple(sorted(out, key=lambda p: p.file))


def read_frame_labels(path, root) -> tuple[tuple[PhotoLabel, Path, int], ...]:
    """Labelled still frames of the real clips: rows ``video, frame, source_repo, n_hands,
    hand_grasps_object, grasp_kind`` (labels as in MANIFEST.tsv). Returns (label, video path, frame)."""
    path = Path(path)
    out = []
    with path.open(encoding="utf-8", newline="") as f:
        for i, row in enumerate(csv.DictReader(f, delimiter="\t"), start=2):
            try:
                n, frame = int(row["n_hands"]), int(row["frame"])
            except (KeyError, TypeError, ValueError):
                raise PerceptionError("n_hands and frame must be numbers", source=str(path), line=i) from None
            holding = _holding(row.get("hand_grasps_object", ""))
            label = PhotoLabel(f"{row['video']}#{frame}", row.get("source_repo", "?") + " (video frames)", n,
                               holding, _grasp_class(row.get("grasp_kind", ""), holding))
            out.append((label, Path(root) / row["video"], frame))
    return tuple(out)


def read_frame(video: Path, index: int):
    """Frame ``index`` of a video file as BGR uint8 (``PerceptionError`` when it cannot be read)."""
    import cv2
    if not video.is_file():
        raise PerceptionError("no such video", source=str(video))
    cap = cv2.VideoCapture(str(video))
    try:
        cap.set(cv2.CAP_PROP_POS_FRAMES, index)
        ok, image = cap.read()
    finally:
        cap.release()
    if not ok or image is None:
        raise PerceptionError(f"cannot read frame {index}", source=str(video))
    return image


@dataclass(frozen=True)
class ImageResult:
    """What one method said of one photograph: hands found, holding, grasp class, seconds, and
    ``given_holding``: power or precision for the hand most likely to hold, whether or not it was
    judged to hold (None when no hand could say: the grasp-type question apart from the holding one)."""
    label: PhotoLabel
    found: int
    holding: bool
    grasp_class: str
    seconds: float
    given_holding: str | None = None


def image_truth(readings) -> tuple[bool, str]:
    """(holding, class) of an image from its hands' grasps (``HandReading``-like: ``.grasp``)."""
    holders = [r.grasp for r in readings if r.grasp is not None and r.grasp.holding]
    if not holders:
        return False, "rest"
    best = max(holders, key=lambda g: g.p_holding)
    return True, best.grasp_class.value


def power_or_precision(readings) -> str | None:
    """Power or precision for the hand whose grasp is most likely to hold (``p_holding``), by its
    belief summed over the power and over the precision codes; None when no hand has a grasp."""
    from reasoner.observations import GraspClass, RobotGrasp, grasp_class
    graded = [r.grasp for r in readings if r.grasp is not None]
    if not graded:
        return None
    best = max(graded, key=lambda g: g.p_holding)
    mass = {GraspClass.POWER: 0.0, GraspClass.PRECISION: 0.0}
    for g in RobotGrasp:
        if grasp_class(g) in mass:
            mass[grasp_class(g)] += best.belief[g.code]
    return max(mass, key=lambda c: (mass[c], c.value)).value


@dataclass(frozen=True)
class Score:
    images: int
    labelled_hands: int
    found: int
    true_pos: int
    holding_correct: int
    holding_total: int
    class_correct: int
    class_total: int
    pp_correct: int                  # power/precision images whose class is right
    pp_total: int
    seconds: float
    given_correct: int = 0           # power/precision images whose ``given_holding`` is right
    given_total: int = 0             # ... of those where a hand could say

    @property
    def precision(self) -> float:
        return self.true_pos / self.found if self.found else float("nan")

    @property
    def recall(self) -> float:
        return self.true_pos / self.labelled_hands if self.labelled_hands else float("nan")


def score(results) -> Score:
    results = list(results)
    tp = sum(min(r.found, r.label.hands) for r in results)
    hold = [r for r in results if r.label.holding is not None]
    cls = [r for r in results if r.label.grasp_class is not None]
    pp = [r for r in cls if r.label.grasp_class in ("power", "precision")]
    return Score(len(results), sum(r.label.hands for r in results), sum(r.found for r in results), tp,
                 sum(r.holding == r.label.holding for r in hold), len(hold),
                 sum(r.grasp_class == r.label.grasp_class for r in cls), len(cls),
                 sum(r.grasp_class == r.label.grasp_class for r in pp), len(pp),
                 sum(r.seconds for r in results),
                 sum(r.given_holding == r.label.grasp_class for r in pp if r.given_holding is not None),
                 sum(r.given_holding is not None for r in pp))


@dataclass(frozen=True)
class HeldOut:
    """Holding accuracy on the images of one held-out fold, of a model fitted on the other folds, and
    of the always-no answer on the same images."""
    fold: str
    correct: int
    total: int
    always_no: int
    train_hands: int


def repository(source: str) -> str:
    """The repository a source names (``owner/name``, without the ``[extra]``/``(video frames)`` marks):
    the leave-one-source-out fold."""
    return source.split()[0] if source.strip() else "?"


def holding_training_rows(images, columns):
    """(X, y) hand rows from ``images`` = [(PhotoLabel, [feature row per hand])...]: every hand of an image
    labelled not holding is a negative; the hand of a holding image with one hand is a positive (in a
    holding image of several hands which one holds is not labelled: those are left out)."""
    x, y = [], []
    for label, rows in images:
        rows = [np.asarray(r, dtype=float)[list(columns)] for r in rows]
        rows = [r for r in rows if np.isfinite(r).all()]
        if label.holding is False:
            x += rows
            y += [0] * len(rows)
        elif label.holding is True and len(rows) == 1:
            x += rows
            y += [1]
    return np.array(x, dtype=float).reshape(-1, len(columns)), np.array(y, dtype=int)


def leave_one_group_out(items, fit, predict, *, group=None) -> tuple:
    """Grouped cross-validation: ``items`` = [(PhotoLabel, x)...]; for each group (``repository`` of the
    label's source, or ``group(label)``), in sorted order, ``model = fit(the other groups' items)`` and each of
    the group's items gets ``predict(model, x)``. Returns ((label, prediction)...) in group order, then
    ``items``' order. ``fit`` never sees an item of the group it is used on."""
    group = group or (lambda label: repository(label.source))
    items = list(items)
    out = []
    for name in sorted({group(label) for label, _ in items}):
        model = fit([(label, x) for label, x in items if group(label) != name])
        out += [(label, predict(model, x)) for label, x in items if group(label) == name]
    return tuple(out)


def leave_one_source_out(images, columns, *, fold=None, scored=None) -> tuple[HeldOut, ...]:
    """Holding per image, each fold (``repository`` of its source, or ``fold(label)``) predicted by a
    scaler + class-balanced logistic regression fitted on the hands of the other folds (an image holds
    when any of its hands has p >= 0.5; no usable hand: not holding). ``images`` as for
    ``holding_training_rows``; only images with a holding label, and for which ``scored(label)`` is
    true when given (e.g. photographs apart from clip frames; the fit still uses all other folds), are
    scored."""
    from .holding import HoldingModel
    fold = fold or (lambda label: repository(label.source))
    images = [(label, rows) for label, rows in images if label.holding is not None]

    def fit(train):
        x, y = holding_training_rows(train, columns)
        return (HoldingModel.fit(x, y, tuple(map(str, columns))) if len(set(y.tolist())) == 2 else None), len(y)

    def predict(fitted, rows):
        model = fitted[0]
        rows = [np.asarray(r, dtype=float)[list(columns)] for r in rows]
        rows = [r for r in rows if np.isfinite(r).all()]
        return bool(model is not None and rows and (model.p_many(np.array(rows)) >= 0.5).any()), fitted[1]

    judged = leave_one_group_out(images, fit, predict, group=fold)
    out = []
    for name in sorted({fold(label) for label, _ in images}):
        test = [(label, p) for label, p in judged if fold(label) == name and (scored is None or scored(label))]
        train = next(p[1] for label, p in judged if fold(label) == name)
        out.append(HeldOut(name, sum(p[0] == label.holding for label, p in test), len(test),
                           sum(label.holding is False for label, _ in test), train))
    return tuple(out)
