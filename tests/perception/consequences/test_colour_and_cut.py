"""The kernel-weighted colour model and the weighted graph cut (against networkx's min cut)."""
import cv2
import networkx as nx
import numpy as np
import pytest

from perception_plugins.tracking import (ColourModel, CutParams, batch_histograms, bhattacharyya, bin_image,
                                         ellipse_histogram, graph_cut, mask_histogram, n_bins,
                                         probabilistic_edges)
from reasoner.errors import PerceptionError


def _image():
    img = np.full((60, 80, 3), (110, 120, 130), np.uint8)
    cv2.circle(img, (40, 30), 14, (40, 160, 40), -1)
    return img


def test_histogram_bins_and_kernel():
    img = _image()
    b = bin_image(img)
    assert b.min() >= 0 and b.max() < n_bins(False) == 8 * 8 * 4
    assert n_bins(True) == 8 * 8 * 4 * 8
    p = ellipse_histogram(b, (40, 30), (10, 10), n_bins(False))
    assert p.sum() == pytest.approx(1.0) and p.max() > 0.95     # all green inside the disc
    q = ellipse_histogram(b, (40, 30), (30, 30), n_bins(False))
    assert bhattacharyya(p, p) == pytest.approx(1.0)
    assert 0.2 < bhattacharyya(p, q) < 0.95
    # the sampled pattern used for many ellipses approximates the exact kernel histogram
    approx = batch_histograms(b, np.array([[40, 30, 30, 30]]), n_bins(False))[0]
    assert bhattacharyya(approx, q) > 0.97


def test_depth_channel_and_model_update():
    img = _image()
    depth = np.where(np.hypot(*np.mgrid[0:60, 0:80] - np.array([30, 40])[:, None, None]) < 14, 1.0, 2.0)
    b = bin_image(img, depth.astype(np.float32))
    assert b.max() < n_bins(True)
    m = ColourModel.from_ellipse(b, (40, 30), (8, 8), depth=True)
    other = mask_histogram(b, depth > 1.5, n_bins(True))
    assert m.similarity(other) < 0.1
    half = m.updated(other, 0.5)
    assert half.hist.sum() == pytest.approx(1.0) and 0.5 < half.similarity(other) < 0.9
    with pytest.raises(PerceptionError):
        m.updated(other, 1.5)
    with pytest.raises(PerceptionError, match="depth is 8×8"):
        bin_image(img, np.zeros((8, 8)))


def test_cut_finds_the_disc():
    img = _image()
    edges = probabilistic_edges(img)
    rng = np.random.default_rng(0)
    pts = np.stack([40 + rng.normal(0, 4, 100), 30 + rng.normal(0, 4, 100)], 1)
    inside = graph_cut(edges, pts, np.ones(100), (40, 30), (0, 0, 80, 60))
    yy, xx = np.mgrid[0:60, 0:80]
    truth = np.hypot(xx - 40, yy - 30) <= 14
    iou = (inside & truth).sum() / (inside | truth).sum()
    assert iou > 0.9


def _energy_oracle(edges, pts, w, centre, params):
    """The SPEC's energy as a networkx flow network on the full pixel grid."""
    h, wd = edges.shape
    g = nx.DiGraph()
    R = lambda y, x: max(np.hypot(x + 0.5 - centre[0], y + 0.5 - centre[1]), 1.0)  # noqa: E731
    for y in range(h):
        for x in range(wd):
            for dy, dx in ((0, 1), (1, 0)):
                y2, x2 = y + dy, x + dx
                if y2 < h and x2 < wd:
                    ie = 0.5 * (edges[y, x] / R(y, x) + edges[y2, x2] / R(y2, x2))
                    v = params.lam * (np.exp(-params.eta * ie) + params.k)
                    g.add_edge((y, x), (y2, x2), capacity=v)
                    g.add_edge((y2, x2), (y, x), capacity=v)
            if y in (0, h - 1) or x in (0, wd - 1):
                g.add_edge((y, x), "t", capacity=params.border_weight)
    for (px, py), wi in zip(pts, w):
        node = (int(py), int(px))
        cap = g.edges[("s", node)]["capacity"] if g.has_edge("s", node) else 0.0
        g.add_edge("s", node, capacity=cap + wi)
    value, _ = nx.minimum_cut(g, "s", "t")
    return value


def test_cut_energy_equals_networkx_min_cut():
    rng = np.random.default_rng(1)
    img = np.full((14, 16, 3), 120, np.uint8)
    cv2.rectangle(img, (4, 3), (11, 10), (30, 30, 200), -1)
    img[6, 7:9] = 120                                   # a weak spot in the contour
    edges = probabilistic_edges(img, blur=0)
    pts = np.stack([rng.uniform(5, 10, 12), rng.uniform(4, 9, 12)], 1)
    w = rng.uniform(0.5, 2.0, 12)
    params = CutParams(max_nodes=10_000, fill_holes=False)
    inside = graph_cut(edges, pts, w, (8, 7), (0, 0, 16, 14), params)
    # energy of our labelling
    h, wd = edges.shape
    yy, xx = np.mgrid[0:h, 0:wd]
    R = np.maximum(np.hypot(xx + 0.5 - 8, yy + 0.5 - 7), 1.0)
    ie = edges / R
    e = 0.0
    for a, b, ia, ib in ((inside[:, :-1], inside[:, 1:], ie[:, :-1], ie[:, 1:]),
                         (inside[:-1, :], inside[1:, :], ie[:-1, :], ie[1:, :])):
        v = params.lam * (np.exp(-params.eta * 0.5 * (ia + ib)) + params.k)
        e += v[a != b].sum()
    for (px, py), wi in zip(pts, w):
        if not inside[int(py), int(px)]:
            e += wi
    border = np.zeros_like(inside)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    e += params.border_weight * (inside & border).sum()
    assert e == pytest.approx(_energy_oracle(edges, pts, w, (8, 7), params), rel=1e-6, abs=1e-9)
    assert inside[7, 8]                                 # the seeded square is inside
