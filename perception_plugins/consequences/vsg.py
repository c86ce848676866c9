"""The Visual Semantic Graph of SPEC §6: one networkx graph per frame and the correspondence
between consecutive graphs.

Nodes are the tracked segments (attributes ``location`` (centroid), ``area``, ``hist`` (HSV
histogram), ``shape`` (a shape-context descriptor of the contour), ``bbox``, ``mask``); an edge
joins two segments that share a border (contours within ``touch`` pixels) or where one contains
the other, with attribute ``distance`` (minimum contour distance) and ``contains``.
"""
from __future__ import annotations

import cv2
import networkx as nx
import numpy as np

from ..tracking import TrackFrame
from .shape import contour_points

__all__ = ["build_graph", "contour_distance", "correspondence"]


def _box(m: np.ndarray):
    x, y, w, h = cv2.boundingRect(m.astype(np.uint8))
    return (x, y, x + w - 1, y + h - 1) if w and h else None


def contour_distance(a: np.ndarray, b: np.ndarray, limit: float, boxes=None) -> float:
    """Minimum Euclidean distance between the pixels of masks ``a`` and ``b`` (0 when they touch
    or overlap), computed in the union of their boxes grown by ``limit``; beyond ``limit`` it is
    reported as ``inf``. ``boxes``: the masks' inclusive (x0, y0, x1, y1) boxes, if known."""
    ba, bb = boxes if boxes is not None else (_box(a), _box(b))
    if ba is None or bb is None:
        return float("inf")
    lim = int(np.ceil(limit))
    h, w = a.shape
    x0 = max(0, min(ba[0], bb[0]) - lim)
    y0 = max(0, min(ba[1], bb[1]) - lim)
    x1 = min(w, max(ba[2], bb[2]) + lim + 1)
    y1 = min(h, max(ba[3], bb[3]) + lim + 1)
    # boxes farther apart than the limit cannot be closer than it
    gap_x = max(ba[0] - bb[2], bb[0] - ba[2], 0)
    gap_y = max(ba[1] - bb[3], bb[1] - ba[3], 0)
    if np.hypot(gap_x, gap_y) > limit:
        return float("inf")
    crop_a = a[y0:y1, x0:x1]
    crop_b = b[y0:y1, x0:x1]
    if (crop_a & crop_b).any():
        return 0.0
    dist = cv2.distanceTransform((~crop_a).astype(np.uint8), cv2.DIST_L2, 3)
    return float(dist[crop_b].min())


def build_graph(frame: TrackFrame, touch: float = 3.0, horizon: float = 40.0) -> nx.Graph:
    """The VSG of one frame. ``horizon``: distances beyond it are not measured (no edge)."""
    g = nx.Graph(frame=frame.index)
    objs = [o for o in frame.objects if o.area > 0]
    for o in objs:
        g.add_node(o.id, location=o.centroid, area=o.area, hist=o.segment_hist if o.segment_hist is not None else o.hist,
                   bbox=o.bbox, mask=o.mask, parents=o.parents, born=o.born, missing=o.missing,
                   occluded=o.occluded, touching_hand=o.touching_hand, shape=None)
    for i, a in enumerate(objs):
        for b in objs[i + 1:]:
            d = contour_distance(a.mask, b.mask, horizon,
                                 ((a.bbox[0], a.bbox[1], a.bbox[2] - 1, a.bbox[3] - 1),
                                  (b.bbox[0], b.bbox[1], b.bbox[2] - 1, b.bbox[3] - 1)))
            if not np.isfinite(d):
                continue
            contains = _contains(a.bbox, b.bbox) or _contains(b.bbox, a.bbox)
            g.graph.setdefault("distances", {})[(a.id, b.id)] = d
            if d <= touch or contains:
                g.add_edge(a.id, b.id, distance=d, contains=contains)
    return g


def shape_of(g: nx.Graph, node: str, n: int = 32) -> np.ndarray | None:
    """The node's contour points (computed once, cached on the node)."""
    data = g.nodes[node]
    if data["shape"] is None:
        data["shape"] = contour_points(data["mask"], n)
    return data["shape"]


def _contains(outer, inner) -> bool:
    return outer[0] <= inner[0] and outer[1] <= inner[1] and outer[2] >= inner[2] and outer[3] >= inner[3]


def correspondence(ga: nx.Graph, gz: nx.Graph, events=()) -> dict[str, tuple[str, ...]]:
    """v → the vertices of ``gz`` it corresponds to: itself when tracked on, its children after a
    split, the merged segment after a merge; ``()`` when it has none (consumed)."""
    out: dict[str, tuple[str, ...]] = {}
    for v in ga.nodes:
        out[v] = (v,) if v in gz.nodes else ()
    for ev in events:
        if ev.kind in ("split", "merge"):
            for v in ev.objects:
                out[v] = tuple(r for r in ev.result if r in gz.nodes)
    return out
