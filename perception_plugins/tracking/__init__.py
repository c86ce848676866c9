"""Active segmentation and tracking (SPEC §6): colour model, ellipse sample set, graph cut,
several objects with stable ids and split/merge lineage.

Reusable pieces: ``ColourModel`` / ``bin_image`` / ``mask_histogram`` (the kernel-weighted HSV
model), ``MultiTracker`` + ``make_context`` (per-frame tracking), ``track_video`` (all frames).
"""
from __future__ import annotations

from typing import Iterator

from ..video import open_video
from .colour import (DEPTH_BINS, HSV_BINS, ColourModel, batch_histograms, bhattacharyya, bin_image,
                     ellipse_histogram, hue_saturation, mask_histogram, n_bins)
from .graphcut import CutParams, graph_cut, probabilistic_edges
from .tracker import (FrameContext, MultiTracker, ObjectState, TrackedObject, TrackerConfig, TrackEvent,
                      TrackFrame, make_context, region_stats, segment_at)

__all__ = ["HSV_BINS", "DEPTH_BINS", "ColourModel", "batch_histograms", "bhattacharyya", "bin_image",
           "ellipse_histogram", "hue_saturation", "mask_histogram", "n_bins", "CutParams", "graph_cut", "probabilistic_edges",
           "FrameContext", "MultiTracker", "ObjectState", "TrackedObject", "TrackerConfig", "TrackEvent",
           "TrackFrame", "make_context", "region_stats", "segment_at", "track_video"]


def track_video(source, config: TrackerConfig = TrackerConfig(), seed: int = 0, depth=None,
                hands=None) -> Iterator[TrackFrame]:
    """Track the objects of a video (any ``open_video`` source); yields one ``TrackFrame`` per
    frame. ``hands``: optional iterable of per-frame hand masks (else skin colour is used)."""
    video = open_video(source, depth)
    tracker = MultiTracker(video.size, config, seed, depth=video.has_depth)
    hand_iter = iter(hands) if hands is not None else None
    ctx = None
    for frame in video:
        hmask = next(hand_iter, None) if hand_iter is not None else None
        ctx = make_context(frame, config, ctx, hmask)
        yield tracker.step(ctx)
