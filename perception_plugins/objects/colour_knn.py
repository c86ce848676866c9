"""Object recognition by colour (SPEC §8, lab): the kernel-weighted 8×8×4 HSV histogram of a
segment (``perception_plugins.tracking.colour``), k nearest neighbours among a few labelled
examples under the Hellinger distance √(1 − ρ) (ρ the Bhattacharyya coefficient), which is the
Euclidean distance between square-rooted histograms divided by √2.

``object_map`` labels every pixel of a frame: the class whose colour model (the mean of its
examples) explains the pixel best relative to a background model of the frame, or background.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from sklearn.neighbors import KNeighborsClassifier

from reasoner.errors import PerceptionError

from ..attention import skin_mask
from ..tracking.colour import ColourModel, bin_image, mask_histogram, n_bins

BACKGROUND = -1


@dataclass(frozen=True, eq=False)
class ColourKNN:
    """k-NN over square-rooted colour histograms; ``models`` are the per-class mean histograms."""
    knn: KNeighborsClassifier
    classes: tuple[str, ...]
    models: tuple[ColourModel, ...]
    max_distance: float

    def recognise(self, hists) -> list[tuple[str | None, float]]:
        """(name, Hellinger distance to the nearest example) per histogram; None beyond ``max_distance``."""
        h = np.sqrt(np.clip(np.atleast_2d(np.asarray(hists, float)), 0, None))
        if h.shape[1] != self.models[0].hist.shape[0]:
            raise PerceptionError(f"colour kNN: histograms must have {self.models[0].hist.shape[0]} bins, got {h.shape[1]}")
        dist, _ = self.knn.kneighbors(h, n_neighbors=1)
        names = self.knn.predict(h)
        return [(str(n) if d[0] / np.sqrt(2) <= self.max_distance else None, float(d[0] / np.sqrt(2)))
                for n, d in zip(names, dist)]

    def recognise_mask(self, image: np.ndarray, mask: np.ndarray) -> tuple[str | None, float]:
        return self.recognise(mask_histogram(bin_image(image), mask, n_bins(False))[None])[0]


def fit_colour_knn(hists, names, *, k: int = 3, max_distance: float = 0.85) -> ColourKNN:
    """Fit on labelled example histograms (rows normalised to sum 1)."""
    h = np.asarray(hists, float)
    if h.ndim != 2 or len(h) != len(names) or len(h) == 0:
        raise PerceptionError(f"colour kNN: need (n, bins) histograms with n names, got {h.shape} and {len(names)}")
    classes = tuple(sorted(set(map(str, names))))
    knn = KNeighborsClassifier(n_neighbors=min(k, len(h)), metric="euclidean").fit(np.sqrt(h), list(map(str, names)))
    models = []
    for c in classes:
        m = h[[str(n) == c for n in names]].mean(axis=0)
        models.append(ColourModel(m / m.sum()))
    return ColourKNN(knn, classes, tuple(models), max_distance)


def object_map(image: np.ndarray, recogniser: ColourKNN, *, ratio: float = 4.0, min_area: int = 30,
               exclude_skin: bool = True, only=None) -> np.ndarray:
    """Per-pixel class index into ``recogniser.classes`` (or BACKGROUND = -1).

    The frame's own histogram stands for the background (a table dominates the view); a pixel
    belongs to class c when q_c(h(x)) ≥ ``ratio`` · q_frame(h(x)) and c is the best such class;
    skin pixels are excluded; each class's pixels are closed and components under ``min_area``
    dropped. ``only``: names of the classes allowed to claim pixels (e.g. the objects known to
    be in the scene); indices still refer to ``recogniser.classes``."""
    bins = bin_image(image)
    nb = n_bins(False)
    frame_hist = np.bincount(bins.ravel(), minlength=nb).astype(float)
    frame_hist /= frame_hist.sum()
    allowed = np.array([only is None or c in only for c in recogniser.classes])
    like = np.stack([m.hist for m in recogniser.models]) * allowed[:, None]   # (C, nb)
    score = like / np.maximum(frame_hist[None], 1e-6)
    best = np.argmax(score, axis=0)
    ok = score[best, np.arange(nb)] >= ratio
    lut = np.where(ok, best, BACKGROUND)
    labels = lut[bins]
    if exclude_skin:
        labels[skin_mask(image)] = BACKGROUND
    out = np.full(labels.shape, BACKGROUND, np.int32)
    kernel = np.ones((3, 3), np.uint8)
    for c in np.flatnonzero(allowed):
        m = cv2.morphologyEx((labels == c).astype(np.uint8), cv2.MORPH_CLOSE, kernel)
        n, lab, stats, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
        for i in range(1, n):
            if stats[i, cv2.CC_STAT_AREA] >= min_area:
                out[(lab == i) & (out == BACKGROUND)] = c
    return out


def nearest_object(point, omap: np.ndarray, classes, reach: float) -> tuple[str | None, float]:
    """Hand–object association: the class with a pixel nearest to ``point`` (Euclidean), if within ``reach``."""
    x, y = point
    best, bd = None, float("inf")
    for c, name in enumerate(classes):
        ys, xs = np.nonzero(omap == c)
        if len(xs) == 0:
            continue
        d = float(np.sqrt(((xs - x) ** 2 + (ys - y) ** 2).min()))
        if d < bd:
            best, bd = name, d
    return (best, bd) if bd <= reach else (None, bd)
