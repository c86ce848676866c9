"""Hands from skin colour when the table is skin-coloured too (issue 23).

``attention.skin_mask`` is a fixed YCrCb box. A pale wood or marble table can fall inside it,
and then 40–97 % of the frame is "hand": every object touches the hand, none is acquired on
the table. ``skin_hands`` keeps a per-video background for that case:

- warm-up: over the first ``skin_warmup`` frames, a pixel whose colour stays put (normalised
  rgb within ``skin_chroma_tol`` in L1, luma within a factor ``skin_luma_ratio`` of the first
  frame, both on a 5×5 box blur) is *static*. When the first frame's skin pixels that stay
  static cover ``skin_table_frac`` of the frame or more, the video is in *table mode*; otherwise
  the hand mask is ``skin_mask`` unchanged, every frame (a first frame under ``skin_table_frac``
  skin decides it at once, so such a video gets exactly the old mask: the lab's kitchen episodes,
  and every synth2 and renderer scene whose table is not skin-coloured).
- table mode: a skin pixel is hand when it is not static or no longer looks like its background
  (colour or luma moved past the tolerances); of those, only components that reach the frame
  border (after a 7×7 bridging dilation) are hands — a hand comes into view with its arm, a
  patch of table uncovered where an object stood does not. Pixels outside the hand mask follow
  the light (their background moves ``skin_bg_rate`` of the way to the frame), so a patch left
  behind is absorbed.

Measured with this rule's prototype (hand pixels against synth2's drawn hand, working
resolution) on the development and seen scenes in table mode (first frame 35-97 % skin; at
``skin_table_frac`` 0.05, the first setting, TRANSFER_5's H.264 copy (17 %) was one too):
precision 0.03-0.09 -> 0.57-0.82 at recall 0.89-0.99 (MJPG and H.264). Consequences found there
now: TRANSFER_5, CREATE_12 (dev), DEFORM_5006, ASSEMBLE_5007 (seen); their false CONSUMEs and
DEFORM_7000's are gone.
Tried and not kept: the first frame's skin pixels alone as background (precision 0.12-0.46: the
table's pixels at the edge of the skin box flicker in and out of it, and were not background).
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["SkinBackground", "border_connected", "skin_hands"]


@dataclass(frozen=True, eq=False)
class SkinBackground:
    """A video's background for ``skin_hands`` (the next frame's input). ``frames`` seen so far;
    ``chroma`` (H×W×3 normalised rgb) and ``luma`` (H×W) of the background; ``static``: pixels
    that held still through the warm-up; ``skin``: static and skin-coloured through it;
    ``table``: None during the warm-up, then whether the video is in table mode."""
    frames: int
    chroma: np.ndarray | None = None
    luma: np.ndarray | None = None
    static: np.ndarray | None = None
    skin: np.ndarray | None = None
    table: bool | None = None


def _features(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sm = cv2.blur(image, (5, 5)).astype(np.float32)
    total = sm.sum(axis=2, keepdims=True) + 1.0
    return sm / total, total[:, :, 0] / 3.0


def _same(chroma, luma, bg: SkinBackground, cfg) -> np.ndarray:
    dc = np.abs(chroma - bg.chroma).sum(axis=2)
    ratio = luma / bg.luma
    return (dc < cfg.skin_chroma_tol) & (ratio < cfg.skin_luma_ratio) & (ratio > 1.0 / cfg.skin_luma_ratio)


def border_connected(mask: np.ndarray, bridge: int = 7) -> np.ndarray:
    """The pixels of ``mask`` in components that touch the image border once ``mask`` is dilated
    by a ``bridge``×``bridge`` square (so a finger cut off by a colour boundary still counts)."""
    m8 = mask.astype(np.uint8)
    grown = cv2.dilate(m8, np.ones((bridge, bridge), np.uint8)) if bridge > 1 else m8
    n, lab = cv2.connectedComponents(grown, connectivity=8)
    if n <= 1:
        return mask
    edge = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    return mask & np.isin(lab, edge[edge > 0])


def skin_hands(image: np.ndarray, skin: np.ndarray, background: SkinBackground | None,
               cfg) -> tuple[np.ndarray, SkinBackground]:
    """(hand mask, background for the next frame) of ``image`` whose plain skin mask is ``skin``
    (``attention.skin_mask``); ``background`` is the previous frame's (None on the first);
    ``cfg`` a ``TrackerConfig`` (its ``skin_*`` fields)."""
    bg = background or SkinBackground(0)
    n = bg.frames + 1
    if bg.table is False or not cfg.skin_table_frac:
        return skin, SkinBackground(n, table=False)
    chroma, luma = _features(image)
    if n == 1:
        if skin.mean() < cfg.skin_table_frac:
            # not enough skin for a skin-coloured table: this can only shrink in the warm-up
            return skin, SkinBackground(n, table=False)
        bg = SkinBackground(n, chroma, luma, np.ones(skin.shape, bool), skin.copy(),
                            None if cfg.skin_warmup > 1 else True)
        if bg.table is None:
            return np.zeros(skin.shape, bool), bg
    elif bg.table is None:
        static = bg.static & _same(chroma, luma, bg, cfg)
        static_skin = bg.skin & static
        table = None
        if n >= cfg.skin_warmup:
            table = static_skin.mean() >= cfg.skin_table_frac
            if not table:
                return skin, SkinBackground(n, table=False)
        bg = SkinBackground(n, bg.chroma, bg.luma, static, static_skin, table)
        if table is None:
            # still warming up: the first frame stands for the background
            return skin & ~(bg.static & bg.skin), bg
    same = bg.static & _same(chroma, luma, bg, cfg)
    hand = skin & ~same
    hand = cv2.morphologyEx(hand.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)).astype(bool)
    hand = border_connected(hand)
    # the background follows the light wherever no hand is (and absorbs a patch left behind)
    rate = np.where(hand, 0.0, cfg.skin_bg_rate).astype(np.float32)
    c = bg.chroma + rate[:, :, None] * (chroma - bg.chroma)
    y = bg.luma + rate * (luma - bg.luma)
    return hand, SkinBackground(n, c, y, bg.static, bg.skin, True)
