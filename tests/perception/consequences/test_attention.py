"""Image torque: vectorised values equal the per-pixel definition; extrema at closed contours."""
import cv2
import numpy as np
import pytest
from skimage import data, measure, segmentation, filters
from scipy import ndimage as ndi

from perception_plugins.attention import (check_fixation, edge_tangents, fixations, manipulated,
                                          skin_mask, torque_map)
from reasoner.errors import PerceptionError


def _scene():
    img = np.full((120, 160), 60, np.uint8)
    cv2.circle(img, (40, 60), 15, 200, -1)             # bright disc
    cv2.rectangle(img, (100, 40), (130, 70), 10, -1)   # dark square
    return img


def test_box_sums_equal_the_definition():
    """τ_P = (1/2|P|) Σ_q ‖r_pq‖ sin θ_pq computed pixel by pixel on a small image."""
    img = _scene()[30:90, 10:80]
    e, tx, ty = edge_tangents(img)
    side = 21
    tm = torque_map(img, scales=(side,), edges=(e, tx, ty))
    ys, xs = np.nonzero(e)
    r = side // 2
    for py, px in [(30, 30), (20, 25), (40, 45), (5, 5)]:
        inside = (abs(xs - px) <= r) & (abs(ys - py) <= r)
        qx, qy = xs[inside], ys[inside]
        brute = ((qx - px) * ty[qy, qx] - (qy - py) * tx[qy, qx]).sum() / (2 * side * side)
        assert tm.value[py, px] == pytest.approx(brute, abs=1e-4)


def test_extrema_at_centres_with_sign_by_contrast():
    fx = fixations(_scene(), k=2)
    by_place = sorted(fx, key=lambda f: f.x)
    disc, square = by_place
    assert abs(disc.x - 40) <= 2 and abs(disc.y - 60) <= 2
    assert abs(square.x - 115) <= 3 and abs(square.y - 55) <= 3
    assert np.sign(disc.torque) != np.sign(square.torque)  # bright vs dark object
    assert abs(disc.torque) > 0.6 and abs(square.torque) > 0.6   # π/4 for a disc in its patch


def test_most_coins_attract_a_fixation():
    coins = data.coins()
    markers = np.zeros_like(coins)
    markers[coins < 30], markers[coins > 150] = 1, 2
    seg = ndi.binary_fill_holes(segmentation.watershed(filters.sobel(coins), markers) - 1)
    regions = [p for p in measure.regionprops(measure.label(seg)) if p.area > 100]
    fx = fixations(coins, k=40, min_torque=0.1)
    hit = sum(any((f.x - p.centroid[1]) ** 2 + (f.y - p.centroid[0]) ** 2 < (0.5 * np.sqrt(p.area / np.pi)) ** 2
                  for f in fx) for p in regions)
    assert len(regions) >= 20 and hit >= 0.75 * len(regions)


def test_hands_exclude_and_select_fixations():
    img = cv2.cvtColor(_scene(), cv2.COLOR_GRAY2BGR)
    hand = np.zeros(img.shape[:2], bool)
    hand[55:65, 56:75] = True                      # a hand touching the disc's patch
    fx = fixations(img, k=4)
    near = manipulated(fx, hand)
    assert near and abs(near[0].x - 40) <= 2
    assert all(not hand[f.y, f.x] for f in fixations(img, k=4, exclude=hand))


def test_skin_colour():
    img = np.zeros((20, 20, 3), np.uint8)
    img[:, :10] = (150, 170, 228)   # skin-like BGR
    img[:, 10:] = (50, 150, 60)     # green
    m = skin_mask(img, open_px=0)
    assert m[:, :10].all() and not m[:, 10:].any()


def test_bad_fixation_and_scales():
    with pytest.raises(PerceptionError, match="outside the 160×120 image"):
        check_fixation(170, 10, (160, 120))
    with pytest.raises(PerceptionError, match="≥ 3"):
        torque_map(_scene(), scales=(1,))
