"""Grasp type and "holding" from 21 real keypoints, with a classifier trained only on the
project's generated 3-D hands (``hands.poses``: posture means + joint noise through the kinematic
chain, random size and orientation).

Features: the 8 skeleton arch features of ``hands.skeleton`` (finger longitudinal arches, thumb
oblique arches) plus 4 palm-closure features (each fingertip's distance to the palm centre over
palm length): a fist and a hand closed around a handle share their arches, they differ in how far
the fingertips stay from the palm. Both are computed on the keypoints ``retarget``-ed to the generated
hand's bone proportions (MediaPipe's real fingers are shorter and more even: see ``retarget``).
Classes: the 6 robot grasp types (PoS PoL PoP PrS PrL Rest, the postures of
``hands.poses.ROBOT_POSTURES``); the Rest class also gets the gestures of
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
thumb flexion alone 27/40. (The 8-10 of 12 against 8 for always-no once given for the 12 ``[extra]``
photographs held out was not leave one repository out: their repositories are in the rest.) Power vs precision is no more separable: on the 12 labelled power/precision images the
thumb-index distance and finger flexion of cup-wrapping hands (power) and block- or stone-pinching
hands (precision) overlap. The signal is not in these keypoints or these colour cues: telling an
object in the hand needs an object detector or segmentation, and none ships offline. What the
classifier does tell apart is a fist or thumbs-up (not holding) from a hand around something large.
``mirror hands`` therefore takes holding from ``holding`` (the person mask around the hand and the
thumb's flexion, fitted on real hands) and keeps this belief for the type given holding. (On the first
held-out set this saturates, P(power | holding) ~1.00 for nearly every hand: see the appearance model at
the end of this module, the rule chosen there.)
(The figures above are from before ``retarget``. Before -> with it, on the same detected hands (the
39-hand default views of c10c6c1's parent), holding leave one repository out as in ``bench_real``:
power/precision on the 8 labelled real photographs 2/8 -> 1/8 (of the 6 where a hand
has keypoints, 2 either way), on the 7 labelled clip frames 3/7 -> 5/7 (given holding 4/7 -> 6/7); this
classifier's own holding on the clip frames 7/12 -> 10/12, on the photographs 18/27 -> 17/27; the three
precision photographs (forks, a Go stone, glasses) still read as power.)
"""
from __future__ import annotations

import io
import json
import os
import warnings
import zipfile
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise
from pathlib import Path

import numpy as np

from reasoner.errors import MirrorError
from reasoner.fileio import atomic_write, read_bytes
from reasoner.observations import Belief, GraspClass, RobotGrasp, grasp_class

from ..cachedir import source_key, user_cache_dir
from ..hands.kinematics import DIGITS, LANDMARK_NAMES, SEGMENT_PROPORTIONS
from ..hands.skeleton import arch_features, check_keypoints

__all__ = ["AppearanceGraspModel", "GraspEstimate", "KeypointGraspModel", "appearance_key", "appearance_model",
           "cache_dir", "closure_features", "default_appearance_model", "default_grasp_model", "grasp_code",
           "grasp_features", "grasp_model", "hand_crop", "retarget", "training_key"]

_L = {n: i for i, n in enumerate(LANDMARK_NAMES)}
_TIPS = ("index_tip", "middle_tip", "ring_tip", "pinky_tip")
_PALM = ("wrist", "index_mcp", "middle_mcp", "ring_mcp", "pinky_mcp")
CODES = tuple(g.code for g in RobotGrasp)


#: each digit's chain of landmarks past the palm (thumb: CMC, MCP, IP, tip; fingers: MCP, PIP, DIP, tip)
_CHAINS = tuple(tuple(_L[f"{d}_{j}"] for j in (("cmc", "mcp", "ip", "tip") if d == "thumb" else ("mcp", "pip", "dip", "tip")))
                for d in DIGITS)
#: the generated hand's length of the bone ending at each chain landmark over its palm length (wrist to middle
#: MCP, which the kinematic chain sets to the middle metacarpal): the phalanges of ``SEGMENT_PROPORTIONS``
#: (the thumb's metacarpal too: CMC to MCP)
CANONICAL_BONES = {chain[k + 1]: SEGMENT_PROPORTIONS[d][k + (d != "thumb")] / SEGMENT_PROPORTIONS["middle"][0]
                   for d, chain in zip(DIGITS, _CHAINS) for k in range(3)}


def retarget(keypoints) -> np.ndarray:
    """(T, 21, D) keypoints with each digit's bones past the palm set to the generated hand's proportions
    (``CANONICAL_BONES`` × the hand's own palm length), each bone keeping its direction; the wrist, the
    thumb's CMC and the finger MCPs stay where they are.

    MediaPipe's metric world keypoints of real hands have shorter, more even phalanges than the generated
    hands (measured on the 55 real hands of the project's photographs and clip frames, over palm length:
    index 0.28/0.26/0.26 against 0.55/0.32/0.22, middle 0.35/0.28/0.31 against 0.60/0.38/0.24, thumb
    0.33/0.36/0.30 against 0.56/0.44/0.35; palm bones alike): features that mix bone lengths into a
    pose (the arch chord/path ratios, fingertip distances) put real hands outside every generated class,
    where naive Bayes answers Rest with ~1e-30 left for the grasp types. Retargeted, the features say the
    pose (the joint directions) alone. Unusable (NaN or zero-length) frames come back as they are."""
    kp, ok = check_keypoints(keypoints)
    out = kp.copy()
    palm = np.linalg.norm(kp[:, _L["middle_mcp"]] - kp[:, _L["wrist"]], axis=1)
    for chain in _CHAINS:
        for a, b in pairwise(chain):
            d = kp[:, b] - kp[:, a]
            n = np.linalg.norm(d, axis=1)
            ok &= (n > 1e-12) & (palm > 1e-12)
            with np.errstate(invalid="ignore", divide="ignore"):
                out[:, b] = out[:, a] + d / n[:, None] * (CANONICAL_BONES[b] * palm)[:, None]
    out[~ok] = kp[~ok]
    return out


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
    """(T, 12): arch features then closure features of the ``retarget``-ed keypoints (generated and real
    hands alike)."""
    kp = retarget(keypoints)
    return np.concatenate([arch_features(kp), closure_features(kp)], axis=1)


@lru_cache(maxsize=1)
def gesture_postures() -> dict[str, np.ndarray]:
    raw = json.loads(Path(__file__).with_name("gestures.json").read_text(encoding="utf-8"))
    return {name: np.radians(np.array([a for d in DIGITS for a in digits[d]], dtype=float))
            for name, digits in raw.items() if not name.startswith("_")}


def _gesture_poses(n: int, seed: int, noise) -> np.ndarray:
    """n generated gesture poses (3-D), drawn uniformly among ``gestures.json`` (``noise``: a
    ``hands.poses.PoseNoise``)."""
    import torch

    from ..hands.kinematics import landmarks
    from ..hands.poses import place
    rng = np.random.default_rng(seed)
    table = gesture_postures()
    names = sorted(table)
    mean = np.stack([table[names[i]] for i in rng.integers(0, len(names), size=n)])
    angles = np.clip(mean + rng.normal(scale=np.radians(noise.joint_noise_deg), size=mean.shape),
                     np.radians(-30), np.radians(120))
    return place(landmarks(torch.from_numpy(angles)).numpy(), rng, noise, 3)


def grasp_code(belief, holding: bool) -> str:
    """The grasp type said for a hand: the most likely of the five holding types when it holds (ties:
    the first in ``CODES``), else Rest. (The most likely of all six can be Rest for a hand judged to
    hold when the holding mass is spread over several types: Rest 0.43 against PrS 0.30.)"""
    if not holding:
        return "Rest"
    return max((c for c in CODES if c != "Rest"), key=lambda c: (belief[c], -CODES.index(c)))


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
    """Scaler → Gaussian naive Bayes as plain arrays (scikit-learn's ``StandardScaler`` and
    ``GaussianNB`` fitted, then read out), so that a cached model predicts without importing
    scikit-learn: ``mean``/``scale`` (F,), per class ``theta``/``var`` (C, F) and ``log_prior`` (C,),
    ``classes`` the C codes."""
    mean: np.ndarray
    scale: np.ndarray
    theta: np.ndarray
    var: np.ndarray
    log_prior: np.ndarray
    classes: tuple[str, ...]

    @classmethod
    def fit(cls, x: np.ndarray, y: np.ndarray) -> KeypointGraspModel:
        from sklearn.naive_bayes import GaussianNB
        from sklearn.preprocessing import StandardScaler
        scaler = StandardScaler().fit(x)
        bayes = GaussianNB().fit(scaler.transform(x), y)
        return cls(scaler.mean_.copy(), scaler.scale_.copy(), bayes.theta_.copy(), bayes.var_.copy(),
                   np.log(bayes.class_prior_), tuple(str(c) for c in bayes.classes_))

    def _proba(self, f: np.ndarray) -> np.ndarray:
        """GaussianNB.predict_proba on the scaled rows (the same sums, in numpy)."""
        z = (f - self.mean) / self.scale
        jll = (self.log_prior - 0.5 * np.log(2.0 * np.pi * self.var).sum(axis=1))[None, :] \
            - 0.5 * (((z[:, None, :] - self.theta[None]) ** 2) / self.var[None]).sum(axis=2)
        top = jll.max(axis=1, keepdims=True)
        log_norm = top + np.log(np.exp(jll - top).sum(axis=1, keepdims=True))
        return np.exp(jll - log_norm)

    def predict_proba(self, keypoints) -> np.ndarray:
        """(T, 6) beliefs over ``CODES`` (NaN rows where the keypoints are unusable)."""
        f = grasp_features(keypoints)
        ok = np.isfinite(f).all(axis=1)
        out = np.full((len(f), len(CODES)), np.nan)
        if ok.any():
            p = self._proba(f[ok])
            out[ok] = p[:, [self.classes.index(c) for c in CODES]]
        return out

    def estimate(self, keypoints) -> GraspEstimate | None:
        """The grasp of one hand (21, 2|3) keypoints; None when they are unusable."""
        p = self.predict_proba(keypoints)[0]
        if not np.isfinite(p).all():
            return None
        rest = float(p[CODES.index("Rest")])
        belief = {c: float(v) for c, v in zip(CODES, p)}
        code = grasp_code(belief, rest < 0.5)
        return GraspEstimate(code, belief[code], rest < 0.5, 1.0 - rest, Belief(belief))

    def to_bytes(self, key: str) -> bytes:
        buf = io.BytesIO()
        np.savez(buf, key=np.array(key), classes=np.array(self.classes), mean=self.mean, scale=self.scale,
                 theta=self.theta, var=self.var, log_prior=self.log_prior)
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes, key: str) -> KeypointGraspModel:
        """The model of a cache file written by ``to_bytes`` with the same ``key``; ``ValueError``
        saying what is wrong otherwise (another key, missing or malformed arrays, not an .npz)."""
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as z:
                arrays = {name: z[name] for name in ("key", "classes", "mean", "scale", "theta", "var", "log_prior")}
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise ValueError(f"not a grasp model file ({exc})") from None
        if str(arrays["key"]) != key:
            raise ValueError("trained from other inputs (key differs)")
        classes = tuple(str(c) for c in arrays["classes"].reshape(-1))
        numbers = ("mean", "scale", "theta", "var", "log_prior")
        odd = [n for n in numbers if arrays[n].dtype.kind not in "fiu"]      # complex, text, records, ...
        if odd:
            raise ValueError(f"arrays not of real numbers ({', '.join(odd)})")
        mean, scale, theta, var, prior = (np.asarray(arrays[n], dtype=float) for n in numbers)
        n, f = len(classes), N_FEATURES
        if (sorted(classes) != sorted(CODES) or mean.shape != (f,) or scale.shape != (f,) or theta.shape != (n, f)
                or var.shape != (n, f) or prior.shape != (n,)):
            raise ValueError("arrays of the wrong shape or classes")
        if not all(np.isfinite(a).all() for a in (mean, scale, theta, var, prior)) or (var <= 0).any() \
                or (scale <= 0).any():
            raise ValueError("non-finite or non-positive values")
        return cls(mean, scale, theta, var, prior, classes)


#: the files the default model is trained from (postures, gestures, the kinematic chain, the pose
#: generator, the features, this trainer): a change to any of them retrains it
_TRAINED_FROM = ("realhands/grasp.py", "realhands/gestures.json", "hands/poses.py", "hands/postures.json",
                 "hands/kinematics.py", "hands/skeleton.py")
_LIBRARIES = ("numpy", "torch", "pytorch-kinematics", "scikit-learn")
N_FEATURES = 12


def cache_dir() -> Path:
    """``$MIRROR_CACHE/realhands`` or ``~/.cache/mirror/realhands`` (``perception_plugins.cachedir``)."""
    return user_cache_dir("realhands")


def training_key(seed: int, n_per_class: int) -> str:
    """sha256 of what the default model is trained from: the bytes of ``_TRAINED_FROM``, the
    libraries' versions (their numbers can differ), the seed and the size."""
    return source_key(f"grasp-keypoints-v1 seed={seed} n={n_per_class}", Path(__file__).resolve().parents[1],
                      _TRAINED_FROM, _LIBRARIES)


def _train(seed: int, n_per_class: int) -> KeypointGraspModel:
    from ..hands.poses import ROBOT_POSTURES, PoseNoise, generate_poses
    noise = PoseNoise(max_rotation_deg=180.0)
    kp, labels = generate_poses(ROBOT_POSTURES, n_per_class, seed=seed, dims=3, noise=noise)
    gestures = _gesture_poses(n_per_class, seed + 1, noise)
    x = grasp_features(np.concatenate([kp, gestures]))
    y = np.array([g.code for g in labels] + ["Rest"] * len(gestures))
    ok = np.isfinite(x).all(axis=1)
    return KeypointGraspModel.fit(x[ok], y[ok])


def grasp_model(seed: int = 0, n_per_class: int = 400, *, cache: str | os.PathLike | bool | None = None
                ) -> KeypointGraspModel:
    """The model trained on generated 3-D hands (``ROBOT_POSTURES`` + gestures as Rest), read from
    the cache file of its ``training_key`` in ``cache`` (default ``cache_dir()``; ``False``: no
    cache) when there is one, else trained (torch, scikit-learn: a few CPU seconds) and written there
    atomically. A cache file that cannot be read back (corrupt, truncated, other inputs) is retrained
    over with a warning; a cache folder that cannot be written only warns."""
    if cache is False:
        return _train(seed, n_per_class)
    key = training_key(seed, n_per_class)
    path = Path(cache_dir() if cache in (None, True) else cache) / f"grasp-keypoints-{key[:24]}.npz"
    if path.exists():
        try:
            return KeypointGraspModel.from_bytes(read_bytes(path), key)
        except (MirrorError, ValueError) as exc:
            warnings.warn(f"grasp model cache {path}: {exc}; retraining", RuntimeWarning, stacklevel=2)
    model = _train(seed, n_per_class)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, model.to_bytes(key))
    except (OSError, MirrorError) as exc:
        warnings.warn(f"grasp model cache {path}: not written ({exc})", RuntimeWarning, stacklevel=2)
    return model


@lru_cache(maxsize=2)
def default_grasp_model(seed: int = 0, n_per_class: int = 400) -> KeypointGraspModel:
    """``grasp_model`` with the default cache, once per process."""
    return grasp_model(seed, n_per_class)


# --- the grasp type and holding from the hand's appearance (issue 23) -------------------------------------
#
# Chosen from the first held-out set of real photographs (benchmarks/realdata_heldout.tsv, scored once at
# 07:22 UTC, /tmp/team/r5/B_heldout.txt; nothing fitted on it): on the hands 'ours' found there the HoG +
# bag-of-words + SVM baseline of ``grasp.hog_baseline`` (trained on the rendered robot6 hand patches only)
# on each hand's crop scored power/precision 13/19 and holding 24/36 (always-no 16/36), the keypoint
# classifier + person+thumb holding 7/19 and 20/36 (its P(power|holding) ~1.00 for nearly every hand). The
# rule fixed here, before the second held-out set is scored: a hand's grasp type AND its holding are the
# baseline's answer on its crop (``hand_crop``), the keypoints and the person mask are not used; a hand
# the body pose placed (no keypoints) gets one too, as the baseline's did. ``p_holding`` is a score, not
# a calibrated probability: sigmoid(best holding type's one-vs-rest decision value - Rest's), >= 0.5
# exactly when the SVM's one-vs-rest answer is a holding type (its ``predict`` but for ovo vote ties:
# 89 of 90 rendered check patches agree with ``bench_real._hog_model``'s predict). Read through
# ``hand_readings(grasp_from="appearance")``; ``"appearance+person"`` is the type from here with holding
# from ``holding`` where its cues are measured (a second candidate, not the rule).
# On the development set (bench_real photos + frames, 07:38-07:45 UTC, load ~1-2, the same run as 'ours'
# with leave-one-repository-out holding): holding 11/27 photos + 9/12 frames (ours 19/27 + 10/12,
# always-no 18/27 + 5/12), power/precision 2/8 + 3/7 (ours 1/8 + 5/7): the development set does not
# agree with held-out set 1; both are small. Cost (one photo, 2 hands, cache warm, load ~1): 4.3 s ->
# 6.7 s a process, of which 1.7 s is importing scikit-learn's SVC (``grasp.hog_baseline`` imports it at
# module level) and 0.4 s rebuilding the SVM from the cached histograms; a cold cache trains once (7.4 s).
# Since then the cache holds the fitted SVM's arrays (``grasp.hog_baseline.RbfSvm``, decided in numpy): a warm
# cache imports no scikit-learn; `mirror hands` on one development photo (mmpose_coco_000000000785.jpg, default
# --grasp-from learnt, same JSON out) 5.7 -> 3.9 CPU s a process, back to back at load 10.6.

#: the crop side the appearance model reads (the rendered patches' size)
APPEARANCE_SIZE = 64
#: what the appearance model is trained from (a change retrains it)
_APPEARANCE_FROM = ("realhands/grasp.py", "grasp/patches.py", "grasp/hog_baseline.py", "hands/poses.py",
                    "hands/postures.json", "hands/kinematics.py")
_APPEARANCE_LIBRARIES = ("numpy", "torch", "pytorch-kinematics", "scikit-learn", "scikit-image",
                         "opencv-python", "opencv-python-headless", "opencv-contrib-python")


def hand_crop(grey: np.ndarray, box, size: int = APPEARANCE_SIZE) -> np.ndarray:
    """(size, size) uint8 crop of a grey image: the square around a hand's box (side the box's longer
    side, at least 16 px), centred on it, scaled to ``size``; edges replicated past the image."""
    import cv2
    x0, y0, x1, y1 = box
    side = max(x1 - x0, y1 - y0, 16)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    m = cv2.getRotationMatrix2D((cx, cy), 0, float(size) / side)
    m[0, 2] += size / 2 - cx
    m[1, 2] += size / 2 - cy
    return cv2.warpAffine(grey, m, (size, size), borderMode=cv2.BORDER_REPLICATE)


@dataclass(frozen=True, eq=False)
class _Codebook:
    """The k-means codebook read back from the cache: each descriptor's nearest centre (what
    ``MiniBatchKMeans.predict`` answers), so ``HogBowSvm.histograms`` runs on it unchanged."""
    centres: np.ndarray

    @property
    def n_clusters(self) -> int:
        return len(self.centres)

    def predict(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        d = (x * x).sum(axis=1)[:, None] - 2.0 * x @ self.centres.T + (self.centres ** 2).sum(axis=1)[None, :]
        return d.argmin(axis=1)


@dataclass(frozen=True, eq=False)
class AppearanceGraspModel:
    """``grasp.hog_baseline.HogBowSvm`` trained on rendered 6-type hand patches, answering for a hand crop."""
    hog: object

    def estimate_crop(self, crop: np.ndarray) -> GraspEstimate:
        """The grasp of one (64, 64) grey crop (``hand_crop``): see the rule above."""
        hist = self.hog.histograms([crop])
        d = np.asarray(self.hog.svm.decision_function(hist), dtype=float).reshape(-1)
        classes = [str(c) for c in self.hog.svm.classes_]
        score = dict(zip(classes, d))
        held = [c for c in CODES if c != "Rest"]
        top = max(score[c] for c in held)
        p_holding = float(1.0 / (1.0 + np.exp(-(top - score["Rest"]))))
        e = np.exp(np.array([score[c] for c in held]) - top)
        belief = {"Rest": 1.0 - p_holding, **{c: float(p_holding * v / e.sum()) for c, v in zip(held, e)}}
        code = grasp_code(belief, p_holding >= 0.5)
        return GraspEstimate(code, float(belief[code]), p_holding >= 0.5, p_holding, Belief(belief))

    def estimate(self, image: np.ndarray, box) -> GraspEstimate:
        """The grasp of the hand in ``box`` of a BGR (H, W, 3) or grey (H, W) uint8 image."""
        import cv2
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
        return self.estimate_crop(hand_crop(grey, box))


def appearance_key(n_per_class: int, seed: int = 0) -> str:
    """sha256 of what the appearance model is trained from (``_APPEARANCE_FROM``'s bytes, the libraries'
    versions, the size and seed)."""
    return source_key(f"grasp-appearance-v1 seed={seed} n={n_per_class} words=64",
                      Path(__file__).resolve().parents[1], _APPEARANCE_FROM, _APPEARANCE_LIBRARIES)


def _appearance_train(n_per_class: int, seed: int):
    """(model, codebook centres, training histograms, labels): ``bench_real``'s HoG baseline."""
    from ..grasp.hog_baseline import train_hog_bow_svm
    from ..grasp.patches import render_hand_patches
    patches, labels = render_hand_patches("robot6", n_per_class, size=APPEARANCE_SIZE, seed=seed)
    codes = {g.value: g.code for g in RobotGrasp}
    y = [codes[label] for label in labels]
    hog = train_hog_bow_svm(list(patches), y, words=64, seed=seed)
    return hog, np.asarray(hog.codebook.cluster_centers_, dtype=float), hog.histograms(list(patches)), y


def appearance_model(n_per_class: int = 120, seed: int = 0, *, cache: str | os.PathLike | bool | None = None
                     ) -> AppearanceGraspModel:
    """The appearance model read from the cache file of its ``appearance_key`` in ``cache`` (default
    ``cache_dir()``; ``False``: none): the k-means codebook's centres and the fitted SVM's arrays
    (``grasp.hog_baseline.RbfSvm``: support vectors, dual coefficients, intercepts, gamma, classes), so that a
    warm cache decides in numpy and never imports scikit-learn; a cache file of the previous layout
    (centres and training histograms only) gets its SVM refitted on the histograms (deterministic: the same
    SVM as trained) and is rewritten with the arrays. No cache file: trained (patches rendered, k-means, SVM:
    several CPU seconds) and cached. An unreadable cache file is retrained over with a warning. ``cache=False``
    returns the freshly trained scikit-learn model."""
    from ..grasp.hog_baseline import HogBowSvm, RbfSvm, new_svm
    if cache is False:
        return AppearanceGraspModel(_appearance_train(n_per_class, seed)[0])
    key = appearance_key(n_per_class, seed)
    path = Path(cache_dir() if cache in (None, True) else cache) / f"grasp-appearance-{key[:24]}.npz"
    arrays = None
    if path.exists():
        try:
            with np.load(io.BytesIO(read_bytes(path)), allow_pickle=False) as z:
                if str(z["key"]) != key:
                    raise ValueError("trained from other inputs (key differs)")
                centres, hist, y = (np.asarray(z["centres"], dtype=float), np.asarray(z["hist"], dtype=float),
                                    [str(v) for v in z["labels"].reshape(-1)])
                svm = RbfSvm.from_arrays(z) if "svm_support" in z.files else None
            if (centres.ndim != 2 or centres.shape[1] != 36 or hist.shape != (len(y), len(centres))
                    or sorted(set(y)) != sorted(CODES) or not (np.isfinite(centres).all() and np.isfinite(hist).all())):
                raise ValueError("arrays of the wrong shape, classes or values")
            if svm is not None and (sorted(svm.classes_.tolist()) != sorted(CODES) or svm.support.shape[1] != len(centres)):
                raise ValueError("SVM arrays of other classes or another codebook size")
            if svm is not None:
                return AppearanceGraspModel(HogBowSvm(_Codebook(centres), svm, tuple(sorted(set(y))), 8))
            arrays = centres, hist, y, RbfSvm.from_svc(new_svm(seed).fit(hist, y))      # the previous layout
        except (MirrorError, ValueError, OSError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            warnings.warn(f"appearance model cache {path}: {exc}; retraining", RuntimeWarning, stacklevel=2)
    if arrays is None:
        hog, centres, hist, y = _appearance_train(n_per_class, seed)
        arrays = centres, hist, y, RbfSvm.from_svc(hog.svm)
    centres, hist, y, svm = arrays
    buf = io.BytesIO()
    np.savez(buf, key=np.array(key), centres=centres, hist=hist, labels=np.array(y), **svm.arrays())
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, buf.getvalue())
    except (OSError, MirrorError) as exc:
        warnings.warn(f"appearance model cache {path}: not written ({exc})", RuntimeWarning, stacklevel=2)
    return AppearanceGraspModel(HogBowSvm(_Codebook(centres), svm, tuple(sorted(set(y))), 8))


@lru_cache(maxsize=2)
def default_appearance_model(n_per_class: int = 120, seed: int = 0) -> AppearanceGraspModel:
    """``appearance_model`` with the default cache, once per process."""
    return appearance_model(n_per_class, seed)
