"""Object candidate regions without object models: pixels whose colour bin is rare in the frame
border (a table or wall fills the border; manipulated objects rarely touch it), skin excluded,
cleaned by opening and closing; connected components of enough area."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..attention import skin_mask
from ..tracking.colour import bin_image, n_bins


@dataclass(frozen=True, eq=False)
class Region:
    mask: np.ndarray
    centroid: tuple[float, float]
    box: tuple[int, int, int, int]
    area: int


def salient_regions(image: np.ndarray, *, border: float = 0.08, rare: float = 0.004, min_area: int = 40) -> list[Region]:
    h, w = image.shape[:2]
    bins = bin_image(image)
    b = max(1, int(border * min(h, w)))
    ring = np.concatenate([bins[:b].ravel(), bins[-b:].ravel(), bins[:, :b].ravel(), bins[:, -b:].ravel()])
    hist = np.bincount(ring, minlength=n_bins(False)).astype(float)
    hist /= hist.sum()
    fg = (hist[bins] < rare) & ~skin_mask(image)
    k = np.ones((3, 3), np.uint8)
    fg = cv2.morphologyEx(cv2.morphologyEx(fg.astype(np.uint8), cv2.MORPH_OPEN, k), cv2.MORPH_CLOSE, k)
    n, lab, stats, cents = cv2.connectedComponentsWithStats(fg, connectivity=8)
    out = []
    for i in range(1, n):
        area = int(stats[i, cv2.CC_STAT_AREA])
        if area >= min_area:
            x, y, bw, bh = (int(v) for v in stats[i, :4])
            out.append(Region(lab == i, (float(cents[i][0]), float(cents[i][1])), (x, y, x + bw, y + bh), area))
    return sorted(out, key=lambda r: -r.area)


def region_patch(image: np.ndarray, region: Region, size: int = 32, margin: float = 1.2) -> np.ndarray:
    """Square BGR patch around a region (its box side × ``margin``), resized to ``size``."""
    x0, y0, x1, y1 = region.box
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    half = max(x1 - x0, y1 - y0) * margin / 2 + 1
    pad = int(half) + 2
    padded = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
    xa, ya = int(round(cx - half)) + pad, int(round(cy - half)) + pad
    side = max(2, int(round(2 * half)))
    return cv2.resize(padded[ya:ya + side, xa:xa + side], (size, size), interpolation=cv2.INTER_AREA)
