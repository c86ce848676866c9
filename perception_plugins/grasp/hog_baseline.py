"""The HoG + bag-of-words + SVM baseline of SPEC §8 (thesis 2.3.2), reported beside the CNN.

Local descriptors: scikit-image HOG blocks (9 orientations, 8×8-pixel cells, 2×2-cell blocks,
L2-Hys), every block one word candidate; a k-means codebook (MiniBatchKMeans, seeded); each
image a normalised histogram of nearest words; an RBF SVM on the histograms (chi²-like
behaviour via the square-root "Hellinger" map).

scikit-learn is imported where it is used (``train_hog_bow_svm``, ``new_svm``), not with the module:
importing it costs seconds, and a model read back from a cache (``realhands.grasp``) needs no k-means.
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


def new_svm(seed: int = 0) -> SVC:
    """The baseline's SVM, not yet fitted (the one home of its settings: ``train_hog_bow_svm`` fits it
    on the histograms; a model whose codebook and histograms were kept is rebuilt with it)."""
    from sklearn.svm import SVC
    return SVC(kernel="rbf", C=10.0, gamma="scale", random_state=seed)
