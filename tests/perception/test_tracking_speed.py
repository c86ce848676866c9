"""The tracker's faster kernels (issue 23 item 5) compute the same numbers as the code they
replace: the flood-fill hole filling is scipy's binary_fill_holes, the in-place similarity is
bhattacharyya over batch_histograms, and the bincount seeds are np.add.at's sums."""
import numpy as np
from scipy import ndimage

from perception_plugins.tracking.colour import (
    batch_histograms,
    batch_similarity,
    bhattacharyya,
    n_bins,
)
from perception_plugins.tracking.graphcut import fill_holes, graph_cut


def test_fill_holes_is_binary_fill_holes():
    rng = np.random.default_rng(0)
    for _ in range(300):
        h, w = rng.integers(1, 40, 2)
        m = rng.random((h, w)) < rng.uniform(0.2, 0.8)
        assert np.array_equal(fill_holes(m), ndimage.binary_fill_holes(m))
    ring = np.zeros((9, 9), bool)
    ring[2:7, 2:7] = True
    ring[4, 4] = False
    assert fill_holes(ring)[4, 4] and not fill_holes(ring)[0, 0]


def test_batch_similarity_is_bhattacharyya_of_the_histograms():
    rng = np.random.default_rng(1)
    nb = n_bins(False)
    bins = rng.integers(0, nb, (60, 80)).astype(np.int32)
    ell = np.column_stack([rng.uniform(0, 80, 200), rng.uniform(0, 60, 200), rng.uniform(1.5, 20, 200),
                           rng.uniform(1.5, 20, 200)])
    q = rng.random(nb)
    q /= q.sum()
    want = bhattacharyya(batch_histograms(bins, ell, nb), q)
    assert np.array_equal(batch_similarity(bins, ell, q), want)      # the same numbers, not just close
    assert np.allclose(batch_histograms(bins, ell, nb).sum(axis=1), 1.0)



def test_graph_cut_segments_a_disc_on_a_coarse_grid():
    yy, xx = np.mgrid[0:120, 0:160]
    disc = (xx - 80) ** 2 + (yy - 60) ** 2 <= 30 ** 2
    edges = np.zeros(disc.shape, np.float32)
    edges[disc ^ ndimage.binary_erosion(disc)] = 1.0
    rng = np.random.default_rng(2)
    pts = np.column_stack([80 + rng.normal(0, 8, 300), 60 + rng.normal(0, 8, 300)])
    for window in ((0, 0, 160, 120), (30, 10, 130, 110)):     # step 2 or 3 cells, and step 1
        inside = graph_cut(edges, pts, np.ones(len(pts)), (80, 60), window)
        x0, y0, x1, y1 = window
        truth = disc[y0:y1, x0:x1]
        assert (inside & truth).sum() / (inside | truth).sum() > 0.85


def _reference_cut(edges, points, weights, centre, window, params):
    """graph_cut as it was before the speed-up (padded max-pool, mgrid, np.add.at, scipy fill)."""
    import maxflow

    from perception_plugins.tracking.graphcut import _DOWN, _RIGHT
    x0, y0, x1, y1 = window
    ww, wh = x1 - x0, y1 - y0
    step = max(1, int(np.ceil(np.sqrt(ww * wh / max(params.max_nodes, 16)))))
    gh, gw = -(-wh // step), -(-ww // step)
    pad = np.zeros((gh * step, gw * step), np.float32)
    pad[:wh, :ww] = edges[y0:y1, x0:x1]
    pb = pad.reshape(gh, step, gw, step).max(axis=(1, 3))
    gy, gx = np.mgrid[0:gh, 0:gw].astype(np.float32)
    px, py = x0 + (gx + 0.5) * step, y0 + (gy + 0.5) * step
    ie = pb / np.maximum(np.hypot(px - centre[0], py - centre[1]), 1.0)
    ie_r, ie_d = np.zeros_like(ie), np.zeros_like(ie)
    ie_r[:, :-1] = 0.5 * (ie[:, :-1] + ie[:, 1:])
    ie_d[:-1, :] = 0.5 * (ie[:-1, :] + ie[1:, :])
    v_r = (np.exp(-params.eta * ie_r) + params.k) * params.lam * step
    v_d = (np.exp(-params.eta * ie_d) + params.k) * params.lam * step
    src = np.zeros((gh, gw))
    pts = np.asarray(points, np.float32)
    ix, iy = ((pts[:, 0] - x0) // step).astype(np.int64), ((pts[:, 1] - y0) // step).astype(np.int64)
    ok = (ix >= 0) & (ix < gw) & (iy >= 0) & (iy < gh)
    np.add.at(src, (iy[ok], ix[ok]), np.asarray(weights, float)[ok])
    sink = np.zeros((gh, gw))
    sink[0, :] = sink[-1, :] = sink[:, 0] = sink[:, -1] = params.border_weight
    g = maxflow.Graph[float]()
    ids = g.add_grid_nodes((gh, gw))
    g.add_grid_edges(ids, weights=v_r, structure=_RIGHT, symmetric=True)
    g.add_grid_edges(ids, weights=v_d, structure=_DOWN, symmetric=True)
    g.add_grid_tedges(ids, src, sink)
    g.maxflow()
    inside = ~g.get_grid_segments(ids)
    if inside.any():
        inside = ndimage.binary_fill_holes(inside)
    return np.repeat(np.repeat(inside, step, axis=0), step, axis=1)[:wh, :ww]


def test_graph_cut_is_the_reference_cut():
    from perception_plugins.tracking.graphcut import CutParams
    rng = np.random.default_rng(3)
    for i in range(40):
        edges = (rng.random((90, 130)) < 0.08).astype(np.float32) * rng.random((90, 130)).astype(np.float32)
        x0, y0 = int(rng.integers(0, 40)), int(rng.integers(0, 30))
        window = (x0, y0, x0 + int(rng.integers(20, 90)), y0 + int(rng.integers(20, 60)))
        centre = (window[0] + window[2]) / 2, (window[1] + window[3]) / 2
        pts = np.column_stack([centre[0] + rng.normal(0, 6, 200), centre[1] + rng.normal(0, 6, 200)])
        w = rng.random(200) * (rng.random(200) < 0.7)
        params = CutParams(max_nodes=int(rng.choice([300, 1000, 6000])))
        assert np.array_equal(graph_cut(edges, pts, w, centre, window, params),
                              _reference_cut(edges, pts, w, centre, window, params)), i
