"""The whole consequence pipeline: video → tracking → VSG and measures → debounced decisions.

``stream_consequences`` reads the video once, frame by frame, and yields each consequence as
soon as it is settled (``OnlineDecider``): memory holds the current frame, the tracker's state
and a window of small per-frame measures, never the video. Frames larger than ``work_pixels``
are downscaled (INTER_AREA) before tracking; frame indices, and so consequence spans, are those
of the video. ``run_pipeline`` returns the consequences with the per-frame measures (for
re-thresholding and plots) and the wall time of every stage; ``detect_consequences`` returns
just the consequences.
"""
from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from reasoner.observations import Consequence

from ..tracking import MultiTracker, TrackerConfig, make_context
from ..video import Frame, TruncatedVideoError, open_video
from .detector import DetectorConfig, FrameMeasures, Measurer, OnlineDecider, decide

__all__ = [
    "WORK_PIXELS",
    "ConsequenceStream",
    "PipelineResult",
    "Progress",
    "detect_consequences",
    "run_pipeline",
    "scaled_frame",
    "single_threaded",
    "stream_consequences",
    "working_scale",
    "working_size",
]

#: Default working resolution of the streaming plugin (pixels): 320×240, the resolution the
#: tracker's constants were set at. A 960×540 frame is tracked at 0.36 scale (346×195).
WORK_PIXELS = 320 * 240


def working_scale(size: tuple[int, int], work_pixels: int | None) -> float:
    """The factor (≤ 1) that brings a frame of ``size`` down to ``work_pixels`` pixels (1 when
    ``work_pixels`` is None or 0, or the frame is already small enough)."""
    if not work_pixels or size[0] * size[1] <= work_pixels:
        return 1.0
    return float(np.sqrt(work_pixels / (size[0] * size[1])))


def working_size(size: tuple[int, int], work_pixels: int | None) -> tuple[float, tuple[int, int]]:
    """(scale, working size) of a frame of ``size`` (see ``working_scale``)."""
    scale = working_scale(size, work_pixels)
    if scale == 1.0:
        return scale, tuple(size)
    return scale, (max(2, round(size[0] * scale)), max(2, round(size[1] * scale)))


def _start(source, depth, tracker, detector, seed, work_pixels, max_frames=None):
    """The opened video, its working scale and size, a tracker and a measurer at that size."""
    video = open_video(source, depth, max_frames=max_frames)
    scale, work = working_size(video.size, work_pixels)
    return video, scale, work, MultiTracker(work, tracker, seed, depth=video.has_depth), Measurer(work, detector)


@contextmanager
def single_threaded():
    """One thread for BLAS/OpenMP (and torch, when it is loaded) while a pipeline runs: its
    batches are small (a few hand patches, a few hundred histograms, one frame's arrays), and on
    a busy machine thread hand-offs cost several times the work (measured on the 2-core machine
    at load 9: the lab's grasp CNN on 16 patches 111 ms CPU with the default threads, 13 ms with
    one; the colour kNN on 300 histograms 103 ms against 6.5 ms)."""
    from threadpoolctl import threadpool_limits
    torch = sys.modules.get("torch")
    before = torch.get_num_threads() if torch is not None else None
    if torch is not None:
        torch.set_num_threads(1)
    try:
        with threadpool_limits(1):
            yield
    finally:
        if torch is not None:
            torch.set_num_threads(before)


def scaled_frame(frame: Frame, scale: float) -> Frame:
    """``frame`` resized by ``scale`` (INTER_AREA; its depth INTER_NEAREST); itself when ``scale`` is 1."""
    if scale == 1.0:
        return frame
    h, w = frame.image.shape[:2]
    size = (max(2, round(w * scale)), max(2, round(h * scale)))
    img = cv2.resize(frame.image, size, interpolation=cv2.INTER_AREA)
    depth = None if frame.depth is None else cv2.resize(frame.depth, size, interpolation=cv2.INTER_NEAREST)
    return Frame(frame.index, img, depth, frame.time)


def _scaled_mask(mask, size):
    if mask is None or mask.shape[::-1] == size:
        return mask
    return cv2.resize(mask.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST).astype(bool)


class Progress:
    """A one-line progress report on ``stream`` (stderr) — only when it is a terminal, unless
    ``force``: the stage, frames read / announced, frames per second (wall and process CPU),
    what was found and, when the frame count is known, the estimated time left."""

    def __init__(self, total: int | None, label: str, force: bool = False, stream=None, every: float = 0.5):
        self.stream = stream or sys.stderr
        self.on = force or bool(getattr(self.stream, "isatty", lambda: False)())
        self.total, self.label, self.every = total, label, every
        self.t0, self.c0, self.last = time.perf_counter(), time.process_time(), 0.0
        self.n, self.stage, self._width = 0, None, 0

    def update(self, n: int, found: int = 0, stage: str | None = None) -> None:
        self.n = n
        self.stage = stage if stage is not None else self.stage
        now = time.perf_counter()
        if not self.on or now - self.last < self.every:
            return
        self.last = now
        self._write(self._line(found))

    def restart(self) -> None:
        """Start the clocks now (after a set-up step, so rates and time left count frames only)."""
        self.t0, self.c0 = time.perf_counter(), time.process_time()

    def say(self, stage: str) -> None:
        """Show ``stage`` now (a step with no frames, e.g. loading models)."""
        self.stage = stage
        if self.on:
            self._write(f"{self.label}: {stage}")

    def _write(self, line: str) -> None:
        pad = max(0, self._width - len(line))
        self._width = len(line)
        self.stream.write("\r" + line + " " * pad)
        self.stream.flush()

    def _line(self, found: int) -> str:
        wall, cpu = time.perf_counter() - self.t0, time.process_time() - self.c0
        rate = self.n / max(wall, 1e-9)
        of = f"/{self.total}" if self.total else ""
        eta = ""
        if self.total and self.n and self.n < self.total:
            left = (self.total - self.n) / rate
            eta = f", ETA {int(left // 60)}:{int(left % 60):02d}"
        stage = f"{self.stage}, " if self.stage else ""
        return (f"{self.label}: {stage}frame {self.n}{of}, {found} found, {rate:.1f} fps "
                f"({self.n / max(cpu, 1e-9):.1f} per CPU second){eta}")

    def done(self, found: int = 0, stage: str = "done") -> None:
        """The last state of the line, ``stage`` (``done``; ``stopped`` for a stopped run), ended
        with a newline."""
        if self.on:
            self.stage = stage
            self._write(self._line(found))
            self.stream.write("\n")
            self.stream.flush()


class ConsequenceStream:
    """The streaming pipeline one frame at a time, for a caller that reads the video itself (the
    lab pipeline): ``step(frame)`` takes a frame already at ``work`` size (``scaled_frame``) and
    returns the consequences settled by it; ``finish()`` the rest. ``on_frame(track_frame,
    image)`` is called for every frame."""

    def __init__(self, work: tuple[int, int], tracker: TrackerConfig = TrackerConfig(),
                 detector: DetectorConfig = DetectorConfig(), seed: int = 0, depth: bool = False,
                 on_frame: Callable | None = None):
        self.work, self.config = work, tracker
        self.tracker = MultiTracker(work, tracker, seed, depth=depth)
        self.measurer, self.decider = Measurer(work, detector), OnlineDecider(detector)
        self.on_frame = on_frame
        self._ctx = None
        self.frames = 0
        self.measures = None      # the last frame's FrameMeasures

    @property
    def delay(self) -> int:
        """Frames after its end by which a consequence is settled (reported at the latest)."""
        return self.decider.settle + self.decider.every

    def step(self, small: Frame, hand_mask=None) -> list[Consequence]:
        self._ctx = make_context(small, self.config, self._ctx, _scaled_mask(hand_mask, self.work))
        tf = self.tracker.step(self._ctx)
        if self.on_frame is not None:
            self.on_frame(tf, small.image)
        self.frames += 1
        self.measures = self.measurer.add(tf)
        return self.decider.add(self.measures)

    def finish(self) -> list[Consequence]:
        return self.decider.finish()

    @property
    def churn(self) -> float:
        """``OnlineDecider.churn`` now."""
        return self.decider.churn


def stream_consequences(source, depth=None, tracker: TrackerConfig = TrackerConfig(),
                        detector: DetectorConfig = DetectorConfig(), seed: int = 0, hands=None,
                        work_pixels: int | None = WORK_PIXELS, progress: bool = False,
                        on_frame: Callable | None = None, stats: dict | None = None,
                        calibration=None, min_confidence: float = 0.0, max_frames: int | None = None,
                        debug_dir=None) -> Iterator[Consequence]:
    """Consequences of ``source`` (any ``open_video`` source) in the order they are settled.
    ``hands``: optional per-frame hand masks (video size). ``on_frame(track_frame, image)`` is
    called for every frame (the image at working resolution). ``stats`` (a dict) receives
    ``frames``, ``size``, ``work_size``, ``scale``, ``fps``, ``cpu_seconds`` and ``wall_seconds``,
    and ``churn`` and ``border``: the tracker's churn (``OnlineDecider.churn``) when each
    consequence was settled, whether one of its segments touched the frame's border
    (``detector.touches_border``) and ``border_load`` (``OnlineDecider.border_load``), in the order
    yielded. ``calibration`` (a ``ConsequenceCalibration``): yield calibrated scores (with the
    churn, border flag and border load) and leave out those under ``min_confidence`` (an
    abstention: ``stats["abstained"]`` gets them, with their calibrated score). ``max_frames``:
    read only the first N frames. ``debug_dir``: once the video is read, write the overlays and
    the measures timeline of what was yielded there (``debug.write_debug``); it changes nothing
    of what is yielded (the same calibration, per window). A stop (``KeyboardInterrupt``: Ctrl-C,
    SIGTERM as ``reasoner.cli.Stopped``) gets the note "consequences: at frame N of M" and ends
    the progress line with the stage ``stopped``."""
    cpu0, wall0 = time.process_time(), time.perf_counter()
    video = open_video(source, depth, max_frames=max_frames)
    scale, work = working_size(video.size, work_pixels)
    hand_iter = iter(hands) if hands is not None else None
    bar = Progress(video.frame_count, "consequences", force=progress)
    found, stopped, yielded = 0, False, []
    kept, images, ms = [], [], []
    if debug_dir is not None:
        user_on_frame = on_frame

        def on_frame(tf, image):
            kept.append(tf)
            images.append(image)
            if user_on_frame is not None:
                user_on_frame(tf, image)
    cs = ConsequenceStream(work, tracker, detector, seed, depth=video.has_depth, on_frame=on_frame)
    churns = stats.setdefault("churn", []) if stats is not None else []
    abstained = stats.setdefault("abstained", []) if stats is not None else []
    borders = stats.setdefault("border", []) if stats is not None else []
    loads = stats.setdefault("border_load", []) if stats is not None else []

    def out(settled):
        nonlocal found
        for c in settled:
            churn, border, load = cs.churn, cs.decider.touches_border(c), cs.decider.border_load
            if calibration is not None:
                p = float(calibration(c.kind.value, c.score, c.end - c.start, churn, border, load))
                if p < min_confidence:
                    abstained.append(Consequence(kind=c.kind, objects=c.objects, start=c.start, end=c.end, score=p))
                    continue
                c = Consequence(kind=c.kind, objects=c.objects, start=c.start, end=c.end, score=p)
            found += 1
            churns.append(churn)
            borders.append(border)
            loads.append(load)
            if debug_dir is not None:
                yielded.append(c)
            yield c
    try:
        with single_threaded():
            try:
                for frame in video:
                    hmask = next(hand_iter, None) if hand_iter is not None else None
                    yield from out(cs.step(scaled_frame(frame, scale), hmask))
                    if debug_dir is not None:
                        ms.append(cs.measures)
                    bar.update(cs.frames, found)
            except TruncatedVideoError:
                yield from out(cs.finish())      # what the frames read show, then the error
                raise
            except KeyboardInterrupt as exc:     # Ctrl-C or SIGTERM (reasoner.cli.Stopped)
                stopped = True
                exc.add_note(f"consequences: at frame {cs.frames}"
                             + (f" of {video.frame_count}" if video.frame_count else ""))
                raise
            yield from out(cs.finish())
        if debug_dir is not None:
            from .debug import write_debug
            write_debug(Path(debug_dir), images, PipelineResult(
                tuple(sorted(yielded, key=lambda c: c.start)), tuple(ms), work, cs.frames, video.fps,
                track_frames=tuple(kept)), detector)
    finally:
        bar.done(found, stage="stopped" if stopped else "done")
        if stats is not None:
            stats.update(frames=cs.frames, size=video.size, work_size=work, scale=scale, fps=video.fps,
                         cpu_seconds=time.process_time() - cpu0, wall_seconds=time.perf_counter() - wall0)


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
                 keep_frames: bool = False, debug_dir=None, work_pixels: int | None = None,
                 max_frames: int | None = None) -> PipelineResult:
    """Run the pipeline on any ``open_video`` source. ``hands``: optional per-frame hand masks.
    ``debug_dir``: write overlays and the measures timeline there (implies keeping frames).
    ``work_pixels``: downscale larger frames to about this many pixels (None: native; the
    tracker's masks are then at the working size)."""
    cpu0 = time.process_time()
    video, scale, work, mt, measurer = _start(source, depth, tracker, detector, seed, work_pixels, max_frames)
    hand_iter = iter(hands) if hands is not None else None
    t_frame = t_track = t_vsg = 0.0
    ctx = None
    kept, images, ms = [], [], []
    keep = keep_frames or debug_dir is not None
    for frame in video:
        t0 = time.perf_counter()
        small = scaled_frame(frame, scale)
        hmask = next(hand_iter, None) if hand_iter is not None else None
        ctx = make_context(small, tracker, ctx, _scaled_mask(hmask, work))
        t1 = time.perf_counter()
        tf = mt.step(ctx)
        t2 = time.perf_counter()
        ms.append(measurer.add(tf))
        t_frame += t1 - t0
        t_track += t2 - t1
        t_vsg += time.perf_counter() - t2
        if keep:
            kept.append(tf)
            if debug_dir is not None:
                images.append(small.image)
    t1 = time.perf_counter()
    found = decide(ms, detector)
    t2 = time.perf_counter()
    result = PipelineResult(tuple(found), tuple(ms), work, len(ms), video.fps,
                            {"frame": t_frame, "track": t_track, "vsg": t_vsg, "decide": t2 - t1},
                            tuple(kept), time.process_time() - cpu0)
    if debug_dir is not None:
        from .debug import write_debug
        write_debug(Path(debug_dir), images, result, detector)
    return result


def detect_consequences(source, depth=None, **options) -> list[Consequence]:
    """The consequences of a video, sorted by start frame (see ``run_pipeline`` for options)."""
    return list(run_pipeline(source, depth, **options).consequences)

