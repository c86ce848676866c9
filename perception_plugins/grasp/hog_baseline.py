"""The HoG + bag-of-words + SVM baseline of SPEC §8 (thesis 2.3.2), reported beside the CNN.

Local descriptors: scikit-image HOG blocks (9 orientations, 8×8-pixel cells, 2×2-cell blocks,
L2-Hys), every block one word candidate; a k-means codebook (MiniBatchKMeans, seeded); each
image a normalised histogram of nearest words; an RBF SVM on the histograms (chi²-like
behaviour via the square-root "Hellinger" map).

scikit-learn is imported where it is used (``train_hog_bow_svm``, ``new_svm``, ``RbfSvm.from_svc``), not
with the module: importing it costs seconds, and a model read back from a cache (``realhands.grasp``) needs
neither k-means nor the SVC: ``RbfSvm`` holds what a fitted RBF ``SVC`` decides with (support vectors, dual
coefficients, intercepts, gamma, classes) and evaluates its one-vs-rest decision function and its prediction
in numpy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from skimage.feature import hog

from reasoner.errors import PerceptionError

if TYPE_CHECKING:
    from sklearn.cluster import MiniBatchKMeans
    from sklearn.svm import SVC


def hog_blocks(image: np.ndarray, cell: int = 8) -> np.ndarray:
    """(blocks, 36) local HOG descriptors of one grey (H, W) or colour (H, W, 3) image."""
    img = np.asarray(image, dtype=float)
    if img.ndim == 3:
        img = img.mean(axis=2)
    if img.ndim != 2 or min(img.shape) < 2 * cell:
        raise PerceptionError(f"HOG: image must be 2-D and at least {2 * cell} px, got {np.shape(image)}")
    blocks = hog(img, orientations=9, pixels_per_cell=(cell, cell), cells_per_block=(2, 2),
                 block_norm="L2-Hys", feature_vector=False)
    return blocks.reshape(-1, 36)


@dataclass(frozen=True, eq=False)
class HogBowSvm:
    codebook: MiniBatchKMeans
    svm: SVC
    classes: tuple[str, ...]
    cell: int

    def histograms(self, images) -> np.ndarray:
        k = self.codebook.n_clusters
        out = np.zeros((len(images), k))
        for i, img in enumerate(images):
            words = self.codebook.predict(hog_blocks(img, self.cell))
            out[i] = np.bincount(words, minlength=k)
        out /= np.maximum(out.sum(axis=1, keepdims=True), 1)
        return np.sqrt(out)

    def predict(self, images) -> list[str]:
        return [str(c) for c in self.svm.predict(self.histograms(images))]


def train_hog_bow_svm(images, labels, *, words: int = 64, cell: int = 8, seed: int = 0,
                      max_descriptors: int = 20000) -> HogBowSvm:
    if len(images) != len(labels) or len(images) == 0:
        raise PerceptionError(f"HoG baseline: {len(images)} images, {len(labels)} labels")
    from sklearn.cluster import MiniBatchKMeans
    rng = np.random.default_rng(seed)
    descs = np.concatenate([hog_blocks(img, cell) for img in images])
    if len(descs) > max_descriptors:
        descs = descs[rng.choice(len(descs), max_descriptors, replace=False)]
    codebook = MiniBatchKMeans(n_clusters=words, random_state=seed, n_init=3, batch_size=2048).fit(descs)
    model = HogBowSvm(codebook, new_svm(seed), tuple(sorted(set(map(str, labels)))), cell)
    model.svm.fit(model.histograms(images), [str(l) for l in labels])
    return model


_SVM_ARRAYS = ("svm_support", "svm_dual", "svm_intercept", "svm_n_support", "svm_gamma", "svm_classes")


@dataclass(frozen=True, eq=False)
class RbfSvm:
    """A fitted multi-class RBF ``sklearn.svm.SVC`` (``decision_function_shape="ovr"``, libsvm's one-vs-one
    machines) as plain arrays: ``support`` (S, F) support vectors grouped by class, ``dual`` (C-1, S) dual
    coefficients, ``intercept`` (C(C-1)/2,) of the one-vs-one pairs (0,1), (0,2), ... (C-2, C-1),
    ``n_support`` (C,), ``gamma`` and ``classes``. ``decision_function`` and ``predict`` answer as the SVC
    does (the same sums; ``test_realhands_appearance`` checks them equal to 1e-9) without scikit-learn."""
    support: np.ndarray
    dual: np.ndarray
    intercept: np.ndarray
    n_support: np.ndarray
    gamma: float
    classes_: np.ndarray

    def __post_init__(self):
        c = len(self.classes_)
        s = np.shape(self.support)[0] if np.ndim(self.support) == 2 else -1
        if (c < 3 or s < 1 or np.shape(self.dual) != (c - 1, s) or np.shape(self.intercept) != (c * (c - 1) // 2,)
                or np.shape(self.n_support) != (c,) or int(np.sum(self.n_support)) != s
                or (np.asarray(self.n_support) < 1).any() or not np.isfinite(self.gamma) or self.gamma <= 0
                or not all(np.isfinite(a).all() for a in (self.support, self.dual, self.intercept))):
            raise PerceptionError(f"RBF SVM arrays of the wrong shape or values (support {np.shape(self.support)}, "
                                  f"dual {np.shape(self.dual)}, intercept {np.shape(self.intercept)}, "
                                  f"n_support {np.shape(self.n_support)}, {c} classes, gamma {self.gamma})")

    @classmethod
    def from_svc(cls, svc) -> RbfSvm:
        """The arrays of a fitted RBF ``SVC`` of three or more classes."""
        if getattr(svc, "kernel", None) != "rbf" or len(svc.classes_) < 3 or svc.decision_function_shape != "ovr":
            raise PerceptionError("RbfSvm: needs a fitted multi-class RBF SVC with one-vs-rest decisions")
        return cls(np.asarray(svc.support_vectors_, float).copy(), np.asarray(svc.dual_coef_, float).copy(),
                   np.asarray(svc.intercept_, float).copy(), np.asarray(svc.n_support_, np.int64).copy(),
                   float(svc._gamma), np.asarray([str(c) for c in svc.classes_]))

    def ovo(self, x) -> np.ndarray:
        """(n, C(C-1)/2) one-vs-one decision values (libsvm's: > 0 votes for the pair's first class)."""
        x = np.asarray(x, dtype=float).reshape(len(x), -1)
        d2 = (x * x).sum(axis=1)[:, None] - 2.0 * x @ self.support.T + (self.support ** 2).sum(axis=1)[None, :]
        k = np.exp(-self.gamma * np.maximum(d2, 0.0))
        start = np.concatenate([[0], np.cumsum(self.n_support)])
        c = len(self.classes_)
        out = np.empty((len(x), c * (c - 1) // 2))
        p = 0
        for i in range(c):
            for j in range(i + 1, c):
                si, sj = slice(start[i], start[i + 1]), slice(start[j], start[j + 1])
                out[:, p] = k[:, si] @ self.dual[j - 1, si] + k[:, sj] @ self.dual[i, sj] + self.intercept[p]
                p += 1
        return out

    def decision_function(self, x) -> np.ndarray:
        """(n, C) one-vs-rest decision values: votes plus the summed confidences scaled into (-1/3, 1/3), as
        ``SVC.decision_function`` (scikit-learn's ``_ovr_decision_function`` on the one-vs-one values)."""
        dec = self.ovo(x)
        c = len(self.classes_)
        votes, conf = np.zeros((len(dec), c)), np.zeros((len(dec), c))
        p = 0
        for i in range(c):
            for j in range(i + 1, c):
                conf[:, i] += dec[:, p]
                conf[:, j] -= dec[:, p]
                votes[:, i] += dec[:, p] >= 0
                votes[:, j] += dec[:, p] < 0
                p += 1
        return votes + conf / (3 * (np.abs(conf) + 1))

    def predict(self, x) -> np.ndarray:
        """libsvm's one-vs-one vote (> 0 to the pair's first class; a tie to the first class in ``classes_``)."""
        dec = self.ovo(x)
        c = len(self.classes_)
        votes = np.zeros((len(dec), c), dtype=int)
        p = 0
        for i in range(c):
            for j in range(i + 1, c):
                votes[:, i] += dec[:, p] > 0
                votes[:, j] += dec[:, p] <= 0
                p += 1
        return self.classes_[votes.argmax(axis=1)]

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays to store (``np.savez``; no object arrays, read back with ``allow_pickle=False``)."""
        return dict(zip(_SVM_ARRAYS, (self.support, self.dual, self.intercept, self.n_support,
                                      np.array(self.gamma), np.asarray(self.classes_, dtype=str))))

    @classmethod
    def from_arrays(cls, z) -> RbfSvm:
        """The model of ``arrays()`` read back (a mapping such as an open ``np.load``); ``PerceptionError`` when
        an array is missing, not of numbers, or of the wrong shape."""
        missing = [n for n in _SVM_ARRAYS if n not in z]
        if missing:
            raise PerceptionError(f"RBF SVM arrays missing: {', '.join(missing)}")
        a = {n: np.asarray(z[n]) for n in _SVM_ARRAYS}
        odd = [n for n in _SVM_ARRAYS[:5] if a[n].dtype.kind not in "fiu"]
        if odd:
            raise PerceptionError(f"RBF SVM arrays not of real numbers: {', '.join(odd)}")
        if a["svm_gamma"].shape != ():
            raise PerceptionError("RBF SVM: gamma is not one number")
        return cls(a["svm_support"].astype(float), a["svm_dual"].astype(float), a["svm_intercept"].astype(float),
                   a["svm_n_support"].astype(np.int64), float(a["svm_gamma"]),
                   np.asarray([str(c) for c in a["svm_classes"].reshape(-1)]))


def new_svm(seed: int = 0) -> SVC:
    """The baseline's SVM, not yet fitted (the one home of its settings: ``train_hog_bow_svm`` fits it
    on the histograms; a model whose codebook and histograms were kept is rebuilt with it)."""
    from sklearn.svm import SVC
    return SVC(kernel="rbf", C=10.0, gamma="scale", random_state=seed)
