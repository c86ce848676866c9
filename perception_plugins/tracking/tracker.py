"""Active segmentation and tracking of several objects (SPEC §6).

Per object and frame: SELECT, PROPAGATE, OBSERVE (colour, Bhattacharyya weights), SEGMENT (the
weighted graph cut seeded by the tracked points) and UPDATE (the target model follows the
segment, which is what survives deformation and division). ``MultiTracker`` keeps the objects,
gives each a stable id, turns a segment that falls apart into children of the same parent and two
segments that become one into a merged object with both parents, reports lost objects as
events, and finds new objects at torque fixations.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from reasoner.errors import PerceptionError

from ..attention import fixations as torque_fixations
from ..attention import Fixation, rank_by_hands, skin_mask, torque_map
from ..video import Frame
from .colour import (ColourModel, bhattacharyya, bin_image, ellipse_histogram, hue_saturation, mask_histogram,
                     n_bins)
from .graphcut import CutParams, cut_window, graph_cut, probabilistic_edges
from .samples import HX, HY, X, Y, init_samples, observe, propagate, samples_in_mask, select
from .skin import SkinBackground, skin_hands

__all__ = ["TrackerConfig", "FrameContext", "make_context", "ObjectState", "TrackedObject", "TrackEvent",
           "TrackFrame", "MultiTracker", "segment_at", "region_stats"]


@dataclass(frozen=True)
class TrackerConfig:
    """Tracker constants (SPEC values where the SPEC gives them)."""
    n_samples: int = 500
    sigma: float = 0.2
    update_rate: float = 0.25          # model update q ← (1 − r) q + r p(segment); 0 disables it
    cut: CutParams = CutParams()
    flow: bool = False                 # Farnebäck flow replaces the constant-velocity term
    reseed_fraction: float = 0.4       # weakest samples redrawn over the (slightly grown) segment
    min_area_frac: float = 0.002       # objects smaller than this fraction of the frame are ignored
    max_area_frac: float = 0.3
    min_compactness: float = 0.4       # 4πA/P²: thinner shapes are tools or clutter, not objects
    min_edge_support: float = 0.35     # mean I_E along a new object's contour
    piece_frac: float = 0.15           # a component ≥ this share of the segment is a piece
    split_frames: int = 2              # pieces must persist this long to make a split
    merge_overlap: float = 0.5         # share of the smaller segment covered by the other
    merge_frames: int = 2
    lost_area: float = 0.45            # a segment under this share of its usual area is a miss
    occluded_area: float = 0.12        # ... or under this share while a hand touches it
    max_growth: float = 2.5            # a segment this many times its usual area has leaked: a miss
    min_rho: float = 0.5               # no sample this like the model: the object is not in view
    max_surround_similarity: float = 0.6   # ρ(object, surrounding ring) of a new object
    lost_frames: int = 3
    acquire_every: int = 4             # frames between searches for new objects
    confirm_frames: int = 3            # a new object must be segmented this many frames in a row
    max_fixations: int = 6
    fixation_nodes: int = 8000         # grid budget of the cut that segments a new fixation
    torque_aspects: tuple[float, ...] = (1.0, 2.5, 0.4)
    hands_from_skin: bool = True       # exclude skin-coloured regions (no hand track given)
    # a skin-coloured table (skin.skin_hands): static skin covering this share of the first
    # frames is background, not hand (0 or None: the plain skin mask). 0.3, not 0.05: the real
    # clips' first frames are 7-26 % skin (clothes, arms, a wood floor), and table mode there cost
    # the cups clip its 4 TRANSFERs and gave the typing clip a wrong ASSEMBLE at p 0.95
    skin_table_frac: float | None = 0.3
    skin_warmup: int = 3               # frames that decide which pixels are static
    skin_chroma_tol: float = 0.06      # L1 distance in normalised rgb still "the background"
    skin_luma_ratio: float = 1.25      # ... and luma within this factor of it
    skin_bg_rate: float = 0.05         # the background follows the light where no hand is
    memory_lag: int = 8                # frames the scene memory lags behind (a new object is compared with it)
    depth_range: tuple[float, float] | None = None


@dataclass(frozen=True, eq=False)
class FrameContext:
    """What every object's step reads from one frame."""
    index: int
    image: np.ndarray
    bins: np.ndarray
    edges: np.ndarray
    hands: np.ndarray
    flow: np.ndarray | None
    grey: np.ndarray
    depth: bool
    skin_background: SkinBackground | None = None   # skin.skin_hands' state (hands from skin colour)

    @property
    def size(self) -> tuple[int, int]:
        return int(self.image.shape[1]), int(self.image.shape[0])


def make_context(frame: Frame, cfg: TrackerConfig, previous: FrameContext | None = None,
                 hands: np.ndarray | None = None) -> FrameContext:
    """Colour bins, probabilistic edges, hand regions and (optionally) flow for ``frame``."""
    img = frame.image
    grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    bins = bin_image(img, frame.depth, cfg.depth_range)
    edges = probabilistic_edges(img)
    if frame.depth is not None:  # depth discontinuities are cleaner edges (SPEC §6 extension)
        d = frame.depth.astype(np.float32)
        scale = float(np.percentile(d, 99) - np.percentile(d, 1)) or 1.0
        dn = np.clip((d - d.min()) / scale * 255.0, 0, 255).astype(np.uint8)
        edges = np.maximum(edges, (cv2.Canny(dn, 30, 90) > 0).astype(np.float32))
    background = None
    if hands is None:
        if not cfg.hands_from_skin:
            hands = np.zeros(grey.shape, bool)
        elif cfg.skin_table_frac:
            hands, background = skin_hands(img, skin_mask(img), previous.skin_background if previous else None, cfg)
        else:
            hands = skin_mask(img)
    elif hands.shape != grey.shape:
        raise PerceptionError(f"hand mask is {hands.shape[1]}×{hands.shape[0]}, frame is {img.shape[1]}×{img.shape[0]}")
    flow = None
    if cfg.flow and previous is not None:
        flow = cv2.calcOpticalFlowFarneback(previous.grey, grey, None, 0.5, 3, 15, 3, 5, 1.2, 0)
    return FrameContext(frame.index, img, bins, edges, hands, flow, grey, frame.depth is not None, background)


@dataclass(frozen=True, eq=False)
class ObjectState:
    """One tracked object between frames (immutable; the tracker replaces it each frame)."""
    id: str
    samples: np.ndarray
    weights: np.ndarray
    model: ColourModel
    mask: np.ndarray                    # last segment, full frame
    centroid: tuple[float, float]
    axes: tuple[float, float]
    area: float
    ref_area: float
    velocity: tuple[float, float] = (0.0, 0.0)
    parents: tuple[str, ...] = ()
    born: int = 0
    confirmed: bool = True
    hits: int = 1
    misses: int = 0
    pieces: int = 0                     # consecutive frames with several pieces
    rho: float = 1.0
    touching_hand: bool = False
    footprint: np.ndarray | None = None
    seg_hist: np.ndarray | None = None          # the last segment's own histogram
    first_hist: np.ndarray | None = None        # the model it started with


@dataclass(frozen=True, eq=False)
class TrackedObject:
    """The public view of an object in one frame."""
    id: str
    mask: np.ndarray
    centroid: tuple[float, float]
    area: float
    bbox: tuple[int, int, int, int]
    hist: np.ndarray
    parents: tuple[str, ...]
    born: int
    rho: float
    occluded: float                     # share of the usual area hidden (0 = fully visible)
    touching_hand: bool = False
    segment_hist: np.ndarray | None = None   # histogram of this frame's segment (None on a miss)
    missing: bool = False                # this frame's segment was too small (occluded or leaving)


@dataclass(frozen=True)
class TrackEvent:
    """A change in the set of tracked objects: new, lost, split or merge (``objects``: the ids
    before → ``result``: the ids after); ``start`` is when the change was first seen."""
    kind: str
    objects: tuple[str, ...]
    result: tuple[str, ...]
    frame: int
    start: int
    score: float = 1.0


@dataclass(frozen=True, eq=False)
class TrackFrame:
    """The tracker's output for one frame."""
    index: int
    objects: tuple[TrackedObject, ...]
    events: tuple[TrackEvent, ...]
    fixations: tuple = ()
    samples: dict = field(default_factory=dict)     # id -> N×2 sample centres (for overlays)


def region_stats(mask: np.ndarray, offset: tuple[int, int] = (0, 0)):
    """(area, centroid (x, y), half-axes (2σx, 2σy)) of a mask whose (0, 0) sits at ``offset``."""
    m = cv2.moments(mask.astype(np.uint8), binaryImage=True)
    area = float(m["m00"])
    if area <= 0:
        return 0.0, (0.0, 0.0), (0.0, 0.0)
    cx, cy = m["m10"] / area + offset[0], m["m01"] / area + offset[1]
    sx = np.sqrt(max(m["mu20"] / area, 0.25))
    sy = np.sqrt(max(m["mu02"] / area, 0.25))
    return area, (float(cx), float(cy)), (float(2 * sx), float(2 * sy))


def _compactness(mask: np.ndarray) -> float:
    cs, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not cs:
        return 0.0
    c = max(cs, key=cv2.contourArea)
    c = cv2.approxPolyDP(c, 1.5, True)  # pixel staircases and ragged cuts must not count as length
    a, p = cv2.contourArea(c), cv2.arcLength(c, True)
    return float(4 * np.pi * a / (p * p)) if p > 0 else 0.0


def _with_hidden(mask: np.ndarray, hands: np.ndarray) -> np.ndarray:
    """The mask plus the hand pixels inside its convex hull: the shape of an object a hand
    partly covers (its visible parts alone may be thin slivers)."""
    if not (hands.any() and mask.any()):
        return mask
    pts = cv2.findNonZero(mask.astype(np.uint8))
    hull = np.zeros(mask.shape, np.uint8)
    cv2.fillConvexPoly(hull, cv2.convexHull(pts), 1)
    return mask | (hands & (hull > 0))


def _edge_support(mask: np.ndarray, edges: np.ndarray) -> float:
    m = mask.astype(np.uint8)
    ring = cv2.morphologyEx(m, cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8)) > 0
    if not ring.any():
        return 0.0
    return float(cv2.dilate(edges, np.ones((3, 3), np.uint8))[ring].mean())


def _pieces(mask: np.ndarray, min_area: float, frac: float) -> list[np.ndarray]:
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return []
    areas = stats[1:, cv2.CC_STAT_AREA]
    total = float(areas.sum())
    keep = [i + 1 for i in np.argsort(-areas, kind="stable") if areas[i] >= max(min_area, frac * total)]
    return [lab == i for i in keep]


def tracked_point_weights(pi: np.ndarray) -> np.ndarray:
    """U(outside) = N·π⁽ⁿ⁾ for the tracked points: the samples with at least a quarter of the
    uniform weight (N·π ≥ 0.25); the others hold no seed, so stray samples cannot drag the cut out."""
    n = len(pi)
    w = n * pi
    return np.where(w >= 0.25, w, 0.0)


def _full(shape, win, crop: np.ndarray) -> np.ndarray:
    x0, y0, x1, y1 = win
    full = np.zeros(shape, bool)
    full[y0:y1, x0:x1] = crop
    return full


def segment_at(ctx: FrameContext, points: np.ndarray, weights: np.ndarray, centre, extent,
               cfg: TrackerConfig):
    """The graph-cut segment of the tracked set ``points``/``weights`` minus hand pixels, as
    ``(window, mask of the window)``; window = (x0, y0, x1, y1)."""
    win = cut_window(ctx.size, centre, extent)
    inside = graph_cut(ctx.edges, points, weights, centre, win, cfg.cut)
    x0, y0, x1, y1 = win
    return win, inside & ~ctx.hands[y0:y1, x0:x1]


class MultiTracker:
    """Tracks several objects through a video; ``step(ctx)`` per frame returns a ``TrackFrame``.

    State lives here (the objects and the id counter); each frame replaces the object states.
    """

    def __init__(self, size: tuple[int, int], config: TrackerConfig = TrackerConfig(), seed: int = 0,
                 depth: bool = False):
        self.size = size
        self.cfg = config
        self.rng = np.random.default_rng(seed)
        self.depth = depth
        self.nb = n_bins(depth)
        self.objects: dict[str, ObjectState] = {}
        self._next = 1
        self._merge_runs: dict[tuple[str, str], int] = {}
        self._merge_start: dict[tuple[str, str], int] = {}
        self._piece_start: dict[str, int] = {}
        self._miss_start: dict[str, int] = {}
        self.min_area = config.min_area_frac * size[0] * size[1]
        # the scene memory: per pixel, its colour bin when last seen without a hand, ``memory_lag``
        # frames ago or more (-1: not seen yet); a new object that was already there is no CREATE
        self._recent: deque = deque()
        self._memory: np.ndarray | None = None

    # ------------------------------------------------------------------ creation

    def _new_id(self) -> str:
        oid = f"o{self._next}"
        self._next += 1
        return oid

    def add(self, ctx: FrameContext, mask: np.ndarray, parents: tuple[str, ...] = (), confirmed: bool = True,
            model: ColourModel | None = None, samples: np.ndarray | None = None) -> str:
        """Start tracking the object under ``mask`` (full-frame bool); returns its id."""
        if mask.shape != ctx.edges.shape:
            raise PerceptionError(f"object mask is {mask.shape[1]}×{mask.shape[0]}, frame is "
                                  f"{ctx.size[0]}×{ctx.size[1]}")
        area, c, axes = region_stats(mask)
        if area <= 0:
            raise PerceptionError("cannot track an empty mask")
        model = model or ColourModel(mask_histogram(ctx.bins, mask, self.nb), self.depth)
        n = self.cfg.n_samples
        if samples is None or len(samples) == 0:
            samples = samples_in_mask(self.rng, n, mask, axes)
        elif len(samples) < n:
            extra = samples_in_mask(self.rng, n - len(samples), mask, axes)
            samples = np.concatenate([samples, extra])
        samples = samples[:n]
        oid = self._new_id()
        self.objects[oid] = ObjectState(oid, samples, np.full(n, 1.0 / n), model, mask, c, axes, area, area,
                                        parents=parents, born=ctx.index, confirmed=confirmed, footprint=mask,
                                        seg_hist=mask_histogram(ctx.bins, mask, self.nb), first_hist=model.hist)
        return oid

    def add_at(self, ctx: FrameContext, x: float, y: float, radius: float, confirmed: bool = True) -> str | None:
        """Start tracking the object fixated at (x, y): its model is the colour of a disc of
        ``radius`` there, the first segment is the cut seeded by a sample set around the point."""
        from ..attention import check_fixation
        check_fixation(x, y, ctx.size)
        mask = self._segment_fixation(ctx, x, y, (radius, radius))
        if mask is None:
            return None
        return self.add(ctx, mask, confirmed=confirmed)

    def _segment_fixation(self, ctx: FrameContext, x: float, y: float, axes) -> np.ndarray | None:
        """The cut seeded by a sample set spread over the fixated patch, weighted by the colour of
        the patch's core (the fixation's model q)."""
        ax, ay = max(2.0, float(axes[0])), max(2.0, float(axes[1]))
        q = ellipse_histogram(ctx.bins, (x, y), (0.5 * ax, 0.5 * ay), self.nb)
        s = init_samples(self.rng, self.cfg.n_samples, (x, y), (0.6 * ax, 0.6 * ay), spread=0.45)
        s[:, HX], s[:, HY] = 0.3 * ax, 0.3 * ay
        _, pi = observe(s, ctx.bins, q, self.cfg.sigma)
        w, h = ctx.size
        # a wide window (its border is outside, as the SPEC's frame border): room for the whole
        # contour of an object larger than the fixated patch; tracking then refines the segment
        reach = (max(4.0 * ax, 0.3 * w), max(4.0 * ay, 0.3 * h))
        win = cut_window(ctx.size, (x, y), reach, margin=1.0)
        params = replace(self.cfg.cut, max_nodes=self.cfg.fixation_nodes)
        inside = graph_cut(ctx.edges, s[:, :2], tracked_point_weights(pi), (x, y), win, params)
        crop = inside & ~ctx.hands[win[1]:win[3], win[0]:win[2]]
        pieces = _pieces(crop, self.min_area, 0.5)
        if not pieces:
            return None
        x0, y0, x1, y1 = win
        p = pieces[0]
        if p[0, :].any() or p[-1, :].any() or p[:, 0].any() or p[:, -1].any():
            return None  # the cut ran into its window: no closed contour around the fixation
        return _full(ctx.edges.shape, win, p)

    def acquire(self, ctx: FrameContext, confirmed: bool, limit: int | None = None) -> tuple[list[str], tuple]:
        """Search torque fixations away from hands and known objects for new objects (torque is
        computed at half resolution above 200 pixels width: fixations need no finer grid)."""
        limit = limit or self.cfg.max_fixations
        taken = np.zeros(ctx.hands.shape, bool)
        for o in self.objects.values():
            taken |= o.mask
        if taken.any() and ctx.hands.any():
            # a hand touching a tracked object hides part of it: what shows beyond the hand is that
            # object too, so the hand joins the region new objects may not touch
            both = cv2.dilate((taken | ctx.hands).astype(np.uint8), np.ones((3, 3), np.uint8))
            _, lab = cv2.connectedComponents(both, connectivity=8)
            held = np.isin(lab, np.unique(lab[taken])) & ctx.hands
            taken |= held
        taken = cv2.dilate(taken.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
        f_scale = 2 if ctx.size[0] > 200 else 1
        small = ctx.image if f_scale == 1 else cv2.resize(ctx.image, None, fx=0.5, fy=0.5,
                                                           interpolation=cv2.INTER_AREA)
        short = min(small.shape[:2])
        lo, hi = max(5.0, short / 40), max(7.0, short / 2.5)
        scales = np.unique(np.geomspace(lo, hi, int(np.ceil(np.log(hi / lo) / np.log(1.25))) + 1).astype(int) | 1)
        tm = torque_map(small, scales=scales, aspects=self.cfg.torque_aspects)
        fix = [Fixation(min(ctx.size[0] - 1, f.x * f_scale), min(ctx.size[1] - 1, f.y * f_scale),
                        f.scale * f_scale, f.torque, (f.shape[0] * f_scale, f.shape[1] * f_scale))
               for f in torque_fixations(tm, k=3 * limit)]
        fix = [f for f in fix if not taken[f.y, f.x] and not ctx.hands[f.y, f.x]]
        if ctx.hands.any():
            fix = rank_by_hands(fix, ctx.hands)  # top-down: where a hand meets high torque comes first
        fix = fix[:limit]
        found: list[np.ndarray] = []
        for f in fix:
            if taken[f.y, f.x]:
                continue
            fw, fh = f.shape or (f.scale, f.scale)
            mask = self._segment_fixation(ctx, f.x, f.y, (0.5 * fw, 0.5 * fh))
            if mask is None or not self._is_object(ctx, mask, taken, shape=False):
                continue
            found.append(mask)
            taken |= cv2.dilate(mask.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        new = [self.add(ctx, m, confirmed=confirmed) for m in self._join_across_hands(ctx, found)
               if _compactness(_with_hidden(m, ctx.hands)) >= self.cfg.min_compactness]
        return new, tuple(fix)

    def _join_across_hands(self, ctx: FrameContext, masks: list[np.ndarray]) -> list[np.ndarray]:
        """Candidates of one colour that a hand over the object keeps apart are one object."""
        if len(masks) < 2 or not ctx.hands.any():
            return masks
        union = np.zeros(ctx.hands.shape, bool)
        for m in masks:
            union |= m
        bridge = cv2.dilate((union | ctx.hands).astype(np.uint8), np.ones((3, 3), np.uint8))
        _, lab = cv2.connectedComponents(bridge, connectivity=8)
        hists = [mask_histogram(ctx.bins, m, self.nb) for m in masks]
        groups: list[list[int]] = []
        for i, m in enumerate(masks):
            li = np.bincount(lab[m]).argmax()
            for g in groups:
                j = g[0]
                if np.bincount(lab[masks[j]]).argmax() == li and float(bhattacharyya(hists[i], hists[j])) >= 0.7:
                    g.append(i)
                    break
            else:
                groups.append([i])
        out = []
        for g in groups:
            m = masks[g[0]].copy()
            for i in g[1:]:
                m |= masks[i]
            out.append(m)
        return out

    def _is_object(self, ctx: FrameContext, mask: np.ndarray, taken: np.ndarray, shape: bool = True) -> bool:
        area = float(mask.sum())
        w, h = ctx.size
        if not (self.min_area <= area <= self.cfg.max_area_frac * w * h):
            return False
        if mask[0, :].any() or mask[-1, :].any() or mask[:, 0].any() or mask[:, -1].any():
            return False  # not wholly in view yet
        hist = mask_histogram(ctx.bins, mask, self.nb)
        if (mask & taken).any() and not self._beside(ctx, mask, hist):
            return False  # touching a tracked object: a part of it, not a new one
        if shape and _compactness(mask) < self.cfg.min_compactness:
            return False
        if _edge_support(mask, ctx.edges) < self.cfg.min_edge_support:
            return False
        for o in self.objects.values():
            # near a tracked object and of its first colour: a part it lost (e.g. as it deformed)
            reach = int(max(3, 0.5 * np.sqrt(max(o.ref_area, 1.0))))
            near = cv2.dilate(o.mask.astype(np.uint8), np.ones((2 * reach + 1, 2 * reach + 1), np.uint8)) > 0
            if (near & mask).any() and float(bhattacharyya(hist, o.first_hist)) >= 0.5:
                return False
        # an object differs in colour from its surround (rejects enclosed patches of table)
        m8 = mask.astype(np.uint8)
        ring = (cv2.dilate(m8, np.ones((13, 13), np.uint8)) > 0) & ~(cv2.dilate(m8, np.ones((5, 5), np.uint8)) > 0)
        ring &= ~ctx.hands
        if ring.sum() < 10:
            return False
        rho = float(bhattacharyya(hist, mask_histogram(ctx.bins, ring, self.nb)))
        return rho <= self.cfg.max_surround_similarity

    def _beside(self, ctx: FrameContext, mask: np.ndarray, hist: np.ndarray) -> bool:
        """A candidate touching tracked objects is an object of its own beside them (one set down
        against another) when no hand touches it, it overlaps none of them, and its colour is
        unlike each one's (ρ < 0.3 against both the first and the current model)."""
        grown = cv2.dilate(mask.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        if (grown & ctx.hands).any():
            return False
        near = [o for o in self.objects.values() if (grown & o.mask).any()]
        if not near or any((mask & o.mask).sum() > 0.02 * mask.sum() for o in near):
            return False
        return all(max(float(bhattacharyya(hist, o.first_hist)), float(bhattacharyya(hist, o.model.hist))) < 0.3
                   for o in near)

    # ------------------------------------------------------------------ per frame

    def _step_object(self, o: ObjectState, ctx: FrameContext) -> tuple[ObjectState, list]:
        cfg, rng = self.cfg, self.rng
        s = select(rng, o.samples, o.weights)
        s = propagate(rng, s, ctx.size, flow=ctx.flow)
        rho, pi = observe(s, ctx.bins, o.model.hist, cfg.sigma)
        centre = (float(pi @ s[:, X]), float(pi @ s[:, Y]))
        extent = (o.axes[0] + float(np.sqrt(pi @ (s[:, X] - centre[0]) ** 2)),
                  o.axes[1] + float(np.sqrt(pi @ (s[:, Y] - centre[1]) ** 2)))
        try:
            win, crop = segment_at(ctx, s[:, :2], tracked_point_weights(pi), centre,
                                   (extent[0] * 1.3, extent[1] * 1.3), cfg)
        except PerceptionError:  # the attention field left the image
            win, crop = (0, 0, 1, 1), np.zeros((1, 1), bool)
        x0, y0, x1, y1 = win
        pieces = _pieces(crop, self.min_area, cfg.piece_frac)
        keep = np.zeros_like(crop)
        for p in pieces:
            keep |= p
        if len(pieces) >= 2:
            # parts kept apart only by a hand over the object are one piece (occlusion, not division)
            hand_crop = ctx.hands[y0:y1, x0:x1]
            bridge = cv2.dilate((keep | hand_crop).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
            n_lab, lab = cv2.connectedComponents(bridge.astype(np.uint8), connectivity=8)
            if n_lab > 2:
                pieces = [p for p in (keep & (lab == i) for i in range(1, n_lab))
                          if p.sum() >= max(self.min_area, cfg.piece_frac * keep.sum())]
            else:
                pieces = [keep]
        area, c, axes = region_stats(keep, (x0, y0))
        # a hand over the object hides part of it: that is occlusion, not loss
        near = cv2.dilate(keep.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0 if area else keep
        touching_hand = bool((near & ctx.hands[y0:y1, x0:x1]).any())
        floor = cfg.occluded_area if touching_hand else cfg.lost_area
        # a leak runs out over the ground to the cut window's border; a segment that just grew
        # (a first segment that held only part of the object) stays inside it
        at_border = bool(keep[0, :].any() or keep[-1, :].any() or keep[:, 0].any() or keep[:, -1].any())
        leaked = area > cfg.max_growth * o.ref_area and at_border
        if area < floor * o.ref_area or area < self.min_area or leaked or float(rho.max()) < cfg.min_rho:
            # keep predicting from the samples; the model is not updated from a bad segment
            trusted = not leaked and float(rho.max()) >= cfg.min_rho
            new = replace(o, samples=s, weights=pi, misses=o.misses + 1, rho=float(rho.max()), pieces=0,
                          mask=_full(ctx.edges.shape, win, keep & trusted), area=area if trusted else 0.0)
            return new, []
        # the footprint: what is seen, plus what a hand hides of the last footprint (samples are
        # redrawn over it, so a part uncovered by a passing hand is seeded again)
        full_keep = _full(ctx.edges.shape, win, keep)
        footprint = full_keep | (o.footprint & ctx.hands) if o.footprint is not None else full_keep
        model = o.model
        seg_hist = mask_histogram(ctx.bins[y0:y1, x0:x1], keep, self.nb)
        if cfg.update_rate > 0:
            model = model.updated(seg_hist, cfg.update_rate)
        vel = (c[0] - o.centroid[0], c[1] - o.centroid[1])
        k = int(cfg.reseed_fraction * len(s))
        if k:
            worst = np.argsort(pi, kind="stable")[:k]
            fx, fy, fw, fh = cv2.boundingRect(footprint.astype(np.uint8))
            gx0, gy0 = max(0, fx - 2), max(0, fy - 2)
            gx1, gy1 = min(ctx.size[0], fx + fw + 2), min(ctx.size[1], fy + fh + 2)
            grown = cv2.dilate(footprint[gy0:gy1, gx0:gx1].astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
            s[worst] = samples_in_mask(rng, k, grown, axes, (gx0, gy0), vel)
            pi = pi.copy()
            pi[worst] = pi.mean()
            pi /= pi.sum()
        # occlusion must not shrink the usual size: while a hand touches, it only grows
        ref = max(o.ref_area, area) if touching_hand else 0.8 * o.ref_area + 0.2 * area
        new = replace(o, samples=s, weights=pi, model=model, mask=full_keep, footprint=footprint, centroid=c,
                      seg_hist=seg_hist,
                      axes=axes if not touching_hand else (max(axes[0], 0.8 * o.axes[0]), max(axes[1], 0.8 * o.axes[1])),
                      area=area, ref_area=ref, velocity=vel, misses=0, hits=o.hits + 1, rho=float(rho.max()),
                      pieces=o.pieces + 1 if len(pieces) >= 2 else 0, touching_hand=touching_hand)
        return new, [_full(ctx.edges.shape, win, p) for p in pieces] if len(pieces) >= 2 else []

    def step(self, ctx: FrameContext) -> TrackFrame:
        """Advance every object by one frame; split, merge, lose, confirm and acquire objects."""
        if ctx.size != self.size:
            raise PerceptionError(f"frame {ctx.index} is {ctx.size[0]}×{ctx.size[1]}, the tracker was "
                                  f"started on {self.size[0]}×{self.size[1]}")
        cfg = self.cfg
        events: list[TrackEvent] = []
        pieces_of: dict[str, list[np.ndarray]] = {}
        for oid in sorted(self.objects, key=lambda s: int(s[1:])):
            o, pieces = self._step_object(self.objects[oid], ctx)
            self.objects[oid] = o
            pieces_of[oid] = pieces
            if o.pieces == 1:
                self._piece_start[oid] = ctx.index
        # lost objects
        for oid in list(self.objects):
            o = self.objects[oid]
            if o.misses == 1:
                self._miss_start[oid] = ctx.index
            if o.misses >= cfg.lost_frames:
                del self.objects[oid]
                if o.confirmed:
                    events.append(TrackEvent("lost", (oid,), (), ctx.index, self._miss_start.get(oid, ctx.index),
                                             float(np.clip(1.0 - o.area / max(o.ref_area, 1.0), 0, 1))))
            elif not o.confirmed and o.misses > 0:
                del self.objects[oid]  # a tentative object that did not hold
        # splits
        for oid in list(self.objects):
            o = self.objects[oid]
            if o.confirmed and o.pieces >= cfg.split_frames and len(pieces_of.get(oid, [])) >= 2:
                del self.objects[oid]
                kids = []
                for p in pieces_of[oid]:
                    inside = p[np.clip(o.samples[:, Y].astype(int), 0, self.size[1] - 1),
                               np.clip(o.samples[:, X].astype(int), 0, self.size[0] - 1)]
                    kids.append(self.add(ctx, p, parents=(oid,), model=o.model, samples=o.samples[inside]))
                areas = sorted((float(p.sum()) for p in pieces_of[oid]), reverse=True)
                events.append(TrackEvent("split", (oid,), tuple(kids), ctx.index,
                                         self._piece_start.get(oid, ctx.index),
                                         float(min(1.0, 2 * areas[1] / (areas[0] + areas[1])))))
        # merges
        ids = sorted(self.objects, key=lambda s: int(s[1:]))
        seen = set()
        boxes: dict[str, tuple[int, int, int, int]] = {}

        def box(oid: str, mask: np.ndarray) -> tuple[int, int, int, int]:
            if oid not in boxes:
                boxes[oid] = cv2.boundingRect(np.ascontiguousarray(mask, dtype=np.bool_).view(np.uint8))
            return boxes[oid]

        for i, a in enumerate(ids):
            for b in ids[i + 1:]:
                oa, ob = self.objects.get(a), self.objects.get(b)
                if oa is None or ob is None or not (oa.confirmed and ob.confirmed):
                    continue
                (xa, ya, wa, ha), (xb, yb, wb, hb) = box(a, oa.mask), box(b, ob.mask)
                apart = xa >= xb + wb or xb >= xa + wa or ya >= yb + hb or yb >= ya + ha
                inter = 0.0 if apart else float((oa.mask & ob.mask).sum())   # disjoint boxes share no pixel
                small = max(1.0, min(oa.area, ob.area))
                key = (a, b)
                seen.add(key)
                if inter >= cfg.merge_overlap * small:
                    if key not in self._merge_runs:
                        self._merge_start[key] = ctx.index
                    self._merge_runs[key] = self._merge_runs.get(key, 0) + 1
                else:
                    self._merge_runs.pop(key, None)
                if self._merge_runs.get(key, 0) >= cfg.merge_frames:
                    union = oa.mask | ob.mask
                    del self.objects[a], self.objects[b]
                    model = ColourModel(0.5 * (oa.model.hist + ob.model.hist), self.depth)
                    m = self.add(ctx, union, parents=(a, b), model=model,
                                 samples=np.concatenate([oa.samples[::2], ob.samples[::2]]))
                    events.append(TrackEvent("merge", (a, b), (m,), ctx.index, self._merge_start[key],
                                             float(min(1.0, inter / small))))
                    self._merge_runs.pop(key, None)
        for key in list(self._merge_runs):
            if key not in seen:
                self._merge_runs.pop(key)
        # confirmation of tentative objects
        for oid, o in list(self.objects.items()):
            if not o.confirmed and o.hits >= cfg.confirm_frames:
                self.objects[oid] = replace(o, confirmed=True)
                events.append(TrackEvent("new", (), (oid,), ctx.index, o.born, self._appeared(ctx, o.mask)))
        self._remember(ctx)
        # acquisition
        fix: tuple = ()
        if ctx.index == 0 or (cfg.acquire_every and ctx.index % cfg.acquire_every == 0):
            _, fix = self.acquire(ctx, confirmed=(ctx.index == 0),
                                  limit=3 * cfg.max_fixations if ctx.index == 0 else None)
        return TrackFrame(ctx.index, tuple(self._public(o, ctx) for o in self._ordered() if o.confirmed),
                          tuple(events), fix, {o.id: o.samples[:, :2].copy() for o in self._ordered()})

    def _remember(self, ctx: FrameContext) -> None:
        self._recent.append((ctx.bins, ctx.hands))
        if len(self._recent) <= self.cfg.memory_lag:
            return
        bins, hands = self._recent.popleft()
        if self._memory is None:
            self._memory = np.full(bins.shape, -1, bins.dtype)
        self._memory[~hands] = bins[~hands]

    def _appeared(self, ctx: FrameContext, mask: np.ndarray) -> float:
        """How much the place of a new object changed: 1 − ρ between the hue–saturation histograms
        of the object now and of the same pixels in the scene memory (0 when under half of them
        were seen before: an object there since the video began, found late, was not created)."""
        if self._memory is None:
            return 0.0
        known = mask & (self._memory >= 0)
        if known.sum() < 0.5 * max(1, mask.sum()):
            return 0.0
        now = hue_saturation(mask_histogram(ctx.bins, known, self.nb))
        before = hue_saturation(mask_histogram(self._memory, known, self.nb))
        return float(np.clip(1.0 - float(bhattacharyya(now, before)), 0.0, 1.0))

    def _ordered(self) -> list[ObjectState]:
        return [self.objects[k] for k in sorted(self.objects, key=lambda s: int(s[1:]))]

    def _public(self, o: ObjectState, ctx: FrameContext) -> TrackedObject:
        bx, by, bw, bh = cv2.boundingRect(o.mask.astype(np.uint8))
        bbox = (bx, by, bx + bw, by + bh)
        hist = o.model.hist
        seg = o.seg_hist if o.seg_hist is not None else hist
        return TrackedObject(o.id, o.mask, o.centroid, o.area, bbox, hist, o.parents, o.born, o.rho,
                             float(np.clip(1.0 - o.area / max(o.ref_area, 1.0), 0.0, 1.0)), o.touching_hand,
                             None if o.misses else seg, o.misses > 0)
