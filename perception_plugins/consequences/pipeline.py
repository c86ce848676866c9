"""The whole consequence pipeline: video → tracking → VSG and measures → debounced decisions.

``run_pipeline`` returns the consequences with the per-frame measures (for re-thresholding and
plots) and the wall time of every stage; ``detect_consequences`` returns just the consequences.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from reasoner.observations import Consequence

from ..tracking import MultiTracker, TrackerConfig, make_context
from ..video import open_video
from .detector import DetectorConfig, FrameMeasures, decide, measure

__all__ = ["PipelineResult", "run_pipeline", "detect_consequences"]


@dataclass(frozen=True, eq=False)
class PipelineResult:
    """Consequences found, the per-frame measures, the tracker's frames (when kept), the video's
    size and frame count, and seconds spent per stage (``frame``: colour/edges/hands, ``track``,
    ``vsg``: graphs and measures, ``decide``)."""
    consequences: tuple[Consequence, ...]
    measures: tuple[FrameMeasures, ...]
    size: tuple[int, int]
    frames: int
    fps: float
    timings: dict = field(default_factory=dict)
    track_frames: tuple = ()
    cpu_seconds: float = 0.0            # process CPU time of the run (robust to a shared machine)

    def throughput(self) -> float:
        """Frames per second of the whole pipeline."""
        total = sum(self.timings.values())
        return self.frames / total if total > 0 else float("inf")


def run_pipeline(source, depth=None, tracker: TrackerConfig = TrackerConfig(),
                 detector: DetectorConfig = DetectorConfig(), seed: int = 0, hands=None,
                 keep_frames: bool = False, debug_dir=None) -> PipelineResult:
    """Run the pipeline on any ``open_video`` source. ``hands``: optional per-frame hand masks.
    ``debug_dir``: write overlays and the measures timeline there (implies keeping frames)."""
    cpu0 = time.process_time()
    video = open_video(source, depth)
    mt = MultiTracker(video.size, tracker, seed, depth=video.has_depth)
    hand_iter = iter(hands) if hands is not None else None
    t_frame = t_track = 0.0
    ctx = None
    kept = []
    images = []
    track_frames = []
    keep = keep_frames or debug_dir is not None
    for frame in video:
        t0 = time.perf_counter()
        hmask = next(hand_iter, None) if hand_iter is not None else None
        ctx = make_context(frame, tracker, ctx, hmask)
        t1 = time.perf_counter()
        tf = mt.step(ctx)
        t2 = time.perf_counter()
        t_frame += t1 - t0
        t_track += t2 - t1
        track_frames.append(tf)
        if keep:
            kept.append(tf)
            if debug_dir is not None:
                images.append(frame.image)
    n = len(track_frames)
    t0 = time.perf_counter()
    ms = measure(track_frames, video.size, detector)
    t1 = time.perf_counter()
    found = decide(ms, detector)
    t2 = time.perf_counter()
    result = PipelineResult(tuple(found), tuple(ms), video.size, n, video.fps,
                            {"frame": t_frame, "track": t_track, "vsg": t1 - t0, "decide": t2 - t1},
                            tuple(kept), time.process_time() - cpu0)
    if debug_dir is not None:
        from .debug import write_debug
        write_debug(Path(debug_dir), images, result, detector)
    return result


def detect_consequences(source, depth=None, **options) -> list[Consequence]:
    """The consequences of a video, sorted by start frame (see ``run_pipeline`` for options)."""
    return list(run_pipeline(source, depth, **options).consequences)
