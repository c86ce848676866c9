"""The lab's hand localisation and hand patches computed on boxes and windows (issue 23, speed) give
what the whole-frame computation gave: the reference functions below are the code before that
change, verbatim; and a skin-coloured ring inside the frame (its centroid off it) no longer makes
``locate_hands`` fail (it did on the real blocks clip at native resolution)."""
import cv2
import numpy as np
import pytest

from perception_plugins.attention import skin_mask
from perception_plugins.hands.video_hands import (
    HandObservation,
    hand_patch,
    locate_hands,
)
from perception_plugins.synth import render_scene
from reasoner.observations import Hand

SKIN_BGR = (110, 150, 210)     # Cr ~ 169, Cb ~ 104, Y ~ 165: inside skin_mask's box


def _reference_locate(image, min_area=80, index=0):
    h, w = image.shape[:2]
    skin = skin_mask(image)
    n, lab, stats, cents = cv2.connectedComponentsWithStats(skin.astype(np.uint8), connectivity=8)
    found = {}
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_AREA] < min_area:
            continue
        comp, centroid = lab == i, cents[i]
        border = np.zeros_like(comp)
        border[0, :], border[-1, :], border[:, 0], border[:, -1] = comp[0, :], comp[-1, :], comp[:, 0], comp[:, -1]
        ys, xs = np.nonzero(comp)
        if border.any():
            by, bx = np.nonzero(border)
            ex, ey = bx.mean(), by.mean()
            far = np.argmax((xs - ex) ** 2 + (ys - ey) ** 2)
            px, py = float(xs[far]), float(ys[far])
            side_x = ex
        else:
            px, py = float(centroid[0]), float(centroid[1])
            side_x = px
        dist = cv2.distanceTransform(comp.astype(np.uint8), cv2.DIST_L2, 3)
        win = 0.08 * max(h, w)
        near = ((xs - px) ** 2 + (ys - py) ** 2) <= (3 * win) ** 2
        r = float(dist[ys[near], xs[near]].max()) if near.any() else 3.0
        sel = ((xs - px) ** 2 + (ys - py) ** 2) <= (2.5 * r) ** 2
        k = np.argmax(dist[ys[sel], xs[sel]])
        cx, cy = float(xs[sel][k]), float(ys[sel][k])
        half = 2.2 * r
        box = (max(0, int(cx - half)), max(0, int(cy - half)), min(w, int(cx + half) + 1), min(h, int(cy + half) + 1))
        hand = Hand.LEFT if side_x < w / 2 else Hand.RIGHT
        obs = HandObservation(hand, index, (cx, cy), box, r, "skin")
        if hand not in found or found[hand][0] < comp.sum():
            found[hand] = (int(comp.sum()), obs)
    return {hd: o for hd, (_, o) in found.items()}


def _reference_patch(image, obs, size=32, scale=1.0, skin_only=False):
    x0, y0, x1, y1 = obs.box
    cx, cy = obs.centre
    half = max(x1 - x0, y1 - y0) * scale / 2
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    pad = int(half) + 2
    xa, ya = round(cx - half) + pad, round(cy - half) + pad
    side = max(2, round(2 * half))
    crop = cv2.copyMakeBorder(grey, pad, pad, pad, pad, cv2.BORDER_REPLICATE)[ya:ya + side, xa:xa + side]
    if skin_only and image.ndim == 3:
        skin = cv2.dilate(skin_mask(image, open_px=0).astype(np.uint8), np.ones((3, 3), np.uint8))
        skin = cv2.copyMakeBorder(skin, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=0)[ya:ya + side, xa:xa + side]
        n, lab = cv2.connectedComponents(skin, connectivity=8)
        if n > 1:
            ys, xs = np.nonzero(lab)
            k = np.argmin((xs - skin.shape[1] / 2) ** 2 + (ys - skin.shape[0] / 2) ** 2)
            own = lab == lab[ys[k], xs[k]]
        else:
            own = skin.astype(bool)
        crop = np.where(own, crop, np.uint8(128))
    return cv2.resize(crop, (size, size), interpolation=cv2.INTER_AREA)


@pytest.fixture(scope="module")
def frames():
    return list(render_scene("kitchen", seed=7, frames=40).frames)


def test_locate_hands_as_the_whole_frame_computation(frames):
    seen = 0
    for t, image in enumerate(frames):
        got, want = locate_hands(image, index=t), _reference_locate(image, index=t)
        assert got == want
        seen += len(got)
    assert seen >= len(frames)        # the hands were found, so the comparison compared something


@pytest.mark.parametrize("scale,size,skin_only", [(1.0, 32, True), (1.15, 32, True), (0.85, 24, True),
                                                  (2.5, 48, False)])
def test_hand_patch_as_the_padded_frame_computation(frames, scale, size, skin_only):
    for t, image in enumerate(frames[::4]):
        for obs in locate_hands(image, index=t).values():
            got = hand_patch(image, obs, size, scale, skin_only=skin_only)
            assert got.dtype == np.uint8 and np.array_equal(got, _reference_patch(image, obs, size, scale, skin_only))


def test_hand_patch_at_the_frame_corners():
    """Windows reaching past every side of the frame: replicated edge pixels, the skin padded with 0."""
    rng = np.random.default_rng(3)
    image = rng.integers(0, 255, (60, 80, 3), dtype=np.uint8)
    image[:20, :25] = SKIN_BGR
    image[45:, 60:] = SKIN_BGR
    for centre in ((2.0, 3.0), (78.0, 58.0), (0.0, 59.0), (40.0, 30.0)):
        obs = HandObservation(Hand.LEFT, 0, centre, (int(centre[0]) - 12, int(centre[1]) - 12,
                                                     int(centre[0]) + 13, int(centre[1]) + 13), 6.0, "skin")
        for skin_only in (False, True):
            assert np.array_equal(hand_patch(image, obs, 32, 1.3, skin_only=skin_only),
                                  _reference_patch(image, obs, 32, 1.3, skin_only))


def test_ring_inside_the_frame_is_a_hand_not_an_error():
    """A skin-coloured ring (or C) inside the frame has its centroid off its pixels, farther than
    2.5 palm radii from all of them: the palm search had no pixel to choose from (ValueError, on
    sam2_03_blocks.mp4 at 1280×720); it now starts from the ring's pixel nearest the centroid."""
    image = np.full((200, 300, 3), 40, np.uint8)
    cv2.circle(image, (110, 100), 40, SKIN_BGR, thickness=6)
    with pytest.raises(ValueError):
        _reference_locate(image)          # the code before the fix
    found = locate_hands(image, index=5)
    assert list(found) == [Hand.LEFT]      # its centroid lies left of the middle
    obs = next(iter(found.values()))
    assert skin_mask(image)[int(obs.centre[1]), int(obs.centre[0])]     # the palm lies on the ring
    assert abs(np.hypot(obs.centre[0] - 110, obs.centre[1] - 100) - 40) <= 4
    assert obs.frame == 5 and obs.source == "skin" and obs.radius > 0
