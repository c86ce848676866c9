"""Top-down attention: an object under manipulation is where a hand region meets high torque.

``skin_mask`` is a plain colour model of skin (YCrCb box, Chai & Ngan's ranges) used when no hand
track is given; the hands plugin supplies better hand regions when it runs.
"""
from __future__ import annotations

import cv2
import numpy as np

from .torque import Fixation

__all__ = ["skin_mask", "hand_distance", "manipulated", "rank_by_hands"]


def skin_mask(image: np.ndarray, cr=(138, 178), cb=(77, 127), min_luma: int = 60, open_px: int = 1) -> np.ndarray:
    """Pixels whose Cr/Cb fall in the skin box (H×W bool), opened to drop speckle."""
    ycc = cv2.cvtColor(image, cv2.COLOR_BGR2YCrCb)
    y, r, b = ycc[:, :, 0], ycc[:, :, 1], ycc[:, :, 2]
    m = ((r >= cr[0]) & (r <= cr[1]) & (b >= cb[0]) & (b <= cb[1]) & (y >= min_luma)).astype(np.uint8)
    if open_px:
        kernel = np.ones((2 * open_px + 1, 2 * open_px + 1), np.uint8)
        m = cv2.morphologyEx(m, cv2.MORPH_OPEN, kernel)
    return m.astype(bool)


def hand_distance(hands: np.ndarray) -> np.ndarray:
    """Distance in pixels from every pixel to the nearest hand pixel (inf-like when no hand)."""
    if not hands.any():
        return np.full(hands.shape, 1e6, np.float32)
    return cv2.distanceTransform((~hands).astype(np.uint8), cv2.DIST_L2, 3)


def manipulated(fix: list[Fixation], hands: np.ndarray, reach: float = 1.0) -> list[Fixation]:
    """Fixations whose patch (side × ``reach``) touches a hand region: candidate manipulated objects."""
    dist = hand_distance(hands)
    return [f for f in fix if dist[f.y, f.x] <= reach * f.scale]


def rank_by_hands(fix: list[Fixation], hands: np.ndarray) -> list[Fixation]:
    """Fixations ordered by |τ| discounted by distance to the nearest hand (top-down priority)."""
    dist = hand_distance(hands)
    score = [abs(f.torque) / (1.0 + dist[f.y, f.x] / max(f.scale, 1)) for f in fix]
    order = sorted(range(len(fix)), key=lambda i: (-score[i], fix[i].y, fix[i].x))
    return [fix[i] for i in order]
