"""Hands in real photographs: MediaPipe's pretrained landmarker on several views (``detect``), grasp
type and holding from the 21 keypoints with a classifier trained on generated hands (``grasp``),
and ``mirror hands IMAGE...`` (``cli``).

A reading says where its holding came from (``HandReading.holding_from``, ``"holding_from"`` in its
JSON): ``"person+thumb"`` when the holding model (``holding``: the person ring of the selfie
segmentation and the thumb's flexion) answered; ``"generated"`` when one of those cues could not be
measured (or the caller asked for it) and the generated-hands classifier's own holding stands, which
on real photographs is no better than always answering "not holding"; None when the hand has no
grasp (no keypoints) and so no holding; ``"appearance"`` when the grasp type and the holding both
came from the hand's crop (``grasp_from="appearance"``: ``grasp.AppearanceGraspModel``, the HoG + bag of
words + SVM baseline trained on rendered hand patches; the rule chosen from the first held-out set of
real photographs, see ``grasp``), which gives a grasp to a hand the body pose placed too; ``"learnt"`` when
holding and power/precision came from the model fitted on real photographs (``grasp_from="learnt"``:
``learnt``, logistic regressions on each hand's cues, ``learnt_hands.json``).

``mirror hands`` reads with ``CLI_GRASP_FROM`` (``"learnt"``, its ``--grasp-from`` option): chosen on the
nested leave-one-repository-out figures over the development set and held-out sets 1-3
(``benchmarks/bench_real.py`` section ``learnt``: 172 images, 41 repositories) and registered before the fourth
held-out set was scored (``/tmp/team/r7/prereg4.txt``; before it, on the first two held-out sets, registered before
the third); it was ``"appearance"``, the rule fixed from the first held-out set and checked on the second. These
functions keep ``"keypoints"`` as their default so that the benchmark's ``ours`` row stays the keypoint method it
has always been."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from ..lazy import lazy_exports

if TYPE_CHECKING:
    import numpy as np

    from .detect import DetectedHand, HandDetector
    from .grasp import GraspEstimate

# Imported on first use: MediaPipe, torch and scikit-learn stay out of ``mirror`` start-up.
_EXPORTS = {**dict.fromkeys(("DEFAULT_PASSES", "MEDIAPIPE_ALONE", "PASSES",
                             "DetectedHand", "HandDetector"), ".detect"),
            **dict.fromkeys(("GraspEstimate", "default_appearance_model", "default_grasp_model"), ".grasp")}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = [
    "DEFAULT_PASSES",
    "GRASP_FROM",
    "HOLDING_FROM",
    "MEDIAPIPE_ALONE",
    "PASSES",
    "DetectedHand",
    "GraspEstimate",
    "HandDetector",
    "HandReading",
    "hand_readings",
    "read_hands",
]


#: Where a reading's holding came from: the holding model on the person ring and the thumb, or the
#: generated-hands classifier alone, or the appearance model on the hand's crop (see the module docstring).
HOLDING_FROM = ("person+thumb", "generated", "appearance", "learnt")
#: what a reading's grasp is read from: the 21 keypoints (type; holding as ``holding`` says) or the crop
#: or the crop for the type and the holding model where its cues are measured (``"appearance+person"``), or the
#: model learnt on real photographs (``"learnt"``: ``learnt``, holding and power/precision from the cues of
#: each hand)
GRASP_FROM = ("keypoints", "appearance", "appearance+person", "learnt")
#: what ``mirror hands`` reads grasps with
CLI_GRASP_FROM = "learnt"


@dataclass(frozen=True)
class HandReading:
    """A detected hand and its grasp (None when it has no keypoints or they are unusable).
    ``holding_from``: one of ``HOLDING_FROM`` when there is a grasp (left None with a grasp, it is
    ``"generated"``: a bare ``GraspEstimate`` is the generated-hands classifier's), None without."""
    hand: DetectedHand
    grasp: GraspEstimate | None
    holding_from: str | None = None

    def __post_init__(self):
        if self.grasp is None:
            if self.holding_from is not None:
                raise ValueError(f"holding_from {self.holding_from!r} for a hand without a grasp")
        elif self.holding_from is None:
            object.__setattr__(self, "holding_from", "generated")
        elif self.holding_from not in HOLDING_FROM:
            raise ValueError(f"holding_from {self.holding_from!r}, expected one of {HOLDING_FROM}")

    def scaled(self, sx: float, sy: float) -> HandReading:
        """The same reading with its hand in an image ``sx`` × ``sy`` times larger (``DetectedHand.scaled``)."""
        return replace(self, hand=self.hand.scaled(sx, sy))

    def to_json(self) -> dict:
        h, g = self.hand, self.grasp
        kp = None if h.keypoints is None else [[round(float(x), 1), round(float(y), 1)] for x, y in h.keypoints[:, :2]]
        return {"side": h.side.value, "box": list(h.box), "keypoints": kp,
                "holding": bool(g.holding) if g else None, "p_holding": round(g.p_holding, 3) if g else None,
                "holding_from": self.holding_from,
                "grasp": g.grasp if g else None, "p": round(g.p, 3) if g else None,
                "score": round(h.score, 3), "views": h.votes, "found_by": h.view}


def read_hands(image: np.ndarray, detector: HandDetector, *, holding=None,
               mask: np.ndarray | None = None, grasp_from: str = "keypoints") -> tuple[HandReading, ...]:
    """Every hand in a BGR image with its grasp: the type from MediaPipe's metric 3-D world keypoints
    (``grasp``, generated hands), holding from the person around the hand and the thumb
    (``holding``: the default model when None, another ``HoldingModel``, or False for the
    generated-hands classifier's own holding, also used when a cue cannot be measured; each reading's
    ``holding_from`` says which answered); None for a hand only the body pose placed (no
    keypoints). ``mask``: the image's person mask when already at hand. ``grasp_from="appearance"``:
    every hand's type and holding from its crop instead (``holding`` and ``mask`` unused);
    ``"appearance+person"``: the type from the crop, the holding from ``holding`` where its cues are
    measured (``holding_from`` ``"person+thumb"``), from the crop elsewhere."""
    return hand_readings(image, detector.detect(image), holding=holding, mask=mask, grasp_from=grasp_from)


def hand_readings(image: np.ndarray, hands, *, holding=None, mask: np.ndarray | None = None,
                  grasp_from: str = "keypoints") -> tuple[HandReading, ...]:
    """``read_hands`` for hands already detected in ``image``."""
    if grasp_from not in GRASP_FROM:
        raise ValueError(f"grasp_from {grasp_from!r}, expected one of {GRASP_FROM}")
    if grasp_from == "learnt":
        from .learnt import learnt_readings
        return learnt_readings(image, hands, mask=mask)
    if grasp_from == "appearance":
        from .grasp import default_appearance_model
        look = default_appearance_model()
        return tuple(HandReading(h, look.estimate(image, h.box), "appearance") for h in hands)
    if grasp_from == "appearance+person":
        from .grasp import default_appearance_model
        from .holding import combine, default_holding_model, hand_cues, person_mask
        look = default_appearance_model()
        if mask is None:
            mask = person_mask(image)
        out = []
        for h in hands:
            g = look.estimate(image, h.box)
            p = None if holding is False or h.keypoints is None else \
                (holding or default_holding_model()).p(hand_cues(h.keypoints, h.world, mask))
            out.append(HandReading(h, g, "appearance") if p is None else HandReading(h, combine(g, p), "person+thumb"))
        return tuple(out)
    from .grasp import default_grasp_model
    model = default_grasp_model()
    out = []
    for h in hands:
        g = None if h.world is None else model.estimate(h.world)
        source = None if g is None else "generated"
        if g is not None and holding is not False:
            from .holding import combine, default_holding_model, hand_cues, person_mask
            if mask is None:
                mask = person_mask(image)
            p = (holding or default_holding_model()).p(hand_cues(h.keypoints, h.world, mask))
            if p is not None:
                g, source = combine(g, p), "person+thumb"
        out.append(HandReading(h, g, source))
    return tuple(out)
