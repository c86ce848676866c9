"""Skeleton-based grasp classification (SPEC §8, thesis 5.3.4): 8 arch features per frame from
21 hand landmarks, PCA, k-means discovery of 4 types, naive Bayes labelling of new frames.

The 8 parameters (our reading of "oblique and longitudinal arches"): for each finger (index,
middle, ring, pinky) the longitudinal arch as chord/path of its MCP→PIP→DIP→TIP polyline
(1 = straight, smaller = curled); for each finger the oblique arch from the thumb tip to the
fingertip, as distance over palm length (wrist→middle MCP). Both are invariant to hand size,
position and orientation, and are defined for 2-D and 3-D keypoints.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import SkeletonGrasp

from .kinematics import LANDMARK_NAMES

if TYPE_CHECKING:                       # scikit-learn and SciPy are imported where a model is fitted
    from sklearn.cluster import KMeans
    from sklearn.decomposition import PCA
    from sklearn.naive_bayes import GaussianNB
    from sklearn.preprocessing import StandardScaler

N_LANDMARKS = len(LANDMARK_NAMES)
_L = {name: i for i, name in enumerate(LANDMARK_NAMES)}
_FINGERS = ("index", "middle", "ring", "pinky")
FEATURE_NAMES = tuple([f"longitudinal_{f}" for f in _FINGERS] + [f"oblique_thumb_{f}" for f in _FINGERS])


def check_keypoints(keypoints, *, where: str = "keypoints") -> tuple[np.ndarray, np.ndarray]:
    """Validate (21, D) or (T, 21, D) keypoints, D ∈ {2, 3}. Returns (T, 21, D) float array and a
    (T,) mask of usable frames: a frame with any NaN/inf joint (occlusion) is unusable."""
    arr = np.asarray(keypoints, dtype=float)
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1] != N_LANDMARKS or arr.shape[2] not in (2, 3):
        raise PerceptionError(f"{where}: expected shape (frames, 21, 2|3) or (21, 2|3) in the 21-landmark "
                              f"layout (wrist, thumb CMC-MCP-IP-TIP, index..pinky MCP-PIP-DIP-TIP), "
                              f"got {tuple(np.shape(keypoints))}")
    ok = np.isfinite(arr).all(axis=(1, 2))
    return arr, ok


def arch_features(keypoints) -> np.ndarray:
    """(T, 8) arch features; rows of unusable (NaN) frames are NaN."""
    kp, ok = check_keypoints(keypoints)
    out = np.full((kp.shape[0], 8), np.nan)
    if not ok.any():
        return out
    p = kp[ok]
    palm = np.linalg.norm(p[:, _L["middle_mcp"]] - p[:, _L["wrist"]], axis=1)
    palm = np.where(palm > 1e-9, palm, np.nan)
    feats = []
    for f in _FINGERS:
        pts = p[:, [_L[f"{f}_{s}"] for s in ("mcp", "pip", "dip", "tip")]]
        path = np.linalg.norm(np.diff(pts, axis=1), axis=2).sum(axis=1)
        chord = np.linalg.norm(pts[:, -1] - pts[:, 0], axis=1)
        feats.append(chord / np.where(path > 1e-9, path, np.nan))
    for f in _FINGERS:
        feats.append(np.linalg.norm(p[:, _L["thumb_tip"]] - p[:, _L[f"{f}_tip"]], axis=1) / palm)
    out[ok] = np.stack(feats, axis=1)
    return out


@dataclass(frozen=True, eq=False)
class SkeletonGraspModel:
    """Fitted scaler → PCA → naive Bayes, with the k-means clusters it was labelled from."""
    scaler: StandardScaler
    pca: PCA
    kmeans: KMeans
    cluster_types: tuple[SkeletonGrasp, ...]   # k-means cluster index → discovered type
    bayes: GaussianNB
    dims: int

    @property
    def classes(self) -> tuple[SkeletonGrasp, ...]:
        return tuple(SkeletonGrasp(c) for c in self.bayes.classes_)

    def _embed(self, keypoints) -> tuple[np.ndarray, np.ndarray]:
        feats = arch_features(keypoints)
        ok = np.isfinite(feats).all(axis=1)
        z = np.full((feats.shape[0], self.pca.n_components_), np.nan)
        if ok.any():
            z[ok] = self.pca.transform(self.scaler.transform(feats[ok]))
        return z, ok

    def predict_proba(self, keypoints) -> tuple[np.ndarray, np.ndarray]:
        """(T, 4) class probabilities in ``classes`` order (NaN rows for unusable frames), and the mask."""
        z, ok = self._embed(keypoints)
        out = np.full((z.shape[0], len(self.bayes.classes_)), np.nan)
        if ok.any():
            out[ok] = self.bayes.predict_proba(z[ok])
        return out, ok

    def predict(self, keypoints) -> list[SkeletonGrasp | None]:
        """One type per frame; None for a frame with NaN joints."""
        proba, ok = self.predict_proba(keypoints)
        classes = self.classes
        return [classes[int(np.argmax(row))] if good else None for row, good in zip(proba, ok)]


def fit_skeleton_classifier(keypoints, labels, *, n_components: int = 4, seed: int = 0) -> SkeletonGraspModel:
    """PCA on arch features, k-means (k=4) discovery, clusters named by one-to-one matching with the
    given labels (Hungarian on the contingency table), naive Bayes on the cluster assignments."""
    from scipy.optimize import linear_sum_assignment
    from sklearn.cluster import KMeans
    from sklearn.decomposition import PCA
    from sklearn.naive_bayes import GaussianNB
    from sklearn.preprocessing import StandardScaler
    feats = arch_features(keypoints)
    ok = np.isfinite(feats).all(axis=1)
    if ok.sum() < 8:
        raise PerceptionError(f"skeleton classifier: need at least 8 usable poses, got {int(ok.sum())}")
    labels = [SkeletonGrasp(l) for l, good in zip(labels, ok) if good]
    types = sorted(set(labels), key=lambda g: list(SkeletonGrasp).index(g))
    if len(types) != 4:
        raise PerceptionError(f"skeleton classifier: training labels must cover the 4 types, got {[t.value for t in types]}")
    x = feats[ok]
    scaler = StandardScaler().fit(x)
    pca = PCA(n_components=n_components, random_state=seed).fit(scaler.transform(x))
    z = pca.transform(scaler.transform(x))
    km = KMeans(n_clusters=4, n_init=10, random_state=seed).fit(z)
    table = np.zeros((4, 4))
    for c, l in zip(km.labels_, labels):
        table[c, types.index(l)] += 1
    rows, cols = linear_sum_assignment(-table)
    cluster_types = tuple(types[cols[list(rows).index(c)]] for c in range(4))
    named = np.array([cluster_types[c].value for c in km.labels_])
    bayes = GaussianNB().fit(z, named)
    return SkeletonGraspModel(scaler, pca, km, cluster_types, bayes, int(np.shape(keypoints)[-1]))


@lru_cache(maxsize=4)
def default_skeleton_model(dims: int = 3, seed: int = 0, n_per_class: int = 400) -> SkeletonGraspModel:
    """The model trained on generated poses (see ``poses``), cached per process."""
    from .poses import SKELETON_POSTURES, PoseNoise, generate_poses
    noise = PoseNoise(max_rotation_deg=180.0 if dims == 3 else 40.0)
    kp, labels = generate_poses(SKELETON_POSTURES, n_per_class, seed=seed, dims=dims, noise=noise)
    return fit_skeleton_classifier(kp, labels, seed=seed)
