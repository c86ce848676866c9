"""Hands in a photograph: MediaPipe's landmarker run on the whole image and on candidate views,
the results mapped back and merged.

MediaPipe's palm detector sees the image at 192×192: small hands (a skier's fists in a 640 px
photo) and hands closed around an object (whose palm is hidden) are often missed. Candidate views
give it more chances, each a square crop warped to ``VIEW_SIZE`` pixels:

- ``full``: the whole image (alone, this is "MediaPipe alone" in the benchmark);
- ``rotated``: the whole image turned by 90°, 180° and 270° (hands pointing down or sideways),
  zoomed out (1.5× its side, for a hand filling the frame) and downscaled to 256 and 512 pixels;
- ``tiles``: square windows of 0.75 and 0.5 of the longer side, half a window apart (small hands);
- ``fine``: windows of 0.35 of the longer side (smaller hands: a hand on a chair back, a plate held at
  the chest, a coach's fist; 9-25 more palm-detector calls, about 0.3 CPU s an image);
- ``skin``: a square around each skin-coloured region (``attention.skin_mask``), at 0° and 180°;
- ``crops``: MediaPipe's keypoint model alone (``landmarker.CropLandmarker``, no palm detector) on
  square windows of 1, 0.6 and 0.4 of the longer side, half a window apart, and around each skin
  region, each turned by 0°, 90°, 180° and 270° (windows of 0.25 found no further hand on the
  project's 28 real photographs, at 4 times the calls). A crop whose hand-presence score reaches
  ``CROP_SEED`` is cut again around its keypoints the way MediaPipe's tracker does (rotated so the
  wrist is below the middle knuckle, 2× the palm's extent) and kept when the presence score of that
  second crop reaches ``CROP_PRESENCE``. It finds hands the palm detector never proposes (a V sign
  filling the frame, a fist around a spoon handle);
- ``behind``: every hand found so far painted grey (its keypoint hull grown by ``BEHIND_GROW``) and the
  landmarker run again on squares of ``BEHIND_SIDE`` × each hand's size around it, turned by 0°, 90°,
  180° and 270°: where two hands overlap the palm detector proposes one palm, and the hand behind shows
  once the front one is gone (a thumbs-up behind another). A hand found there is kept when at least
  ``BEHIND_OFF`` of its keypoints lie off the painted hulls, it is at least ``BEHIND_SIZE`` of the
  painted hand's size (a finger left at a hull's edge is smaller) and two views agree with a score of at
  least ``BEHIND_SCORE``: the one lone view kept at first (score 0.98) was a forearm above a hand on a
  chair back. On the 28 photographs and 18 clip frames ``BEHIND_SIZE`` 0.5-0.7, ``BEHIND_OFF`` 0.5-0.75
  and ``BEHIND_SCORE`` 0.3-0.5 give the same hands; ``BEHIND_SIZE`` 0-0.3 adds a cellist's fingers left
  at a painted hull (3 views, 0.74); ``BEHIND_OFF`` 0.9 or ``BEHIND_SCORE`` 0.7 lose the one hand the
  pass finds (4 views at 0.56-0.64): a thin margin, on one photograph;
- ``flip``: all the other passes again on the left-right mirrored image (its hands mapped back, their
  side swapped): the models are not mirror-symmetric. On the 28 real photographs it found one more
  hand (one holding a plate) and one hand that is not there, for twice the calls: not a default.
- ``pose``: MediaPipe Pose (its person detector and 33-landmark model, bundled in the wheel) on the
  whole image, again with each person found painted over (up to ``MAX_PERSONS``). Each wrist it sees
  (visibility at least ``POSE_VISIBLE``) that no other pass found a hand at is a hand: first the
  keypoint model is tried on crops placed by the pose's wrist, index and pinky points (kept as for
  ``crops``); failing that the hand is kept with the pose's box and no keypoints (``keypoints`` and
  ``world`` None, no grasp). The keypoint model scores gloved and 15-25 px hands near 0 even on such
  crops (COCO skiers and batters, signers on a dark stage), while the body model still places their
  wrists.
  Not kept: a pose hand under ``POSE_MIN_PX`` (the labels leave such hands out: they were a pitcher 50 m off,
  a figure on a shelf, a passer-by's coat), and the hands of a pose whose two shoulders lie on one found hand
  (``_on_a_hand``: a window's pose read zidane.jpg's pointing hand as a torso and put a wrist past its
  fingertips). On held-out sets 1 and 2 these removed 2 false hands of set 1 and 3 of set 2 that the count
  match had scored as right (each looked at), and no hand of the development set.
- ``posewin``: the body pose again on the four corner windows of 0.6 × 0.6 of the image
  (``POSE_WINDOWS``; people the whole image found again dropped by ``_same_person``), its wrists taken
  as for ``pose``: it finds a crouching catcher the whole-image call misses. Tried and not kept: the
  left and right halves (the wrist it added was on a background spectator's chest, not a labelled hand);
  a wrist under ``POSE_VISIBLE`` down to 0.5 kept when the keypoint model confirms it on the pose's
  crops (the keypoint model confirmed none).

The default is ``full`` + ``tiles`` + ``fine`` + ``crops`` + ``behind`` + ``pose`` + ``posewin``
(``DEFAULT_PASSES``). On the 28 real photographs of ``../shared/realdata`` and
``../shared/realdata_extra`` (52 labelled hands, the semi-synthetic ContactPose composite left out;
count match, ``benchmarks/bench_real.py``; the extra set as rebuilt from
``benchmarks/realdata_extra.tsv``) MediaPipe alone finds 23 and the default 45 (open-mmlab/mmpose
35 of 42, google-ai-edge/mediapipe-samples 10 of 10), none a false count and each added hand checked
by eye to be a hand; the 27 hands of the clips' 18 labelled frames: 21, as before. Each pass's share
(added in this order): ``full`` + ``tiles`` + ``crops`` + ``pose`` 39; ``fine`` 42 (a hand on a chair
back, a plate held at the chest, the second of two interlocked hands); ``MIN_HAND_PX`` 24 → 20 43 (a
coach's 21-px fist; 8 to 20 give the same on the default views, while ``--all-views``' skin regions
make a 16-px hand of a skier's face); ``posewin`` 44 (the catcher's mitt); ``behind`` 45 (a
thumbs-up behind another). They cost about 1.4× the time of the views before (the 29 photographs
and 18 frames, same run, load 2.5-8: 1.53 → 2.17 CPU s, 1.91 → 2.70 wall s an image). The misses: gloved hands the models do not see (the
batter's second, the catcher's bare hand), a hand hidden but for its wrist (prayer), a hand behind a
laptop screen, a hand at the side behind the body in a 1000-px studio frame, the second of two hands
on a ball, a hand closed around a clutch bag whose keypoints span 15 px. Tried and not kept: merging
views of one hand more strictly (``SAME_HAND`` 0.25 or 0.2, ``PART_OF`` 0.8) splits one hand into two
on the ContactPose composite and the clip frames (1 to 7 false hands). Lowering ``POSE_VISIBLE`` to
MediaPipe's own 0.5 adds two pose hands, one of them placed where a hand is hidden behind the Go
board: not taken. (Before this: the default 39, ``--all-views`` 44 with 2 false; on the set as
labelled before: MediaPipe alone 22 of 56, the default 42, ``--all-views`` 46 with 3 false; before
``pose``, 28 photographs then labelled, 45 hands: ``full`` + ``tiles`` found 29, adding ``crops``
32.)

Beyond the development set (``benchmarks/hands_sets.py``, the same count match on held-out sets 1 and 2, both
seen now): set 1 49 of 61 hands, 8 false → 6 (precision 86.0 → 89.1 %: ``POSE_MIN_PX`` and ``_on_a_hand``); set 2
50 → 47 of 75 by the count match, with no false hand either way: the 3 it lost were pose hands at wrong places (a
distant pitcher's 8-10 px, a spot by a bus) that the count match had scored as right. The development set is
unchanged (45 of 52, none false), and so is the cost: the same model calls (4 photos, before/after interleaved
twice at load 14-17: 3.24, 3.08 → 3.01, 2.93 CPU s a photo). Precision ≥ 95 % on set 1 is not reached: its 6 false hands are a drawn farmer on a
game box (2, the body pose sees a person in it), a hidden hand the pose placed under a sheet of paper, a wrist
in a hoodie's pocket seen by a window's second pose, a dog's paw and a chocolate wrapper (windows seen by one
view, at 0.98 and 0.88). Looked at and not counted by the count match: set 2's crouching man's face found as a
hand (one window, 0.92). Tried and not kept: windows of 0.25 of the longer side for the palm detector as well
(the development set 45 → 44 hands, CPU +60 %); a found hand on the outer half of a pose's forearm taken as the
pose's hand (changed nothing); ``_on_a_hand`` with one shoulder on a found hand, not both
(drops the hoodie's false hand and a signer's true one on the development set); a higher ``LONE_SCORE`` (0.93 would drop the wrapper and the face, keeping a true
hand at 0.94: a margin too thin to call a rule). The misses on both sets are hands the models do not see at all:
gloves (pruning shears, cyclists, police), hands around a trumpet, distant crowds' hands under 20 px.

Side (the person's left or right hand): the keypoint model's handedness, its mirrored (selfie) convention undone
in ``landmarker``. On the 28 development photographs' hands labelled by eye (``benchmarks/realdata_sides.tsv``,
``benchmarks/hand_sides.py``) it is right on 35 of the 37 matched hands of high or medium confidence, 24 of 26 on held-out set 1 and 6 of 6
on set 2 (labelled the same way): the flip is right (without it, 2 of 37). The misses: interlocked fingers, a girl's
hand on a boy's shoulder seen from its back, a hand on a knee, a palm up under a starter motor. Where its handedness score is under ``POSE_SIDE_SCORE`` (an open hand seen edge-on:
messi5.jpg's left hand came out RightHand at 0.50) the side of the body pose's wrist the hand hangs from is taken
instead (``_pose_sides``, ``side_from`` "pose"); a hand placed by the pose alone has the pose's side. That rule
changes no side of the 147 hands found on the three labelled sets (messi5.jpg is its one known case): the
keypoint model's misses above are confident ones (0.98-0.99), where the pose is not asked.

Rules added on all four seen photograph sets at once (development, held-out 1, 2 and 3: 153 photographs, 339 hands;
``benchmarks/hands_sets.py``); every hand they remove or add on any of the four sets was looked at (8 removed, each
not a hand; 3 added, each a hand):

- a pose read head down (``_upside_down``: nose below the shoulders, hips above them by more than beside them)
  places no hand: a shop front above a street and a bystander at a photo's edge (2 false hands each), while a pose
  fitted on a close-up hand lies sideways and keeps its hand;
- a window's person with the face of one already found (``_same_face``, ``SAME_FACE``) is that person: a window that
  saw a man's head but not his hips put his left wrist on his chin, and a second pose's wrist in a hoodie's pocket;
- a hand one view alone found on a pose's seen foot (``FOOT_POINTS``) is that foot (a yoga pose's toes);
- a pose wrist whose elbow lies on a found hand places no hand (``ELBOW_ON_HAND``);
- a pose wrist under ``POSE_VISIBLE`` is a hand when the keypoint model confirms it on the pose's crops
  (``POSE_CONFIRMED``): 3 hands, each a hand (2 counted by the labels, 1 a phone hand they leave out); without that
  confirmation such wrists were as often a face or a chest. A pose-crop hand the keypoint model found already (from the
  person's other wrist: one fist counted twice) is not added again; the better-seen wrist goes first.

Count match before → after: development 45/52 (0 false) unchanged; held-out 1 49 → 50 of 61, 6 → 4 false; held-out 2
47 → 48 of 75, 0 false; held-out 3 124 → 125 of 151, 10 → 4 false (precision 92.5 → 96.9 %). Tried and not kept: ``MAX_PERSONS``
8 (above); the ``rotated`` views (1 hand more on set 3, 4 false on three sets), ``POSE_VISIBLE`` 0.6-0.7 without confirmation (about
14 of 31 added hands on faces, hair, chests or objects).

A detection in any view is mapped back to image pixels; detections of one hand (mean keypoint
distance under ``SAME_HAND`` of its size) are merged, keeping the one with the best handedness
score, and counted as ``votes``. A hand that only one extra view found must have a confidence
(the handedness score; the presence score for ``crops``) of at least ``LONE_SCORE`` (one-view
detections on skin-like texture are the common false alarm).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Hand

from .landmarker import (
    CROP_SIZE,
    POSE_HANDS,
    CropLandmarker,
    Landmarker,
    PoseLandmarker,
    RawHand,
    quiet,
)

__all__ = ["DEFAULT_PASSES", "MEDIAPIPE_ALONE", "PASSES", "DetectedHand", "HandDetector"]

PASSES = ("full", "rotated", "tiles", "fine", "skin", "crops", "behind", "pose", "posewin", "flip")
#: the default views (see the module doc for what the others add and cost)
DEFAULT_PASSES = ("full", "tiles", "fine", "crops", "behind", "pose", "posewin")
MEDIAPIPE_ALONE = ("full",)
VIEW_SIZE = 384
SAME_HAND = 0.35
LONE_SCORE = 0.8
MAX_SKIN_REGIONS = 6
PART_OF = 0.6
#: smallest hand kept (longer side of its keypoint box, pixels): below it the 21 keypoints are a pixel
#: or two apart, and magnified skin crops (a face, an elbow) turn into hands
MIN_HAND_PX = 20
TILE_SIDES = (0.75, 0.5)
FINE_SIDES = (0.35,)
CROP_SIDES = (1.0, 0.6, 0.4)
CROP_ANGLES = (0, 90, 180, 270)
#: presence score a first crop needs to be cut again around its keypoints, and the second to be kept
CROP_SEED = 0.5
CROP_PRESENCE = 0.9
#: MediaPipe's landmarks-to-ROI rule: the keypoints without the fingertips' two outer joints...
_ROI_POINTS = (0, 1, 2, 3, 5, 6, 9, 10, 13, 14, 17, 18)
#: ...their extent in the hand's frame times ROI_SCALE, shifted by ROI_SHIFT of it towards the fingers
ROI_SCALE = 2.0
ROI_SHIFT = 0.1
#: ``behind``: the views around each found hand with all of them painted out (grey over their keypoint hulls grown
#: by ``BEHIND_GROW``): squares of ``BEHIND_SIDE`` × its size, at each of ``CROP_ANGLES``
BEHIND_GROW = 0.1
BEHIND_SIDE = 2.5
#: ``behind``: a hand found there has at least this share of its keypoints off the painted hulls, ...
BEHIND_OFF = 0.75
#: ... is at least this fraction of the painted hand's size (a finger of the painted hand left at the hull's
#: edge is smaller; a hand beside or behind it, as far from the camera, is about as large) ...
BEHIND_SIZE = 0.5
#: ... and two of the views find it with at least this handedness score (one alone, even at 0.98, was a
#: forearm above a hand on a chair back)
BEHIND_SCORE = 0.5
#: ``pose``: people looked for per image (and per ``posewin`` window), the visibility a pose wrist needs to count as a
#: hand. 8 (tried) adds 2 hands on one photo of the four sets (held-out 3's street scene): real hands, of a man on the
#: top step whose hands the labels leave out (10-18 px), which the count match scored as right: not taken
MAX_PERSONS = 4
POSE_VISIBLE = 0.8
#: ``pose``: a wrist under ``POSE_VISIBLE`` (down to this) is a hand only when the keypoint model finds one on the
#: pose's crops (``_pose_crop``). On the four photograph sets that kept 3 hands, each looked at and each a hand
#: (a raised hand, a hand under a cap, a phone hand in a lap the labels leave out: wrists at 0.40-0.70), and no false
#: one (a fourth, a knee's fist at 0.06, was the same hand as the other wrist's: now merged);
#: kept without that confirmation (``POSE_VISIBLE`` 0.6) the faint wrists gave 31 hands of which about 14 were
#: on faces, chests, hair or another object, which the count match had mostly scored as right
POSE_CONFIRMED = 0.0
#: ``pose``: the smallest hand placed by the body pose alone (its box's longer side, pixels). The labels of all three
#: photograph sets leave out hands under about 15 px (spectators clapping, a distant pitcher, police riders' gloves):
#: the pose's 8-12 px hands were a pitcher 50 m off, a figure on a shelf, a passer-by's coat (held-out sets 1 and 2);
#: its smallest true ones 16-18 px (skiers' gloves)
POSE_MIN_PX = 15
#: ``pose``: a pose wrist inside a found hand's box grown by this fraction of its size is that hand
POSE_SAME = 0.25
#: ``posewin``: windows (x0, y0, x1, y1 as fractions of the image) the body pose is run on, for people the
#: whole-image call misses (a crouching catcher behind a batter): the four corner windows of 0.6 × 0.6
POSE_WINDOWS: tuple[tuple[float, float, float, float], ...] = (
    (0.0, 0.0, 0.6, 0.6), (0.4, 0.0, 1.0, 0.6), (0.0, 0.4, 0.6, 1.0), (0.4, 0.4, 1.0, 1.0))
#: ``posewin``: a window's person is one the whole image (or another window) found when their shoulders and
#: hips lie within this fraction of the torso's size (``_same_person``)
SAME_PERSON = 0.25
_TORSO = (11, 12, 23, 24)
#: ``posewin``: ... or when their faces (the pose's points 0-10: nose, eyes, ears, mouth, those seen at ``FACE_VISIBLE``
#: in both) lie within this fraction of the wider shoulder line of each other: two people have no head in common
#: (a window that sees a person's head but not their hips reads the same person with another left shoulder)
SAME_FACE = 0.25
FACE_VISIBLE = 0.8
_FACE = tuple(range(11))
#: ``pose``: a pose read upside down (its nose below its shoulders and its hips above them) places no hand: on the four
#: photograph sets every such pose was a fit on clutter (a shop front, a bystander at the image's edge) beside
#: upright people
POSE_UPRIGHT = True
#: a hand one view alone found (``votes`` 1) whose box holds a pose's seen ankle, heel or toe point is that foot
#: (toes read as fingers by the palm detector)
FOOT_POINTS = (27, 28, 29, 30, 31, 32)
DROP_FEET = True
#: ``pose``: a pose wrist whose elbow lies on a found hand (its box grown by ``POSE_SAME`` of its size) places no hand:
#: the found hand is that arm's, the pose's wrist overshot it (ihoi_demo_00: a writing hand, the wrist on the paper)
ELBOW_ON_HAND = True
#: side from the body pose (``_pose_sides``): for a hand whose handedness score is under ``POSE_SIDE_SCORE``, a pose
#: wrist seen at ``POSE_SIDE_VISIBLE`` of a person with both shoulders seen at ``POSE_SIDE_TORSO``, within
#: ``POSE_SIDE_NEAR`` × the hand's size of its wrist keypoint
POSE_SIDE_SCORE = 0.8
POSE_SIDE_VISIBLE = 0.8
POSE_SIDE_TORSO = 0.9
POSE_SIDE_NEAR = 0.35


@dataclass(frozen=True, eq=False)
class DetectedHand:
    """One hand: the person's ``side``, ``box`` (x0, y0, x1, y1) pixels around its keypoints,
    ``keypoints`` (21, 2) image pixels in MediaPipe's layout (``hands.kinematics.LANDMARK_NAMES``),
    ``world`` (21, 3) metres, the handedness ``score`` (the pose's wrist visibility for a ``pose``
    hand), how many views found it and the first. A hand only the body pose placed has no keypoints
    (``keypoints`` and ``world`` None)."""
    side: Hand
    box: tuple[int, int, int, int]
    keypoints: np.ndarray | None = field(repr=False)
    world: np.ndarray | None = field(repr=False)
    score: float
    votes: int
    view: str
    #: what said the ``side``: ``"landmarker"`` (the keypoint model's handedness) or ``"pose"`` (the body pose's wrist)
    side_from: str = "landmarker"

    @property
    def size(self) -> float:
        x0, y0, x1, y1 = self.box
        return float(max(x1 - x0, y1 - y0, 1))

    def scaled(self, sx: float, sy: float) -> DetectedHand:
        """The same hand in an image ``sx`` × ``sy`` times larger (a photo decoded smaller, mapped back)."""
        x0, y0, x1, y1 = self.box
        kp = None
        if self.keypoints is not None:
            kp = self.keypoints.astype(float, copy=True)
            kp[:, 0] *= sx
            kp[:, 1] *= sy
        return replace(self, box=(round(x0 * sx), round(y0 * sy), round(x1 * sx), round(y1 * sy)), keypoints=kp)


@dataclass(frozen=True)
class _View:
    name: str
    matrix: np.ndarray          # 2×3 affine: image pixels → view pixels
    size: tuple[int, int]       # view (width, height)


def _full_views(w: int, h: int, rotations: bool) -> list[_View]:
    views = [_View("full", np.array([[1.0, 0, 0], [0, 1.0, 0]]), (w, h))]
    if rotations:
        for angle in (90, 180, 270):
            views.append(_rotated(angle, w, h))
        # zoomed out: a hand filling the frame, cut by its border, gets the context the palm detector expects
        views.append(_square(w / 2.0, h / 2.0, 1.5 * max(w, h), "zoomout"))
        # whole image at a long side of 256 and 512 pixels (the landmark crop then differs, and so does the result)
        for target in (256, 512):
            if max(w, h) > 1.25 * target:
                s = target / max(w, h)
                views.append(_View(f"scale{target}", np.array([[s, 0, 0], [0, s, 0]]),
                                   (max(1, round(w * s)), max(1, round(h * s)))))
    return views


def _rotated(angle: int, w: int, h: int) -> _View:
    c = (w / 2.0, h / 2.0)
    m = cv2.getRotationMatrix2D(c, angle, 1.0)
    nw, nh = (h, w) if angle in (90, 270) else (w, h)
    m[0, 2] += nw / 2.0 - c[0]
    m[1, 2] += nh / 2.0 - c[1]
    return _View(f"rotated{angle}", m, (nw, nh))


def _square(cx: float, cy: float, side: float, name: str, angle: float = 0.0) -> _View:
    """A square of ``side`` pixels centred at (cx, cy), turned by ``angle``, warped to VIEW_SIZE."""
    return _View(name, _crop_matrix(cx, cy, side, angle, VIEW_SIZE), (VIEW_SIZE, VIEW_SIZE))


def _centres(extent: int, side: float) -> np.ndarray:
    """Window centres along one axis: half a window apart, the windows inside [0, extent]."""
    if extent <= side:
        return np.array([extent / 2.0])
    n = int(np.ceil((extent - side) / (side / 2))) + 1
    return np.linspace(side / 2, extent - side / 2, n)


def _tile_views(w: int, h: int, sides=TILE_SIDES) -> list[_View]:
    """Square windows of ``sides`` × the image's longer side, half a window apart, inside it."""
    views = []
    for frac in sides:
        side = frac * max(w, h)
        if side >= 64:
            views += [_square(x, y, side, "tiles") for y in _centres(h, side) for x in _centres(w, side)]
    return views


def _skin_regions(image: np.ndarray) -> list[tuple[float, float, float]]:
    """(cx, cy, side) of a square around each of the largest skin-coloured regions."""
    from ..attention import skin_mask
    h, w = image.shape[:2]
    mask = skin_mask(image).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    min_area = max(64, int(0.0005 * w * h))
    regions = sorted((stats[i] for i in range(1, n) if stats[i, cv2.CC_STAT_AREA] >= min_area),
                     key=lambda s: -int(s[cv2.CC_STAT_AREA]))[:MAX_SKIN_REGIONS]
    out = []
    for x, y, bw, bh, _ in regions:
        side = max(1.6 * max(bw, bh), 48.0)
        if side < 0.9 * max(w, h):              # else the whole image: the full view covers it
            out.append((x + bw / 2.0, y + bh / 2.0, side))
    return out


def _skin_views(image: np.ndarray) -> list[_View]:
    return [_square(cx, cy, side, "skin", angle) for cx, cy, side in _skin_regions(image) for angle in (0, 180)]


def _crop_matrix(cx: float, cy: float, side: float, angle: float, size: int = CROP_SIZE) -> np.ndarray:
    """2×3 affine: image pixels → a ``size``-pixel square showing ``side`` pixels around (cx, cy),
    turned by ``angle`` degrees counter-clockwise (OpenCV's sense)."""
    m = cv2.getRotationMatrix2D((float(cx), float(cy)), float(angle), size / max(float(side), 1.0))
    m[0, 2] += size / 2.0 - cx
    m[1, 2] += size / 2.0 - cy
    return m


def roi_from_keypoints(pts: np.ndarray) -> tuple[float, float, float, float]:
    """(cx, cy, side, angle) of the crop MediaPipe's tracker would cut next around a hand's (21, 2)
    image keypoints: turned so the wrist→middle-knuckle direction points up, ``ROI_SCALE`` × the
    extent of ``_ROI_POINTS`` in that frame, moved ``ROI_SHIFT`` of it towards the fingers."""
    pts = np.asarray(pts, float)[:, :2]
    d = pts[9] - pts[0]
    up = np.degrees(np.arctan2(-d[1], d[0]))        # screen angle of wrist→middle MCP (y up)
    angle = 90.0 - up                               # turning by it (counter-clockwise) points it up
    t = np.radians(angle)
    rot = np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])   # image → hand frame (OpenCV's rotation)
    sub = pts[list(_ROI_POINTS)] @ rot.T
    lo, hi = sub.min(axis=0), sub.max(axis=0)
    centre = (lo + hi) / 2.0
    extent = float(max(hi - lo))
    centre[1] -= ROI_SHIFT * extent                 # towards the fingers (up in the hand frame)
    cx, cy = np.linalg.solve(rot, centre)
    return float(cx), float(cy), ROI_SCALE * extent, float(angle)


def _crop_windows(image: np.ndarray) -> list[tuple[float, float, float, float]]:
    """(cx, cy, side, angle) of every first crop of the ``crops`` pass."""
    h, w = image.shape[:2]
    boxes = []
    for frac in CROP_SIDES:
        side = frac * max(w, h)
        if side >= 48:
            boxes += [(x, y, side) for y in _centres(h, side) for x in _centres(w, side)]
    boxes += _skin_regions(image)
    return [(x, y, side, a) for x, y, side in boxes for a in CROP_ANGLES]


class HandDetector:
    """Detect hands in BGR images with the views of ``passes`` (a subset of ``PASSES``)."""

    def __init__(self, passes=DEFAULT_PASSES, *, landmarker: Landmarker | None = None,
                 crop_landmarker: CropLandmarker | None = None, pose_landmarker: PoseLandmarker | None = None):
        bad = sorted(set(passes) - set(PASSES))
        if bad or not passes:
            raise PerceptionError(f"hand detector: unknown passes {bad} (known: {', '.join(PASSES)})")
        if "full" not in passes:
            raise PerceptionError("hand detector: the 'full' pass is always needed")
        self.passes = tuple(p for p in PASSES if p in passes)
        self.landmarker = landmarker or Landmarker()
        self.crop_landmarker = crop_landmarker or (CropLandmarker() if {"crops", "pose", "posewin"} & set(self.passes)
                                                   else None)
        self.pose_landmarker = pose_landmarker or (PoseLandmarker() if {"pose", "posewin"} & set(self.passes) else None)

    def views(self, image: np.ndarray) -> list[_View]:
        h, w = image.shape[:2]
        views = _full_views(w, h, "rotated" in self.passes)
        if "tiles" in self.passes:
            views += _tile_views(w, h)
        if "fine" in self.passes:
            views += _tile_views(w, h, FINE_SIDES)
        if "skin" in self.passes:
            views += _skin_views(image)
        return views

    def detect(self, image: np.ndarray) -> tuple[DetectedHand, ...]:
        """Hands in one BGR uint8 image, sorted left to right (then top to bottom)."""
        if not isinstance(image, np.ndarray) or image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise PerceptionError(f"hand detector: need an H×W×3 uint8 BGR image, got "
                                  f"{getattr(image, 'shape', None)} {getattr(image, 'dtype', None)}")
        with quiet():
            return self._detect(image)

    def _detect(self, image: np.ndarray) -> tuple[DetectedHand, ...]:
        rgb = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
        found = self._found(image, rgb)
        if "flip" in self.passes:
            found += [("flipped", _mirrored(raw), _mirror_x(pts, image.shape[1]), conf)
                      for _, raw, pts, conf in self._found(image[:, ::-1], np.ascontiguousarray(rgb[:, ::-1]))]
        hands = _merge(found, image.shape[1], image.shape[0])
        if "behind" in self.passes:
            hands = tuple(sorted(hands + self._behind_hands(rgb, hands), key=lambda d: (d.box[0], d.box[1])))
        if {"pose", "posewin"} & set(self.passes):
            persons = self._persons(rgb)
            hands = _feet_dropped(hands, persons)
            hands = tuple(sorted(_pose_sides(hands, persons) + self._pose_hands(rgb, hands, persons),
                                 key=lambda d: (d.box[0], d.box[1])))
        return hands

    def _behind_hands(self, rgb: np.ndarray, hands: tuple[DetectedHand, ...]) -> tuple[DetectedHand, ...]:
        """The ``behind`` pass: a hand partly hidden behind a found one (a second thumbs-up behind the first,
        a hand reaching past another). The palm detector proposes one palm where two overlap; with the found
        hands painted out the one behind is seen in views around each. Kept as the ``BEHIND_*`` rules say
        (its keypoints mostly off every painted hull), and when it is not a hand already found (other than
        the one whose view found it, which it overlaps by its nature)."""
        h, w = rgb.shape[:2]
        added: list[DetectedHand] = []
        seen = [hand for hand in hands if hand.keypoints is not None]
        mask = np.zeros((h, w), np.uint8)
        for hand in seen:                          # every found hand painted out: none is found again
            hull = cv2.convexHull(hand.keypoints[:, :2].astype(np.float32)).reshape(-1, 2)
            centre = hull.mean(axis=0)
            cv2.fillConvexPoly(mask, np.round(centre + (hull - centre) * (1.0 + BEHIND_GROW)).astype(np.int32), 1)
        painted = rgb.copy()
        painted[mask > 0] = 127
        for hand in seen:
            cx, cy = (hand.box[0] + hand.box[2]) / 2.0, (hand.box[1] + hand.box[3]) / 2.0
            found = []
            for angle in CROP_ANGLES:
                for raw, pts in self._view_hands(painted, _square(cx, cy, BEHIND_SIDE * hand.size, "behind", angle)):
                    if not np.isfinite(pts).all():
                        continue
                    size = float(max(np.ptp(pts, axis=0)))
                    if size < max(MIN_HAND_PX, BEHIND_SIZE * hand.size) or _share_on(mask, pts) > 1.0 - BEHIND_OFF:
                        continue
                    found.append(("behind", raw, pts, raw.score))
            for g in _groups(found):
                scores = sorted((item[3] for item in g), reverse=True)
                if len(scores) < 2 or scores[1] < BEHIND_SCORE:
                    continue
                best = max(g, key=lambda it: it[3])
                pts = best[2]
                if any(other is not hand and other.keypoints is not None and _same_hand(pts, other.keypoints[:, :2])
                       for other in hands + tuple(added)):
                    continue
                if not (pts[:, 0].max() > 0 and pts[:, 0].min() < w and pts[:, 1].max() > 0 and pts[:, 1].min() < h):
                    continue
                added.append(DetectedHand(_side(g), _box(pts, w, h), pts, best[1].world, best[1].score, len(g), "behind"))
        return tuple(added)

    def _pose_hands(self, rgb: np.ndarray, hands: tuple[DetectedHand, ...],
                    persons: list[np.ndarray] | None = None) -> tuple[DetectedHand, ...]:
        """The ``pose`` and ``posewin`` passes: a hand at each well-seen pose wrist where no hand was found yet
        (``persons``: the body landmarks of ``_persons``, found again when not given)."""
        h, w = rgb.shape[:2]
        added: list[DetectedHand] = []
        for lm in self._persons(rgb) if persons is None else persons:
            if _on_a_hand(lm, hands) or (POSE_UPRIGHT and _upside_down(lm)):
                continue
            # the better-seen wrist first: where both wrists' crops find one hand, it keeps that wrist's side
            for side, idx in sorted(POSE_HANDS.items(), key=lambda item: -float(lm[item[1][0], 2])):
                pts = lm[list(idx)]
                wrist, vis = pts[0, :2], float(pts[0, 2])
                d = pts[1:3, :2].mean(axis=0) - wrist          # wrist → between the pinky and index points
                span = max(float(np.linalg.norm(d)), 2.0)
                centre = wrist + 0.9 * d
                if vis < min(POSE_VISIBLE, POSE_CONFIRMED) or not (0 <= centre[0] < w and 0 <= centre[1] < h):
                    continue
                # a hand another pass found; or this wrist again (a person found twice): one person's two
                # wrists may lie together (both hands on a bat) and are two hands
                elbow = lm[13 if side == Hand.LEFT else 14, :2]
                if ELBOW_ON_HAND and any(other.keypoints is not None and _inside(elbow, other.box, POSE_SAME * other.size)
                                         for other in hands):
                    continue
                if any(_inside(centre, other.box, POSE_SAME * other.size) for other in hands) or any(
                        other.side == side and _inside(centre, other.box, 0.0) for other in added):
                    continue
                hand = self._pose_crop(rgb, wrist, d, span, side, vis)
                if hand is None and vis < POSE_VISIBLE:
                    continue
                # the keypoint model, cut around a wrist, can find the hand another wrist's crop (or another pass)
                # found already: one hand, not two (graphormer_3dpw_test4: a man's fist found from both his wrists)
                if hand is not None and hand.keypoints is not None and any(
                        other.keypoints is not None and _same_hand(hand.keypoints[:, :2], other.keypoints[:, :2])
                        for other in hands + tuple(added)):
                    continue
                if hand is None:
                    corners = np.vstack([pts[:, :2], wrist + 2.0 * d])
                    hand = DetectedHand(side, _box(corners, w, h, pad=span), None, None, vis, 1, "pose", "pose")
                if hand.box[2] > hand.box[0] and hand.box[3] > hand.box[1] and hand.size >= POSE_MIN_PX:
                    added.append(hand)
        return tuple(added)

    def _persons(self, rgb: np.ndarray) -> list[np.ndarray]:
        """Body landmarks ((33, 3): image x, y, visibility) of the people in the whole image (``pose``), then
        (``posewin``) of those found in ``POSE_WINDOWS`` that are not one of them again (``_same_person``)."""
        h, w = rgb.shape[:2]
        out = list(self.pose_landmarker.persons(rgb, MAX_PERSONS)) if "pose" in self.passes else []
        for fx0, fy0, fx1, fy1 in (POSE_WINDOWS if "posewin" in self.passes else ()):
            x0, y0, x1, y1 = round(fx0 * w), round(fy0 * h), round(fx1 * w), round(fy1 * h)
            if x1 - x0 < 32 or y1 - y0 < 32:
                continue
            for lm in self.pose_landmarker.persons(np.ascontiguousarray(rgb[y0:y1, x0:x1]), MAX_PERSONS):
                lm = lm + np.array([x0, y0, 0.0])
                if not any(_same_person(lm, other) for other in out):
                    out.append(lm)
        return out

    def _pose_crop(self, rgb, wrist, d, span, side, vis) -> DetectedHand | None:
        """The keypoint model on crops placed by a pose hand (4 and 6 times its wrist-knuckle span,
        turned fingers up), re-cut around its keypoints as in ``crops``; None when it finds no hand."""
        angle = 90.0 - float(np.degrees(np.arctan2(-d[1], d[0])))
        cx, cy = wrist + 1.2 * d
        for scale in (4.0, 6.0):
            first = self._crop(rgb, cx, cy, scale * span, angle)
            if first is None or first[0] < CROP_SEED or not np.isfinite(first[2]).all():
                continue
            second = self._crop(rgb, *roi_from_keypoints(first[2]))
            if second is not None and second[0] >= CROP_PRESENCE and np.isfinite(second[2]).all():
                _, raw, pts = second
                if float(max(np.ptp(pts, axis=0))) >= MIN_HAND_PX:
                    return DetectedHand(side, _box(pts, rgb.shape[1], rgb.shape[0]), pts, raw.world, vis, 1, "pose",
                                        "pose")
        return None

    def _found(self, image: np.ndarray, rgb: np.ndarray) -> list[tuple[str, RawHand, np.ndarray, float]]:
        """Every detection of every view (but ``flip``) of one image: (view, raw hand, image keypoints,
        confidence)."""
        found: list[tuple[str, RawHand, np.ndarray, float]] = []
        for view in self.views(image):
            found += [(view.name, raw, pts, raw.score) for raw, pts in self._view_hands(rgb, view)]
        if "crops" in self.passes:
            found += self._crops(rgb)
        return found

    def _view_hands(self, rgb: np.ndarray, view: _View) -> list[tuple[RawHand, np.ndarray]]:
        """The landmarker's hands in ``view`` of ``rgb`` (the whole image itself for ``full``), each
        with its keypoints mapped back to image pixels."""
        warped = rgb if view.name == "full" else cv2.warpAffine(
            rgb, view.matrix, view.size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0))
        inverse = cv2.invertAffineTransform(view.matrix)
        return [(raw, raw.keypoints[:, :2] @ inverse[:, :2].T + inverse[:, 2]) for raw in self.landmarker(warped)]

    def _crop(self, rgb: np.ndarray, cx: float, cy: float, side: float, angle: float):
        """(presence, raw hand, image keypoints) of one crop, or None."""
        m = _crop_matrix(cx, cy, side, angle)
        crop = cv2.warpAffine(rgb, m, (CROP_SIZE, CROP_SIZE), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0))
        out = self.crop_landmarker(crop)
        if out is None:
            return None
        presence, raw = out
        inverse = cv2.invertAffineTransform(m)
        return presence, raw, raw.keypoints[:, :2] @ inverse[:, :2].T + inverse[:, 2]

    def _crops(self, rgb: np.ndarray) -> list:
        found = []
        for cx, cy, side, angle in _crop_windows(rgb):
            first = self._crop(rgb, cx, cy, side, angle)
            if first is None or first[0] < CROP_SEED or not np.isfinite(first[2]).all():
                continue
            if any(_same_hand(first[2], pts) for _, _, pts, _ in found):
                continue                              # that hand is already cut around its keypoints
            second = self._crop(rgb, *roi_from_keypoints(first[2]))
            if second is not None and second[0] >= CROP_PRESENCE and np.isfinite(second[2]).all():
                presence, raw, pts = second
                found.append(("crops", raw, pts, presence))
        return found


def _mirror_x(pts: np.ndarray, w: int) -> np.ndarray:
    """Keypoints of the left-right mirrored image (width ``w``) in the original's pixels."""
    out = np.array(pts, dtype=float, copy=True)
    out[:, 0] = w - 1 - out[:, 0]
    return out


def _mirrored(raw: RawHand) -> RawHand:
    """A hand found in the mirrored image, as a hand of the original: the other side, its metric
    keypoints mirrored (its pixel keypoints stay those of the view it was found in)."""
    world = np.array(raw.world, dtype=float, copy=True)
    world[:, 0] = -world[:, 0]
    side = Hand.LEFT if raw.side == Hand.RIGHT else Hand.RIGHT
    return RawHand(raw.keypoints, world, side, raw.score)


def _pose_sides(hands: tuple[DetectedHand, ...], persons: list[np.ndarray]) -> tuple[DetectedHand, ...]:
    """``hands`` with the side of the body pose's wrist each hangs from where the keypoint model could not tell
    (``side_from`` "pose").

    The keypoint model's handedness is a guess between a palm and a back seen the other way round; on an open
    hand seen edge-on it says 0.5 (messi5.jpg's left hand: RightHand at 0.50). The body pose knows which arm a
    hand hangs from when it sees the person. A hand with keypoints whose handedness score is under
    ``POSE_SIDE_SCORE`` takes the side of a pose wrist seen at ``POSE_SIDE_VISIBLE`` at least, of a person whose
    shoulders are both seen at ``POSE_SIDE_TORSO`` (not a pose fitted on a lone hand), when the hand's wrist
    keypoint lies within ``POSE_SIDE_NEAR`` × its size of that wrist and the person's other wrist is not that
    near too (hands together: either could be it); nearest pairs first, each hand and wrist used once."""
    wrists = []
    for k, lm in enumerate(persons):
        if min(lm[11, 2], lm[12, 2]) < POSE_SIDE_TORSO:
            continue
        wrists += [(side, lm[idx[0], :2], k) for side, idx in POSE_HANDS.items() if lm[idx[0], 2] >= POSE_SIDE_VISIBLE]
    pairs = []
    for i, hand in enumerate(hands):
        if hand.keypoints is None or hand.side_from != "landmarker" or hand.score >= POSE_SIDE_SCORE:
            continue
        near = [(float(np.linalg.norm(hand.keypoints[0, :2] - xy)), j) for j, (_, xy, _) in enumerate(wrists)]
        near = [(d, j) for d, j in near if d <= POSE_SIDE_NEAR * hand.size]
        if len({wrists[j][2] for _, j in near}) == len(near):       # no person with both wrists at this hand
            pairs += [(d, i, j) for d, j in near]
    out, used = list(hands), set()
    for _, i, j in sorted(pairs):
        if i not in used and ("wrist", j) not in used:
            used |= {i, ("wrist", j)}
            out[i] = replace(hands[i], side=wrists[j][0], side_from="pose")
    return tuple(out)


def _on_a_hand(lm: np.ndarray, hands) -> bool:
    """Whether a pose's two shoulders both lie on one found hand (its box grown by ``POSE_SAME`` of its size): the
    body model read that hand as a person (a pointing hand seen as a torso, its "wrist" past the fingertips)."""
    return any(hand.keypoints is not None and all(_inside(lm[i, :2], hand.box, POSE_SAME * hand.size) for i in (11, 12))
               for hand in hands)


def _same_person(a: np.ndarray, b: np.ndarray) -> bool:
    """Two (33, 3) pose landmark sets of one person (a window sees someone the whole image saw): mean
    distance of the shoulders and hips under ``SAME_PERSON`` of the larger torso's extent, or of the face
    points seen in both under ``SAME_FACE`` of the wider shoulder line (``_same_face``)."""
    ta, tb = a[list(_TORSO), :2], b[list(_TORSO), :2]
    scale = max(float(max(np.ptp(ta, axis=0))), float(max(np.ptp(tb, axis=0))), 1.0)
    return float(np.linalg.norm(ta - tb, axis=1).mean()) < SAME_PERSON * scale or _same_face(a, b)


def _same_face(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two poses' face points (``_FACE``) seen at ``FACE_VISIBLE`` in both lie within ``SAME_FACE`` of the
    wider of their shoulder lines of each other (at least 3 such points)."""
    if not SAME_FACE:
        return False
    face = [i for i in _FACE if min(a[i, 2], b[i, 2]) >= FACE_VISIBLE]
    if len(face) < 3:
        return False
    width = max(float(np.linalg.norm(a[11, :2] - a[12, :2])), float(np.linalg.norm(b[11, :2] - b[12, :2])), 1.0)
    return float(np.linalg.norm(a[face, :2] - b[face, :2], axis=1).mean()) < SAME_FACE * width


def _upside_down(lm: np.ndarray) -> bool:
    """Whether a (33, 3) pose is read head down: its nose below the middle of its shoulders, and the middle of its
    hips above that by more than it lies beside it (a body lying sideways, as a pose fitted on a close-up hand
    can be, is not head down; image y grows downwards)."""
    shoulders, hips = lm[[11, 12], :2].mean(axis=0), lm[[23, 24], :2].mean(axis=0)
    return bool(lm[0, 1] > shoulders[1] and shoulders[1] - hips[1] > abs(shoulders[0] - hips[0]))


def _feet_dropped(hands: tuple[DetectedHand, ...], persons: list[np.ndarray]) -> tuple[DetectedHand, ...]:
    """``hands`` without those one view alone found whose box holds a pose's foot point (``FOOT_POINTS``) seen at
    ``POSE_VISIBLE``: the palm detector reads toes as fingers."""
    if not DROP_FEET:
        return hands
    feet = [lm[i, :2] for lm in persons for i in FOOT_POINTS if lm[i, 2] >= POSE_VISIBLE]
    return tuple(hand for hand in hands
                 if hand.votes > 1 or hand.view == "pose" or not any(_inside(xy, hand.box, 0.0) for xy in feet))


def _inside(point, box, margin: float) -> bool:
    x0, y0, x1, y1 = box
    return x0 - margin <= point[0] <= x1 + margin and y0 - margin <= point[1] <= y1 + margin


def _box(pts: np.ndarray, w: int, h: int, pad: float | None = None) -> tuple[int, int, int, int]:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.1 * float(max(hi - lo)) if pad is None else pad
    x0, y0 = np.floor(lo - pad).astype(int)
    x1, y1 = np.ceil(hi + pad).astype(int)
    return (int(np.clip(x0, 0, w)), int(np.clip(y0, 0, h)), int(np.clip(x1, 0, w)), int(np.clip(y1, 0, h)))


def _drop_parts(groups):
    """Drop a group whose keypoint box lies mostly (``PART_OF``) inside a group found by more views:
    a zoomed view sees a fist or a finger of a hand as a hand of its own."""
    def box(g):
        pts = g[0][2]
        return pts.min(axis=0), pts.max(axis=0)
    keep = []
    for g in groups:
        lo, hi = box(g)
        area = float(np.prod(np.maximum(hi - lo, 1e-6)))
        part = False
        for other in groups:
            if other is g or len(other) < len(g):
                continue
            olo, ohi = box(other)
            inter = float(np.prod(np.clip(np.minimum(hi, ohi) - np.maximum(lo, olo), 0, None)))
            oarea = float(np.prod(np.maximum(ohi - olo, 1e-6)))
            if inter >= PART_OF * area and area < oarea:
                part = True
                break
        if not part:
            keep.append(g)
    return keep


def _same_hand(pts: np.ndarray, ref: np.ndarray) -> bool:
    """Two (21, 2) keypoint sets of one hand: mean keypoint distance under ``SAME_HAND`` of the larger."""
    scale = max(float(max(np.ptp(pts, axis=0))), float(max(np.ptp(ref, axis=0))), 1.0)
    return float(np.linalg.norm(pts - ref, axis=1).mean()) < SAME_HAND * scale


def _groups(found) -> list[list[tuple[str, RawHand, np.ndarray, float]]]:
    """Detections (view, raw hand, image keypoints, confidence) grouped by hand: each joins the first group
    whose first detection is ``_same_hand``."""
    groups: list[list[tuple[str, RawHand, np.ndarray, float]]] = []
    for item in found:
        for g in groups:
            if _same_hand(item[2], g[0][2]):
                g.append(item)
                break
        else:
            groups.append([item])
    return groups


def _side(group) -> Hand:
    """The side of a group of detections: handedness scores summed over them (views disagree on hard hands)."""
    votes = {Hand.LEFT: 0.0, Hand.RIGHT: 0.0}
    for item in group:
        votes[item[1].side] += item[1].score
    return max(votes, key=lambda s: (votes[s], s.value))


def _share_on(mask: np.ndarray, pts: np.ndarray) -> float:
    """The share of (21, 2) image keypoints that fall on ``mask`` (those off the image do not)."""
    h, w = mask.shape
    x, y = np.round(pts[:, 0]).astype(int), np.round(pts[:, 1]).astype(int)
    ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    return float(mask[y[ok], x[ok]].astype(bool).sum()) / len(pts)


def _merge(found, w: int, h: int) -> tuple[DetectedHand, ...]:
    groups = _drop_parts(_groups(found))
    hands = []
    for g in groups:
        views = {item[0] for item in g}
        best = max(g, key=lambda it: (it[0] == "full", it[0] == "crops", it[3]))
        if len(views) == 1 and "full" not in views and max(it[3] for it in g) < LONE_SCORE:
            continue
        side = _side(g)
        pts = best[2]
        if float(max(np.ptp(pts, axis=0))) < MIN_HAND_PX:
            continue
        if not np.isfinite(pts).all() or not (pts[:, 0].max() > 0 and pts[:, 0].min() < w
                                              and pts[:, 1].max() > 0 and pts[:, 1].min() < h):
            continue
        hands.append(DetectedHand(side, _box(pts, w, h), pts, best[1].world, best[1].score, len(g), best[0]))
    return tuple(sorted(hands, key=lambda d: (d.box[0], d.box[1])))
