"""Consequence detection over the VSG sequence (SPEC §6).

Two stages, so that thresholds can be swept without tracking again (the ROC):

* ``measure`` walks the tracker's frames, builds each frame's VSG and records, per frame, the
  topological changes (split → DIVIDE, merge → ASSEMBLE, new → CREATE, lost → CONSUME, from the
  correspondence) and the normalised measures: contour proximity of every pair (ASSEMBLE/DIVIDE
  by an edge appearing/vanishing), object speed (TRANSFER) and appearance change — the
  Hellinger distance √(1 − ρ) of the hue–saturation histograms (brightness summed out, so a
  lighting drift is no deformation) and the shape-context cost against the
  object ``deform_lag`` frames earlier, not compared while a hand hides part of it (DEFORM).
* ``decide`` thresholds and debounces them: a topological change is tested first, and frames
  spanned by one do not test TRANSFER or DEFORM (and end a run of them); a TRANSFER/DEFORM must hold ``min_frames``
  frames, ends after ``gap`` frames below the threshold, and a TRANSFER must also carry the
  object at least ``min_displacement`` of its size.

What the hand touches is read with care (``FrameMeasures.apart``: the segments seen with no hand
on them): a segment never seen apart from a hand is the hand's — an arm the skin model missed, a
sleeve, a patch of background or table beside the hand — so it is carried (TRANSFER), consumed,
deformed, created or attached/detached (an edge) by no one; a CREATE counts once its object is
seen let go of. A split or merge of a segment acquired late and tracked under ``settle_frames``
is the tracker's (a segment leaking over a textured ground merges in a cascade), not the
objects'.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Consequence

from ..tracking import TrackFrame, bhattacharyya, hue_saturation
from .shape import elongation, shape_distance
from .vsg import build_graph, correspondence, shape_of

__all__ = ["KINDS", "DetectorConfig", "FrameMeasures", "Measurer", "OnlineDecider", "border_load", "churn", "decide",
           "measure"]

KINDS = ("DIVIDE", "ASSEMBLE", "CREATE", "CONSUME", "TRANSFER", "DEFORM")


@dataclass(frozen=True)
class DetectorConfig:
    """Thresholds (on measures normalised to [0, 1]) and debouncing."""
    divide: float = 0.2            # balance of the two largest pieces, 2·a2/(a1 + a2)
    assemble: float = 0.9          # contour proximity 1 − d/D (D = proximity_range · diagonal)
    create: float = 0.35           # new object's score (how much its place changed: late acquisitions score ~0.1)
    consume: float = 0.3           # share of the object gone when lost
    transfer: float = 0.5          # speed / (speed_range · diagonal per frame), capped at 1
    deform: float = 0.35           # max(√(1 − ρ) colour, shape-context cost) against deform_lag earlier
    proximity_range: float = 0.1
    speed_range: float = 0.012
    deform_lag: int = 10
    deform_aspect: float = 1.25    # an object found again in place with its proportions (elongation) changed
    #                                this many times was pressed into another shape (a DEFORM)
    shape_weight: float = 1.0
    edge_frames: int = 4           # an edge must appear/vanish for this long
    edge_hysteresis: float = 0.15  # ... and once it does, a proximity this far under ``assemble`` keeps it
    settle_frames: int = 20        # edges (and a late-acquired segment's appearance) count after this many frames
    min_frames: int = 3
    deform_frames: int = 4
    gap: int = 3
    min_displacement: float = 0.6  # × √area
    touch_px: float = 3.0
    max_occlusion: float = 0.15    # appearance is not compared while a hand hides more of the object
    reid_frames: int = 90          # an object lost and one of its colour found within this many frames: the same
    reid_similarity: float = 0.7   # ρ of their hue–saturation histograms to be taken for the same object

    def scaled(self, factor: float, kinds=KINDS) -> DetectorConfig:
        """All thresholds of ``kinds`` multiplied by ``factor`` (a threshold above 1 passes nothing,
        as every measure is at most 1): the ROC sweep."""
        return replace(self, **{k.lower(): float(max(0.0, getattr(self, k.lower()) * factor))
                                for k in kinds})


@dataclass(frozen=True, eq=False)
class FrameMeasures:
    """What one frame pair contributes: topological changes and per-object / per-pair measures."""
    index: int
    topological: tuple = ()          # (kind, objects, start, score)
    proximity: dict = field(default_factory=dict)      # (a, b) -> 1 − d/D
    related: frozenset = frozenset()                   # pairs of one lineage (siblings, parent/child)
    speed: dict = field(default_factory=dict)          # id -> normalised speed
    appearance: dict = field(default_factory=dict)     # id -> normalised appearance change
    location: dict = field(default_factory=dict)       # id -> (x, y)
    size: dict = field(default_factory=dict)           # id -> √area
    objects: int = 0
    descriptors: dict = field(default_factory=dict)    # id -> (hue–sat hist, (x, y), √area, contour) at CREATE/CONSUME
    handled: frozenset = frozenset()                   # ids lost here while (or just after) a hand touched them
    apart: frozenset | None = None                     # ids seen here, no hand touching them (None: not recorded)
    border: frozenset = frozenset()                    # ids whose segment touches the frame's border here
    released: dict = field(default_factory=dict)       # id -> descriptor of its first whole view with no hand on it


class Measurer:
    """``measure`` one frame at a time: ``add(track_frame)`` returns that frame's
    ``FrameMeasures`` (state: the previous graph and short per-object histories only)."""

    def __init__(self, size: tuple[int, int], config: DetectorConfig = DetectorConfig()):
        self.config, self.size = config, tuple(size)
        diag = float(np.hypot(*size))
        self.d_range = config.proximity_range * diag
        self.v_ref = config.speed_range * diag
        self.prev = None
        self.speeds: dict[str, deque] = {}
        self.history: dict[str, deque] = {}
        self.lineage: dict[str, tuple[str, ...]] = {}
        self.last_seen: dict[str, tuple] = {}
        self.sizes: dict[str, deque] = {}
        self.touched: dict[str, int] = {}      # id -> last frame a hand touched it
        self.released: set[str] = set()        # ids whose first whole view apart from a hand was recorded

    def add(self, tf: TrackFrame) -> FrameMeasures:
        config, lineage, prev = self.config, self.lineage, self.prev
        d_range, v_ref = self.d_range, self.v_ref
        g = build_graph(tf, touch=config.touch_px, horizon=d_range)
        topo = []
        for ev in tf.events:
            if ev.kind == "split":
                topo.append(("DIVIDE", ev.objects + ev.result, ev.start, ev.score))
            elif ev.kind == "merge":
                topo.append(("ASSEMBLE", ev.objects + ev.result, ev.start, ev.score))
            elif ev.kind == "new":
                topo.append(("CREATE", ev.result, ev.start, ev.score))
            elif ev.kind == "lost":
                topo.append(("CONSUME", ev.objects, ev.start, ev.score))
        for o in tf.objects:
            lineage.setdefault(o.id, o.parents)
        desc, handled = {}, set()
        for o in tf.objects:
            if o.touching_hand:
                self.touched[o.id] = tf.index
        for ev in tf.events:
            if ev.kind == "lost":
                desc.update({v: self.last_seen[v] for v in ev.objects if v in self.last_seen})
                handled.update(v for v in ev.objects if tf.index - self.touched.get(v, -10 ** 9) <= 2 * config.edge_frames)
            elif ev.kind == "new":
                for v in ev.result:
                    if v not in g.nodes:
                        continue
                    desc[v] = self._descriptor(g, v)
                    for u in g.nodes:   # the tracked objects: one it may have come off (a hand carried it away)
                        if u != v and not g.nodes[u]["missing"]:
                            desc.setdefault(u, self._descriptor(g, u))
        prox = {}
        related = set()
        for (a, b), d in g.graph.get("distances", {}).items():
            prox[(a, b)] = float(max(0.0, 1.0 - d / max(d_range, 1e-9)))
            if set(lineage.get(a, ())) & set(lineage.get(b, ())) or a in lineage.get(b, ()) or b in lineage.get(a, ()):
                related.add((a, b))
        speed, appearance, loc, sz = {}, {}, {}, {}
        corr = correspondence(prev, g, tf.events) if prev is not None else {}
        for v in g.nodes:
            data = g.nodes[v]
            loc[v] = data["location"]
            sz[v] = float(np.sqrt(max(data["area"], 1.0)))
            if data["missing"]:
                continue
            hist_, loc_, size_, shape_ = self._descriptor(g, v)
            sizes = self.sizes.setdefault(v, deque(maxlen=2 * config.deform_lag))
            sizes.append(size_)
            if data["occluded"] > config.max_occlusion and v in self.last_seen:
                # its colours and shape as last seen whole: what a hand leaves of it mixes the
                # hand's edge and shadow into its histogram (the re-identification compares it)
                hist_, shape_ = self.last_seen[v][0], self.last_seen[v][3]
            self.last_seen[v] = (hist_, loc_, max(sizes), shape_)   # its size before a hand hid part of it
            hq = self.history.setdefault(v, deque(maxlen=config.deform_lag + 1))
            hq.append((hue_saturation(data["hist"]), shape_of(g, v), data["occluded"], data["area"]))
            if prev is not None and v in prev.nodes and corr.get(v) == (v,) and not prev.nodes[v]["missing"]:
                (x0, y0), (x1, y1) = prev.nodes[v]["location"], data["location"]
                q = self.speeds.setdefault(v, deque(maxlen=3))
                q.append(float(np.hypot(x1 - x0, y1 - y0)))
                speed[v] = float(min(1.0, np.mean(q) / max(v_ref, 1e-9)))
            if (len(hq) > config.deform_lag and max(data["occluded"], hq[0][2]) <= config.max_occlusion
                    and 1 / 1.6 <= data["area"] / max(hq[0][3], 1.0) <= 1.6):
                # (an object that grew or shrank by more is being revealed or hidden: a hand that
                # let it go or covers it, not a deformation)
                h0, s0, _, _ = hq[0]
                colour = float(np.sqrt(max(0.0, 1.0 - float(bhattacharyya(hq[-1][0], h0)))))
                shape = config.shape_weight * shape_distance(shape_of(g, v), s0) if config.shape_weight else 0.0
                appearance[v] = float(np.clip(max(colour, shape), 0.0, 1.0))
        alive = {o.id for o in tf.objects}
        for v in [k for k in self.history if k not in alive]:   # forget objects no longer tracked
            self.history.pop(v, None)
            self.speeds.pop(v, None)
        for v in [k for k in self.last_seen if k not in alive]:
            self.last_seen.pop(v)
            self.sizes.pop(v, None)
            self.touched.pop(v, None)
        self.released &= alive
        self.prev = g
        # (a split's piece or a merge is born with no hand test: it is not seen apart in the frame
        # it is born in; segments in view at the first frame count, acquired away from hands)
        apart = frozenset(o.id for o in tf.objects if not o.touching_hand and not o.missing and o.area > 0
                          and (o.born < tf.index or prev is None))
        # an object's first whole view with no hand on it: where and as what a hand set it down (a
        # segment found again under the hand that holds it is a partial view, off its centre)
        released = {}
        for v in sorted(apart - self.released):
            if v in g.nodes and not g.nodes[v]["missing"] and g.nodes[v]["occluded"] <= config.max_occlusion:
                released[v] = self._descriptor(g, v)
                self.released.add(v)
        w, h = self.size
        mx, my = max(2.0, 0.01 * w), max(2.0, 0.01 * h)
        border = frozenset(o.id for o in tf.objects if o.area > 0 and not o.missing and (
            o.bbox[0] <= mx or o.bbox[1] <= my or o.bbox[2] >= w - mx or o.bbox[3] >= h - my))
        return FrameMeasures(tf.index, tuple(topo), prox, frozenset(related), speed, appearance, loc, sz,
                             g.number_of_nodes(), desc, frozenset(handled), apart, border, released)

    @staticmethod
    def _descriptor(g, v) -> tuple:
        data = g.nodes[v]
        return (hue_saturation(data["hist"]), tuple(data["location"]), float(np.sqrt(max(data["area"], 1.0))),
                shape_of(g, v))


def measure(frames: Iterable[TrackFrame], size: tuple[int, int], config: DetectorConfig = DetectorConfig()) -> list[FrameMeasures]:
    """Per-frame measures of a tracked video (see the module docstring)."""
    m = Measurer(size, config)
    return [m.add(tf) for tf in frames]


def _runs(series: dict[int, float], threshold: float, min_frames: int, gap: int):
    """Runs of frames with value ≥ threshold lasting ≥ min_frames, bridged over gaps < ``gap``;
    yields (start, end, peak). Frames absent from ``series`` neither extend nor break a run; a
    ``None`` value (a topological change) ends it."""
    start = end = None
    peak = 0.0
    above = 0
    below = 0
    for t in sorted(series):
        v = series[t]
        if v is None:
            if start is not None and above >= min_frames:
                yield start, end, peak
            start = None
            continue
        if v >= threshold:
            if start is None:
                start, above, peak = t, 0, 0.0
            end = t
            above += 1
            below = 0
            peak = max(peak, v)
        elif start is not None:
            below += 1
            if below >= gap:
                if above >= min_frames:
                    yield start, end, peak
                start = None
    if start is not None and above >= min_frames:
        yield start, end, peak


def _reconciled(measures: list[FrameMeasures], config: DetectorConfig, final: bool,
                identity: dict | None = None) -> list[tuple]:
    """The tracker's topological changes, (kind, objects, start, end, score), read with object
    permanence: an object lost (under a hand, say) and an object of its colour found within
    ``reid_frames`` are one object — a TRANSFER when it moved by ``min_displacement`` of its
    size (and an ASSEMBLE when it came back touching an object it did not touch before), a
    DIVIDE when two such objects come back smaller, both in view at once; a new object of the colour of a tracked
    neighbour that shrank meanwhile came off it (DIVIDE); a lost object whose area a tracked
    neighbour took in for good was put to it (ASSEMBLE). A loss is a CONSUME only when nothing
    took it up within ``reid_frames`` (while the video lasts: not yet, unless ``final``).
    ``identity`` (when given) receives, per new id taken for an object already tracked (re-found,
    or the same object changed), the id it was known by before."""
    events, lost, new = [], [], []
    last = measures[-1].index if measures else 0
    seen: dict[str, list[int]] = {}      # id -> [first, last] frame it is in view
    for fm in measures:
        for v in fm.location:
            seen.setdefault(v, [fm.index, fm.index])[1] = fm.index
    for fm in measures:
        for kind, objects, start, score in fm.topological:
            e = [kind, tuple(objects), min(start, fm.index), fm.index, float(score), fm]
            if kind == "CONSUME" and objects and objects[0] in fm.descriptors:
                lost.append(e)
            elif kind == "CREATE" and objects and objects[0] in fm.descriptors:
                new.append(e)
            else:
                events.append(e)
    used: set[int] = set()
    alias: dict[str, str] = {}      # a new id -> the object it is (a DEFORM the tracker took for a new object)
    deforms: dict[str, list] = {}
    refound: dict[str, tuple] = {}   # a new id -> (the lost id it is, the loss, the new event)
    for c in lost:
        oid = c[1][0]
        hist, loc, size, shape = c[5].descriptors[oid]
        if oid in alias and deforms.get(alias[oid]) is not None:
            j = _in_place(c, new, used, config, other_colours=False)
            if j is not None:     # the changing object lost again and found in place: the DEFORM goes on
                used.add(j)
                alias[new[j][1][0]] = alias[oid]
                deforms[alias[oid]][3] = new[j][3]
                continue
        cands = []
        for j, n in enumerate(new):
            if j in used or not (c[3] < n[3] <= c[3] + config.reid_frames):
                continue
            h2, l2, s2, _ = n[5].descriptors[n[1][0]]
            rho = float(bhattacharyya(hist, h2))
            if rho >= config.reid_similarity:
                cands.append((rho, j, l2, s2))
        pieces = sorted(cands, reverse=True)[:2]
        if (len(pieces) == 2 and pieces[0][3] ** 2 + pieces[1][3] ** 2 <= 1.6 * size ** 2
                and _together(new[pieces[0][1]][1][0], new[pieces[1][1]][1][0], seen)):
            (_, j1, _, _), (_, j2, _, _) = pieces
            used.update((j1, j2))
            ids = (oid, new[j1][1][0], new[j2][1][0])
            events.append(["DIVIDE", ids, c[2], max(new[j1][3], new[j2][3]), 1.0, None])
            continue
        if cands:
            rho, j, l2, s2 = max(cands)
            used.add(j)
            n = new[j]
            # compared as it lies once let go of (found again under the hand, it is a part of itself)
            h2, l2, s2, shape2 = _let_go(n, measures, config)
            moved = float(np.hypot(l2[0] - loc[0], l2[1] - loc[1]))
            if moved >= config.min_displacement * size:
                events.append(["TRANSFER", (oid,), c[2], n[3], float(min(1.0, rho * moved / (2 * size))), None])
            change = max(float(np.sqrt(max(0.0, 1.0 - float(bhattacharyya(hist, h2))))),
                         config.shape_weight * shape_distance(shape, shape2))
            # a press changes the proportions (synth2's squashed objects came back 1.36-2.3 times as
            # elongated or as round as lost, their shape-context cost a little under ``deform`` on
            # some: 0.34); on the scale of the other measures: ``deform`` at ``deform_aspect``
            e1, e2 = elongation(shape), elongation(shape2)
            if config.deform_aspect > 1:
                change = max(change, config.deform * float(np.log(max(e1, e2) / min(e1, e2)))
                             / float(np.log(config.deform_aspect)))
            if (moved < config.min_displacement * size and change >= config.deform
                    and oid in c[5].handled and s2 >= 0.75 * size):
                # it came back in place, whole, looking different: deformed while a hand hid it (a
                # moved one is a TRANSFER: its first view after the hand is often partial)
                events.append(["DEFORM", (oid,), c[2], n[3], float(min(1.0, change)), None])
            refound[n[1][0]] = (oid, c, n)
            continue
        j = _in_place(c, new, used, config)
        if j is not None:
            # something of its place and size but of other colours took its place at once: the
            # object changed its appearance (a DEFORM), the tracker took it for a new one; a chain
            # of such changes (new, lost again, new...) is one DEFORM
            used.add(j)
            n = new[j]
            root = alias.get(oid, oid)
            alias[n[1][0]] = root
            change = float(np.sqrt(max(0.0, 1.0 - bhattacharyya(hist, n[5].descriptors[n[1][0]][0]))))
            e = deforms.get(root)
            if e is not None:
                e[3], e[4] = n[3], max(e[4], change)
            else:
                deforms[root] = e = ["DEFORM", (root,), c[2], n[3], min(1.0, change), None]
                events.append(e)
            continue
        if final or c[3] + config.reid_frames <= last:
            took = _taken_in(c, measures, config)
            if took is not None:
                events.append(["ASSEMBLE", (oid, took[0]), c[2], took[1], 1.0, None])
            else:
                events.append(c)
    # a re-found object that, within 3·edge_frames of its return, lies at an object (itself
    # perhaps re-found) it was not at when it was lost, was put to it: an ASSEMBLE. A hand put
    # it down there, so "at" is the edge's hysteresis band (proximity ≥ assemble − edge_hysteresis)
    near = config.assemble - config.edge_hysteresis
    paired = set()
    for nid, (oid, c, n) in refound.items():
        for fm in measures:
            if not n[3] <= fm.index <= n[3] + 3 * config.edge_frames:
                continue
            for (a, b), p in fm.proximity.items():
                if nid not in (a, b) or p < near:
                    continue
                other = b if a == nid else a
                other = refound[other][0] if other in refound else other
                key = frozenset((oid, other))
                if key in paired or other == oid:
                    continue
                if c[5].proximity.get((oid, other), c[5].proximity.get((other, oid), 0.0)) < near:
                    paired.add(key)
                    score = config.assemble + (p - near) * (1.0 - config.assemble) / max(1.0 - near, 1e-9)
                    events.append(["ASSEMBLE", (oid, other), c[2], fm.index,
                                   float(min(1.0, score)), None])
    for j, n in enumerate(new):
        if j in used:
            continue
        piece = _came_off(n, measures, config)
        if piece is not None:
            u, start = piece
            events.append(["DIVIDE", (u, n[1][0]), start, n[3], 1.0, None])
        else:
            events.append(n)
    if identity is not None:
        identity.update(alias)
        identity.update({nid: oid for nid, (oid, _, _) in refound.items()})
    return [tuple(e[:5]) for e in events]


def _let_go(n, measures: list[FrameMeasures], config: DetectorConfig) -> tuple:
    """The descriptor of the object of the new-object event ``n`` at its first whole view with no
    hand on it (``FrameMeasures.released``) within ``reid_frames`` of the event, else the event's own."""
    nid = n[1][0]
    for fm in measures:
        if n[3] <= fm.index <= n[3] + config.reid_frames and nid in fm.released:
            return fm.released[nid]
    return n[5].descriptors[nid]


def _together(a: str, b: str, seen: dict) -> bool:
    """Whether ``a`` and ``b`` were in view at the same time (the pieces of a division are: one
    found after the other was lost again is the same object found twice)."""
    return a in seen and b in seen and max(seen[a][0], seen[b][0]) <= min(seen[a][1], seen[b][1])


def _in_place(c, new, used, config: DetectorConfig, other_colours: bool = True):
    """The index in ``new`` of the first object found at most 2·``deform_lag`` frames after the loss
    ``c``, in its place (centroids within half its size) and of about its size (areas within a
    factor 1.6), and (``other_colours``) of other colours (ρ under ``reid_similarity``) changed
    by at least ``deform``; None."""
    oid = c[1][0]
    hist, loc, size, _ = c[5].descriptors[oid]
    for j, n in enumerate(new):
        if j in used or not c[3] <= n[3] <= c[3] + 2 * config.deform_lag:
            continue
        h2, l2, s2, _ = n[5].descriptors[n[1][0]]
        rho = float(bhattacharyya(hist, h2))
        if (np.hypot(l2[0] - loc[0], l2[1] - loc[1]) <= 0.5 * size and 1 / 1.6 <= (s2 / size) ** 2 <= 1.6
                and (not other_colours or (rho < config.reid_similarity
                                           and np.sqrt(max(0.0, 1.0 - rho)) >= config.deform))):
            return j
    return None


def _taken_in(c, measures: list[FrameMeasures], config: DetectorConfig):
    """(u, frame) when the object lost in ``c`` was set down against a tracked object ``u`` and
    the tracker took the two for one segment: within ``reid_frames`` after the loss ``u`` grew,
    for good, by about the lost object's area (``frame``: when it did), else None. (The
    inverse of ``_came_off``: a hand carried the object away under it and put it to ``u``.)"""
    oid = c[1][0]
    lost_area = c[5].descriptors[oid][2] ** 2
    k = 2 * config.min_frames
    best = None
    for u in c[5].location:
        if u == oid:
            continue
        before = [fm.size[u] for fm in measures if u in fm.size and fm.size[u] > 1.5
                  and c[2] - 2 * config.deform_lag <= fm.index <= c[3]]
        after = [(fm.index, fm.size[u]) for fm in measures if u in fm.size and fm.size[u] > 1.5
                 and c[3] < fm.index <= c[3] + config.reid_frames]
        if len(before) < config.min_frames or len(after) < 2 * k:
            continue
        base = float(np.median(before)) ** 2
        t = next((i for i, (_, v) in enumerate(after) if v ** 2 - base >= 0.5 * lost_area), None)
        if t is None or len(after) - t < k:
            continue
        grown = float(np.median([v for _, v in after[t:]])) ** 2 - base
        tail = float(np.median([v for _, v in after[-k:]])) ** 2 - base
        if 0.5 * lost_area <= grown <= 1.6 * lost_area and tail >= 0.5 * lost_area and (
                best is None or after[t][0] < best[1]):
            best = (u, after[t][0])
    return best


def _came_off(n, measures: list[FrameMeasures], config: DetectorConfig):
    """(u, start) when the new object of ``n`` is a piece of a tracked object ``u`` of its colour
    that lost about the piece's area for good within ``reid_frames`` before (a hand broke it and
    carried the piece away; ``start``: when ``u`` began to shrink), else None."""
    nid = n[1][0]
    h2, _, s2, _ = n[5].descriptors[nid]
    best = None
    for u, (hu, _, su, _) in n[5].descriptors.items():
        if u == nid or float(bhattacharyya(h2, hu)) < config.reid_similarity:
            continue
        series = [(fm.index, fm.size[u]) for fm in measures
                  if u in fm.size and n[2] - config.reid_frames <= fm.index <= n[3]]
        if len(series) < 4 * config.min_frames:
            continue
        tail = np.median([v for _, v in series[-config.min_frames * 2:]])
        head = series[:-config.min_frames * 2]
        peak = max(v for _, v in head) if head else 0.0
        lost_area = peak ** 2 - tail ** 2
        if tail ** 2 >= 0.75 * peak ** 2 or not 0.25 * lost_area <= s2 ** 2 <= 2.0 * lost_area:
            continue     # it did not shrink for good, or not by about the piece's area
        start = next(t for t, v in reversed(head) if v >= 0.92 * peak) + 1
        if best is None or start > best[1]:
            best = (u, start)
    return best


def decide(measures: list[FrameMeasures], config: DetectorConfig = DetectorConfig(), final: bool = True) -> list[Consequence]:
    """Thresholded, debounced consequences, sorted by start frame (``final``: the video ends
    with ``measures``; otherwise a loss still within ``reid_frames`` of the end is not yet a CONSUME)."""
    found: list[Consequence] = []
    topo_frames: set[int] = set()
    thr = {"DIVIDE": config.divide, "ASSEMBLE": config.assemble, "CREATE": config.create, "CONSUME": config.consume,
           "TRANSFER": config.transfer, "DEFORM": config.deform}
    created = {v for fm in measures for kind, objects, _, score in fm.topological
               if kind == "CREATE" and score >= config.create for v in objects}
    apart = {}          # id -> the first frame it was seen with no hand on it (when recorded)
    for fm in measures:
        for v in (fm.apart if fm.apart is not None else ()):
            apart.setdefault(v, fm.index)
    if not any(fm.apart is not None for fm in measures):
        apart = None    # measures that do not record it: the test is off
    else:               # (what was never let go of was not created either: see CREATE below)
        created = {v for v in created if v in apart}
    first_seen: dict[str, int] = {}
    for fm in measures:
        for v in fm.location:
            first_seen.setdefault(v, fm.index)
    first_frame = measures[0].index if measures else 0

    def unsettled(v: str, t: int) -> bool:
        """A segment acquired after the first frame, tracked under ``settle_frames`` at ``t``."""
        return first_seen.get(v, first_frame) > first_frame and t - first_seen[v] < config.settle_frames

    identity: dict[str, str] = {}
    reconciled = _reconciled(measures, config, final, identity)
    scenery = _scenery(measures, config, identity)
    for kind, objects, start, end, score in reconciled:
        if scenery & set(objects):
            continue    # (see _scenery)
        if apart is not None and kind == "CONSUME" and objects[0] not in created and apart.get(objects[0], end + 1) > start:
            continue    # it was never seen apart from a hand: (part of) the hand, not an object it took
        if apart is not None and kind == "CREATE" and objects[0] not in apart:
            continue    # not (yet) seen apart from a hand: a hand sets down what it brings and lets go
            #             of it; a segment that comes and goes with the hand is (part of) the hand
        if kind in ("DIVIDE", "ASSEMBLE") and len(objects) >= 3 and any(
                unsettled(v, start) for v in objects[:1 if kind == "DIVIDE" else 2]):
            continue    # a split or merge of a segment still growing to its outline (a cascade of
            #             merges as a segment leaks over a textured ground): not the objects' doing
        if score >= thr[kind]:
            found.append(Consequence(kind=kind, objects=objects, start=start, end=end,
                                     score=float(np.clip(score, 0, 1))))
            if kind not in ("TRANSFER", "DEFORM"):
                topo_frames.update(range(start, end + 1))
    # edges appearing (ASSEMBLE) or vanishing (DIVIDE) between two tracked objects
    pairs = sorted({p for fm in measures for p in fm.proximity} |
                   {p for fm in measures for p in _present_pairs(fm)})
    for pair in pairs:
        if scenery & set(pair):
            continue
        state, since, count, peak = None, None, 0, 0.0
        for fm in measures:
            a, b = pair
            if fm.index - max(first_seen[a], first_seen[b]) < config.settle_frames:
                continue        # a new segment settles (grows to its object's outline) before its edges count
            if pair in fm.related:
                state, since, count = None, None, 0
                continue
            if a not in fm.location or b not in fm.location:
                continue        # one is not seen now (under a hand): the edge keeps its state
            m = fm.proximity.get(pair, 0.0)
            # hysteresis: a proximity within ``edge_hysteresis`` under the threshold keeps the
            # state it is going to (segment borders flicker by a pixel or two)
            adj = m >= config.assemble or (m >= config.assemble - config.edge_hysteresis
                                           and bool(state if since is None else not state))
            if state is None:
                state = adj
            elif adj == state:
                since, count = None, 0
            else:
                if since is None:
                    since, count, peak = fm.index, 0, 0.0
                count += 1
                peak = max(peak, m if adj else 1.0 - m)
                if count >= config.edge_frames:
                    if not (apart is not None and any(v not in created and apart.get(v, fm.index + 1) > fm.index
                                                      for v in pair)):
                        # (an edge of a segment never yet seen apart from a hand is the hand's: a
                        # patch of sleeve or background beside it, not an object attached or detached)
                        found.append(Consequence(kind="ASSEMBLE" if adj else "DIVIDE", objects=pair, start=since,
                                                 end=fm.index, score=float(np.clip(peak, 0, 1))))
                        topo_frames.update(range(since, fm.index + 1))
                    state, since, count = adj, None, 0
    found = _drop_echoes(found, config)
    ids = sorted({v for fm in measures for v in fm.location} - scenery, key=_id_key)
    for v in ids:
        loc = {fm.index: fm.location[v] for fm in measures if v in fm.location}
        size = {fm.index: fm.size[v] for fm in measures if v in fm.size}
        jumps = _size_jumps(size, config)
        sp = {fm.index: (None if fm.index in topo_frames else fm.speed[v]) for fm in measures
              if v in fm.speed and fm.index not in jumps}
        for start, end, peak in _runs(sp, config.transfer, config.min_frames, config.gap):
            a, b = loc.get(max(start - 1, min(loc)), loc[start]), loc[end]
            if apart is not None and v not in created and apart.get(v, end + 1) > start:
                # a segment that moves with a hand and was never apart from one is (part of) the
                # hand or its shadow, not an object carried — unless it was created (brought in
                # by the hand: its place changed, ``create``)
                continue
            if np.hypot(b[0] - a[0], b[1] - a[1]) >= config.min_displacement * size.get(start, 1.0):
                found.append(Consequence(kind="TRANSFER", objects=(v,), start=start, end=end, score=float(peak)))
                found += _set_down_at(measures, v, start, end, config, scenery, apart, created)
        # a segment acquired after the first frame (under a hand, out of a shadow) grows into
        # its outline: its appearance counts after settle_frames (those of the first frame
        # were acquired in a full view)
        settled = first_seen[v] if first_seen[v] > first_frame else -config.settle_frames
        ap = {fm.index: (None if fm.index in topo_frames else fm.appearance[v]) for fm in measures
              if v in fm.appearance and fm.index - settled >= config.settle_frames}
        for start, end, peak in _runs(ap, config.deform, config.deform_frames, config.gap):
            if apart is not None and v not in created and apart.get(v, end + 1) > start:
                continue    # (the hand's segment, or one that has always been under it: see TRANSFER)
            if (end - start <= config.deform_lag and peak < STEP_CHANGE
                    and _untouched(measures, v, start - config.deform_lag, end)):
                # a weak change no hand made that came in one step (the measure, against
                # deform_lag frames before, stays up for deform_lag frames after a step): the light
                # or the codec changed, not the object (a strong one is the object's colour)
                continue
            found.append(Consequence(kind="DEFORM", objects=(v,), start=max(0, start - config.deform_lag // 2),
                                     end=end, score=float(peak)))
    found = _merge_repeats(found, config, _canonical(identity))
    found.sort(key=lambda c: (c.start, c.kind.value, c.objects))
    return found


SCENERY_AREA = 2.0   # × the area of the largest segment in view at the first frame


def _scenery(measures: list[FrameMeasures], config: DetectorConfig, identity: dict[str, str]) -> set[str]:
    """Segments that are the scene's surface, not objects: found after the first frame, neither
    created (their place did not change: the tracker's ``new`` score under ``create``) nor an
    object found again (``identity``), and that kept an area (``_held_area``) larger than
    ``SCENERY_AREA`` times the largest segment in view at the first frame — a patch of the table the tracker took up late (synth2 dev: 3,000
    to 17,000 pixels of table beside objects under 1,100, read as carried, consumed and attached).
    They take part in no consequence. (An object the first look missed is no larger than those it
    found; a piece of one is smaller than it.)"""
    if not measures:
        return set()
    first = measures[0]
    base = max((first.size[v] ** 2 for v in first.location if v in first.size), default=0.0)
    if base <= 0:
        return set()
    appeared = {v for fm in measures for kind, objects, _, score in fm.topological
                if kind == "CREATE" and score >= config.create for v in objects}
    areas: dict[str, list[float]] = {}
    for fm in measures[1:]:
        for v, sz in fm.size.items():
            if v not in first.location and v in fm.location:
                areas.setdefault(v, []).append(sz * sz)
    return {v for v, a in areas.items()
            if _held_area(a) > SCENERY_AREA * base and v not in appeared and v not in identity}


def _held_area(areas: list[float], k: int = 5) -> float:
    """The largest area a segment kept for ``k`` frames in a row (the largest median of ``k``
    consecutive frames; of all when fewer), not its largest: its area jumps for a frame or two
    where a hand's edge or a shadow joins it (synth2 H.264 ASSEMBLE_9000: B, found at frame 6, is
    1,060 pixels and 1,840 for one frame as the hand sets A against it). A patch of table growing
    over the ground keeps its size, and its largest such median only grows as frames come."""
    a = np.asarray(areas, float)
    if len(a) <= k:
        return float(np.median(a)) if len(a) else 0.0
    return float(np.median(np.lib.stride_tricks.sliding_window_view(a, k), axis=1).max())


def _canonical(identity: dict[str, str]):
    """id -> the id its object was first tracked by (following re-findings and changes)."""
    def root(v: str) -> str:
        seen = set()
        while v in identity and v not in seen:
            seen.add(v)
            v = identity[v]
        return v
    return root


def _set_down_at(measures: list[FrameMeasures], v: str, start: int, end: int, config: DetectorConfig,
                 scenery: set, apart, created: set) -> list[Consequence]:
    """ASSEMBLEs of ``v``, carried over ``start..end``, with each object it lies at within
    ``3 · edge_frames`` of the carry's end and did not lie at when the carry began (a hand put
    it down there, so "at" is the edge's hysteresis band, as for an object found again: the
    segments' borders keep a few pixels apart where the objects touch), for ``edge_frames``
    frames in a row."""
    near = config.assemble - config.edge_hysteresis
    before = next((fm for fm in measures if fm.index >= start - 1), None)
    out, done, runs = [], set(), {}
    for fm in measures:
        if not end <= fm.index <= end + 3 * config.edge_frames:
            continue
        for pair in [q for q in runs if fm.proximity.get(q, 0.0) < near]:
            runs.pop(pair)          # (the edge must hold edge_frames frames in a row, as an edge's)
        for pair, p in fm.proximity.items():
            if v not in pair or p < near or pair in fm.related:
                continue
            other = pair[1] if pair[0] == v else pair[0]
            if other in done or other in scenery or (before is not None and before.proximity.get(pair, 0.0) >= near):
                continue
            if apart is not None and other not in created and apart.get(other, fm.index + 1) > fm.index:
                continue    # (a segment never yet seen apart from a hand is the hand's)
            runs[pair] = runs.get(pair, 0) + 1
            if runs[pair] < config.edge_frames:
                continue
            done.add(other)
            first = next(f.index for f in measures if f.index >= start and f.proximity.get(pair, 0.0) >= near)
            score = config.assemble + (p - near) * (1.0 - config.assemble) / max(1.0 - near, 1e-9)
            out.append(Consequence(kind="ASSEMBLE", objects=pair, start=first, end=fm.index,
                                   score=float(min(1.0, score))))
    return out


STEP_CHANGE = 0.5   # a one-step change no hand made is the object's only from this appearance measure on


def _untouched(measures: list[FrameMeasures], v: str, a: int, b: int) -> bool:
    """Whether ``v`` was seen with no hand on it in every frame of ``a..b`` it was in view (the
    measures record it: ``apart``)."""
    frames = [fm for fm in measures if a <= fm.index <= b and v in fm.location]
    return bool(frames) and all(fm.apart is not None and v in fm.apart for fm in frames)


SIZE_JUMP = 1.2     # √area changing by more than this factor from one frame to the next: the segment changed


def _size_jumps(size: dict[int, float], config: DetectorConfig) -> set[int]:
    """Frames whose speed is no evidence of motion: the segment's size (√area) changed by more than
    ``SIZE_JUMP`` from the frame before (a hand covering or uncovering part of it, a neighbour
    taken into it), which moves its centroid though the object stays, and the ``min_frames`` − 1
    frames after it (the speed is a mean over ``min_frames``)."""
    out: set[int] = set()
    prev = None
    for t in sorted(size):
        v = size[t]
        if v <= 1.5:     # not segmented this frame
            continue
        if prev is not None and not 1 / SIZE_JUMP <= v / prev <= SIZE_JUMP:
            out.update(range(t, t + config.min_frames))
        prev = v
    return out


def _merge_repeats(found: list[Consequence], config: DetectorConfig, root=lambda v: v) -> list[Consequence]:
    """A consequence of the kind and objects of one that ended at most ``3 · edge_frames`` frames
    before it began is that one going on (a flickering edge, a DEFORM the tracker followed as a
    run and then as a chain of new objects): one consequence from the first start to the last
    end. Objects are compared as ``root`` names them (the id an object was first tracked by: a
    re-found or changed object keeps its identity); a DEFORM of an object the tracker took for a
    new one as it changed may begin up to ``settle_frames`` later still (the new segment's
    appearance counts only once it settled). Two objects attached (an ASSEMBLE) are not
    attached again before they come apart (a DIVIDE), nor detached twice: such a second one is
    the tracker finding the pair again (segments re-acquired after a hand let go of them), not a
    second event. CREATE and CONSUME are never repeats (their object ids are new each time)."""
    groups: dict = {}
    pairs: dict = {}     # frozenset of two roots -> the kind of the last ASSEMBLE/DIVIDE between them
    out = []
    for c in sorted(found, key=lambda c: (c.start, c.end)):
        kind = c.kind.value
        if kind in ("CREATE", "CONSUME"):
            out.append(c)
            continue
        key = (kind, frozenset(root(v) for v in c.objects))
        prev = groups.get(key)
        reach = 3 * config.edge_frames
        if kind == "DEFORM" and any(root(v) != v for v in c.objects):
            reach += config.settle_frames
        if prev is not None and c.start <= out[prev].end + reach:
            p = out[prev]
            out[prev] = Consequence(kind=p.kind, objects=p.objects, start=p.start, end=max(p.end, c.end),
                                    score=max(p.score, c.score))
            continue
        if kind in ("ASSEMBLE", "DIVIDE"):
            # the pair an edge or a merge joins (a split's parent and piece, or the two pieces)
            pair = frozenset(root(v) for v in (c.objects[:2] if kind == "ASSEMBLE" else c.objects[-2:]))
            if len(pair) == 2:
                if pairs.get(pair) == kind:
                    continue
                pairs[pair] = kind
        groups[key] = len(out)
        out.append(c)
    return out


def _drop_echoes(found: list[Consequence], config: DetectorConfig) -> list[Consequence]:
    """An edge appearing (vanishing) between objects that the tracker merged (split) at about the
    same time is the same ASSEMBLE (DIVIDE), not a second one."""
    lineage = [c for c in found if len(c.objects) >= 3]
    slack = 2 * config.edge_frames
    out = []
    for c in found:
        if len(c.objects) == 2 and any(
                o.kind == c.kind and set(c.objects) & set(o.objects) and o.start - slack <= c.end
                and c.start <= o.end + slack for o in lineage):
            continue
        out.append(c)
    return out


def _present_pairs(fm: FrameMeasures):
    ids = sorted(fm.location, key=_id_key)
    return [(a, b) for i, a in enumerate(ids) for b in ids[i + 1:]]


def _id_key(v: str):
    return (len(v), v)


def check_config(config: DetectorConfig) -> DetectorConfig:
    for k in (k.lower() for k in KINDS):
        v = getattr(config, k)
        if not 0.0 <= v <= 1.0:
            raise PerceptionError(f"threshold {k} must be in [0, 1], got {v}")
    return config


def touches_border(c: Consequence, measures) -> bool:
    """Whether a segment of ``c`` touched the frame's border between its start and end: part of
    it may lie out of view (or it is background, a sleeve, a shadow cut by the frame), so its
    measures are not those of an object in view. No scene the calibration was fitted on has
    one (``calibrate.py``)."""
    ids = set(c.objects)
    return any(ids & fm.border for fm in measures if c.start <= fm.index <= c.end)


def churn(measures) -> float:
    """The tracker's topological changes (new, lost, split, merge) per 100 frames of ``measures``
    (at least 100 frames counted): how unstable the tracking is. The calibration vouches only
    for the churn it was fitted on (``calibrate.py``)."""
    measures = list(measures)
    return 100.0 * sum(len(fm.topological) for fm in measures) / max(len(measures), 100)


def border_load(measures) -> float:
    """Segments touching the frame's border per frame of ``measures`` (a mean over the frames:
    the count is a state of each frame, not an event as the churn's): how much of what the
    tracker follows is the frame's surround cut by the border (background, a sleeve, a shirt)
    rather than objects in view. A hand's arm entering the view is one such segment; on the
    generators' dev scenes it was at most 0.8 at any detection, on the real cups clip 2.5-3.5
    (shirt, garden and wooden deck). The calibration vouches only for the load it was fitted on
    (``calibrate.py``)."""
    measures = list(measures)
    return sum(len(fm.border) for fm in measures) / max(len(measures), 1)


class OnlineDecider:
    """``decide`` while the video is read: ``add(measures)`` returns the consequences that are
    settled, i.e. that no later frame can change (their end lies more than ``settle`` frames
    back: runs close after ``gap`` frames, echoes are dropped within 2·``edge_frames``);
    ``finish()`` returns the rest. Decisions are re-made every ``every`` frames over the last
    ``window`` frames of measures (memory and time stay bounded on a long video); a consequence
    is reported once (one of its kind and objects within ``3 · edge_frames`` of one reported is
    that one decided again with more frames: its start moved)."""

    def __init__(self, config: DetectorConfig = DetectorConfig(), window: int = 900, every: int = 10):
        self.config = config
        self.window: deque = deque(maxlen=max(window, 4 * every))
        self.every = max(1, every)
        self.settle = max(config.gap, 2 * config.edge_frames, config.deform_frames, config.min_frames) + 2
        self.reported: set = set()
        self._spans: dict = {}      # (kind, objects as a set) -> [(start, end)] reported
        self._since = 0

    def _new(self, final: bool) -> list[Consequence]:
        ms = list(self.window)
        if not ms:
            return []
        now, first = ms[-1].index, ms[0].index
        full = len(ms) == self.window.maxlen
        out = []
        reach = 3 * self.config.edge_frames      # as _merge_repeats
        for c in decide(ms, self.config, final=final):
            key = (c.kind, c.objects, c.start)
            if key in self.reported:
                continue
            if not final and c.end > now - self.settle:
                continue     # may still grow or be dropped as an echo
            if full and c.start <= first + self.settle:
                continue     # may be cut by the window (reported while it was whole)
            spans = self._spans.setdefault((c.kind, frozenset(c.objects)), [])
            if any(c.start <= e + reach and s <= c.end + reach for s, e in spans):
                continue     # the one reported, decided again with more frames (its start moved)
            self.reported.add(key)
            spans.append((c.start, c.end))
            out.append(c)
        return out

    @property
    def churn(self) -> float:
        """``churn`` over the window."""
        return churn(self.window)

    @property
    def border_load(self) -> float:
        """``border_load`` over the window."""
        return border_load(self.window)

    def touches_border(self, c: Consequence) -> bool:
        """``touches_border`` over the window."""
        return touches_border(c, self.window)

    def add(self, fm: FrameMeasures) -> list[Consequence]:
        self.window.append(fm)
        self._since += 1
        if self._since < self.every:
            return []
        self._since = 0
        return self._new(final=False)

    def finish(self) -> list[Consequence]:
        return self._new(final=True)
