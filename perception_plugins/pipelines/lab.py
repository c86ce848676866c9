"""The ``lab`` perception plugin: a video of hands manipulating objects → a time-ordered Triplet
stream for the on-line MACFG parser (SPEC §2, §8), streamed while the video is read.

Per frame: both hands found by skin colour and tracked (CamShift), each hand patch classified by
the 6-type grasp CNN, every pixel labelled by the colour-kNN object models. Per hand: Grasp when
the (mode-filtered) grasp leaves rest, Ungrasp when it returns; the object is the one nearest
the palm (Euclidean, within ``reach`` palm radii) over the first frames of the grasp. Tool
actions: while two held objects touch, the one whose hand moves more is the tool; its hand's
track over the contact (judged on an object map restricted to the objects held so far; in
metres, from the palm radius ≈ 4.3 cm) is classified by the 30-d trajectory features; each
action gets its destructive partner at the end of contact. With the consequences package
(option ``consequences``: auto = when importable, on, off) its events, renamed to object names
by the colour kNN, confirm tool actions (a DIVIDE/DEFORM of the patient during the action keeps
confidence 1, else 0.7) and its ASSEMBLE events add ``o1 Assemble o2`` when they are not the
contact of a recognised tool action.

Streaming (``LabStream``): the video is read once; frames are downscaled to the working
resolution, and only a window of the last ``keep`` frames is held (the grasp decisions, the
object votes and the contact tests look back at most ``min_run`` + ``window`` + a CNN batch
frames). A triplet is yielded as soon as nothing later can come before it: the stream is
ordered by start frame (consequences, settled with their own delay, may rarely place an
``Assemble`` a little late).
"""
from __future__ import annotations

import warnings
from collections.abc import Iterator
from typing import Any

from reasoner.errors import PerceptionError

from ..cachedir import user_cache_dir
from ..lazy import lazy_exports
from ..video import open_video
from .worker import core_idle, worker_helps

# the analysis needs scikit-learn and SciPy (and the models torch): imported once the video is checked
__getattr__, __dir__ = lazy_exports(__name__, {name: f"{__package__}.labstream" for name in (
    "LabStream", "analyse", "tool_contact", "has_colour", "PALM_RADIUS_M")})

_OPTIONS = ("seed", "window", "min_run", "reach", "contact_px", "min_contact", "cache", "models", "consequences",
            "work_pixels", "progress", "workers", "frames")
_WORKER_FRAMES = 60       # videos announcing fewer frames keep the consequence stream in this process
_MIN_SIDE = 32            # working frames with a smaller side cannot show a hand (see _check_input)

def _as_int(name, value, lo):
    try:   # a bool or a fraction (frames=2.5, read from the command line as JSON) is no whole number
        if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
            raise ValueError(value)
        v = int(value)
    except (TypeError, ValueError, OverflowError):
        raise PerceptionError(f"lab: option {name} must be an integer, got {value!r}") from None
    if v < lo:
        raise PerceptionError(f"lab: option {name} must be >= {lo}, got {v}")
    return v


def _as_float(name, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise PerceptionError(f"lab: option {name} must be a number, got {value!r}") from None
    if not v > 0:
        raise PerceptionError(f"lab: option {name} must be positive, got {v}")
    return v


class LabPipeline:
    """``mirror observe lab VIDEO``: Triplets from a lab video, streamed as they are found
    (options: seed, window, min_run, reach, contact_px, min_contact, cache = folder for the
    trained models, default ``$MIRROR_CACHE/lab`` or ``~/.cache/mirror/lab`` (``cache_folder``), models = trained
    ``training.LabModels`` to use instead (Python API only), consequences = auto/on/off, work_pixels = working resolution in pixels,
    0 = native, progress = a progress line on stderr even when it is not a terminal, workers =
    auto/0/1: the consequence stream in a second process, ``worker.ConsequenceWorker``; auto =
    when a core is idle and the video has 60 frames or more; the triplets are the same; frames = N:
    read only the first N frames, to try a long clip; the frames are streamed, memory stays as it
    is). With a
    worker, or when a core is idle, the video is decoded and scaled a few frames ahead in a
    reader thread (``video.read_ahead``)."""
    name = "lab"
    api_version = 1

    def observe(self, source: Any, **options: Any) -> Iterator[Any]:
        unknown = sorted(set(options) - set(_OPTIONS))
        if unknown:
            raise PerceptionError(f"lab: unknown options {', '.join(unknown)} (known: {', '.join(_OPTIONS)})")
        seed = _as_int("seed", options.get("seed", 0), 0)
        params = {"window": _as_int("window", options.get("window", 5), 1),
                  "min_run": _as_int("min_run", options.get("min_run", 8), 1),
                  "reach": _as_float("reach", options.get("reach", 3.0)),
                  "contact_px": _as_int("contact_px", options.get("contact_px", 3), 0),
                  "min_contact": _as_int("min_contact", options.get("min_contact", 3), 1)}
        mode = str(options.get("consequences", "auto"))
        if mode not in ("auto", "on", "off"):
            raise PerceptionError(f"lab: option consequences must be auto, on or off, got {mode!r}")
        work_pixels = options.get("work_pixels")
        work_pixels = None if work_pixels is None else _as_int("work_pixels", work_pixels, 0)
        progress = str(options.get("progress", "0")).lower() in ("1", "true", "yes", "on")
        workers = str(options.get("workers", "auto"))
        if workers not in ("auto", "0", "1"):
            raise PerceptionError(f"lab: option workers must be auto, 0 or 1, got {workers!r}")
        models = options.get("models")
        if models is not None and not all(hasattr(models, f) for f in ("grasp", "objects", "actions")):
            raise PerceptionError(f"lab: option models takes trained models (training.LabModels, from the Python "
                                  f"API), got {type(models).__name__} {models!r:.40}; from the command line, "
                                  "cache=FOLDER says where the trained models are kept")
        frames = options.get("frames")
        frames = None if frames is None else _as_int("frames", frames, 1)
        video = open_video(source, max_frames=frames)   # checked before any model, scikit-learn or SciPy is loaded
        from ..consequences.pipeline import WORK_PIXELS, Progress, working_size
        from .confidence import naming_calibration
        from .labstream import LabStream, consequence_stream, run
        from .worker import ConsequenceWorker
        scale, work = working_size(video.size, WORK_PIXELS if work_pixels is None else work_pixels)
        _check_size(work)
        # a second process tracks the objects (most of the work) on another core, when one is
        # idle and the video long enough to repay its start-up (worker_helps)
        worker = workers == "1" or (workers == "auto" and worker_helps(video.frame_count, _WORKER_FRAMES))
        bar = Progress(video.frame_count, "lab", force=progress)
        bar.say("loading models")
        stream = consequence_stream(work, mode != "off", mode == "on", worker=worker)
        try:
            from .training import default_lab_models
            models = models or default_lab_models(seed, cache=cache_folder(options, "lab"))
            if isinstance(stream, ConsequenceWorker):
                stream.configure(models, naming_calibration())
            lab = LabStream(models, consequences=stream, **params)
            yield from run(lab, video, scale, bar, workers == "1" or (workers == "auto" and core_idle()))
        finally:
            if stream is not None and hasattr(stream, "close"):
                stream.close()
            # what the benchmark adds to this process's figures: the child's CPU and peak memory
            self.last_run = {"worker": isinstance(stream, ConsequenceWorker),
                             "worker_cpu": float(getattr(stream, "cpu", 0.0) or 0.0),
                             "worker_rss_mb": float(getattr(stream, "rss_mb", 0.0) or 0.0)}


def cache_folder(options: dict, part: str) -> str:
    """The folder the trained default models of ``part`` are kept in: the ``cache`` option when it
    is given (not empty), else the project's one rule, ``perception_plugins.cachedir.user_cache_dir``
    (``$MIRROR_CACHE/<part>`` or ``~/.cache/mirror/<part>``). Before this rule the lab and web
    models went to ``$MIRROR_CACHE`` itself or ``.mirror-cache`` in the working directory; a cache
    left there is not read: the models are trained again once (about a minute) into the new place."""
    given = options.get("cache")
    return str(given) if given not in (None, "") else str(user_cache_dir(part))


def _check_size(work: tuple[int, int]) -> None:
    """A warning when the working frames are too small to show a hand: the lab finds a hand as a
    skin region of 80 pixels or more (``HandTracker``) and reads its grasp from a 32×32 patch."""
    if min(work) < _MIN_SIDE:
        warnings.warn(f"lab: frames are {work[0]}×{work[1]} pixels, too small to show a hand (a skin region of "
                      f"80 pixels or more, its grasp read from a {_MIN_SIDE}×{_MIN_SIDE} patch): expect no triplets",
                      stacklevel=3)

