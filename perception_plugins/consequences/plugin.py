"""The ``consequences`` perception plugin: ``mirror observe consequences VIDEO [--option ...]``."""
from __future__ import annotations

from collections.abc import Iterator
from dataclasses import fields, replace
from typing import Any

from reasoner.errors import PerceptionError

from ..tracking import TrackerConfig
from .calibrate import consequence_calibration
from .detector import DetectorConfig, check_config
from .pipeline import WORK_PIXELS, stream_consequences

__all__ = ["ConsequencesPlugin", "parse_options"]


def _coerce(name: str, value: Any, default: Any) -> Any:
    if not isinstance(value, str):
        return value
    try:
        if isinstance(default, bool):
            if value.lower() in ("1", "true", "yes", "on"):
                return True
            if value.lower() in ("0", "false", "no", "off"):
                return False
            raise ValueError(value)
        if isinstance(default, int):
            return int(value)
        if isinstance(default, float):
            return float(value)
    except ValueError:
        what = {bool: "on or off", int: "a whole number", float: "a number"}[type(default)]
        raise PerceptionError(f"consequences: option {name}={value!r} is not {what}") from None
    return value


def _run_option(key: str, name: str, value: Any) -> Any:
    if name in ("seed", "work_pixels"):
        v = _coerce(key, value, 0)
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            raise PerceptionError(f"consequences: option {key}={value!r} must be a whole number >= 0")
        return v
    if name == "frames":
        v = value if isinstance(value, str) and not value.strip().isdigit() else _coerce(key, value, 0)
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise PerceptionError(f"consequences: option {key}={value!r} must be a whole number >= 1")
        return v
    if name in ("progress", "calibrated"):
        return _coerce(key, value, False)
    if name == "min_confidence":
        v = _coerce(key, value, 0.0)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
            raise PerceptionError(f"consequences: option {key}={value!r} must be a number from 0 to 1")
        return float(v)
    return value


_RUN = ("depth", "debug_dir", "frames", "seed", "work_pixels", "progress", "calibrated", "min_confidence")


def parse_options(options: dict) -> tuple[dict, TrackerConfig, DetectorConfig]:
    """Split ``options`` into pipeline arguments and tracker/detector settings (by field name;
    detector thresholds may be given as ``threshold_<kind>`` or by the kind's name)."""
    opts = dict(options)
    tracker, detector = TrackerConfig(), DetectorConfig()
    t_names = {f.name: getattr(tracker, f.name) for f in fields(TrackerConfig) if f.name not in ("cut", "depth_range", "torque_aspects")}
    d_names = {f.name: getattr(detector, f.name) for f in fields(DetectorConfig)}
    run = {}
    for key in list(opts):
        value = opts.pop(key)
        name = key.replace("-", "_")
        if name.startswith("threshold_"):
            name = name[len("threshold_"):].lower()
        if name in _RUN:
            run[name] = _run_option(key, name, value)
        elif name in d_names:
            detector = replace(detector, **{name: _coerce(key, value, d_names[name])})
        elif name in t_names:
            tracker = replace(tracker, **{name: _coerce(key, value, t_names[name])})
        else:
            known = ", ".join(list(_RUN) + sorted(d_names) + sorted(t_names))
            raise PerceptionError(f"consequences: unknown option {key!r} (known: {known})")
    return run, tracker, check_config(detector)


class ConsequencesPlugin:
    """Detects DIVIDE, ASSEMBLE, CREATE, CONSUME, TRANSFER and DEFORM in a video (SPEC §6).

    ``source``: a video file, an image folder or an iterable of frames. Options: ``depth`` (aligned
    depth: PNG folder or .npy), ``debug_dir`` (overlays and the measures timeline, written once the
    video is read; the consequences are the same as without it), ``frames`` (read only the first
    N frames, to try a long clip), ``seed``,
    ``flow`` (Farnebäck flow), ``work_pixels`` (frames larger than this are tracked downscaled;
    default 320×240, 0 = native), ``progress`` (a progress line on stderr even when it is not a
    terminal), any threshold (``divide``, ``assemble``, ``create``, ``consume``, ``transfer``,
    ``deform``) and other tracker/detector settings by name, ``calibrated`` (default on: the
    score is the calibrated probability that the consequence is right, ``calibrate.py``) and
    ``min_confidence`` (default 0.5: a consequence less likely than that is not reported — the
    detector abstains; 0 reports all). Consequences are yielded as soon as they are settled,
    while the video is read.
    """
    name = "consequences"
    api_version = 1

    def observe(self, source: Any, **options: Any) -> Iterator[Any]:
        run, tracker, detector = parse_options(options)
        work = run.get("work_pixels", WORK_PIXELS)
        if run.get("calibrated", True):
            cal, floor = consequence_calibration(), run.get("min_confidence", 0.5)
        elif "min_confidence" in run:
            raise PerceptionError("consequences: min_confidence needs calibrated scores (calibrated=on)")
        stats: dict = {}
        yield from stream_consequences(source, run.get("depth"), tracker=tracker, detector=detector,
                                       seed=run.get("seed", 0), work_pixels=work, progress=run.get("progress", False),
                                       calibration=cal if run.get("calibrated", True) else None,
                                       min_confidence=floor if run.get("calibrated", True) else 0.0, stats=stats,
                                       max_frames=run.get("frames"), debug_dir=run.get("debug_dir"))
        _say_abstained(stats.get("abstained", ()), floor if run.get("calibrated", True) else 0.0)
        _warn_short(stats.get("frames", 0), detector)


def _warn_short(frames: int, detector: DetectorConfig) -> None:
    """A warning (one line on stderr) for a video too short to show a consequence (as ``lab`` warns):
    a change must hold ``min_frames`` frames, seen against as many frames before it."""
    need = 2 * detector.min_frames
    if frames < need:
        import warnings
        warnings.warn(f"consequences: {frames} frame(s) read; a consequence is a change that must hold "
                      f"{detector.min_frames} frames (option min_frames) after as many without it, so nothing "
                      f"can be found in fewer than {need} (a single image is no video)", stacklevel=3)


def _say_abstained(abstained, floor: float) -> None:
    """A warning (one line on stderr) naming what the detector abstained on: not reported as events."""
    if not abstained:
        return
    import warnings
    shown = ", ".join(f"{c.kind.value}({','.join(c.objects)}) {c.start}-{c.end} p={c.score:.2f}" for c in abstained[:8])
    more = f" and {len(abstained) - 8} more" if len(abstained) > 8 else ""
    warnings.warn(f"consequences: abstained on {len(abstained)} detection(s) with calibrated probability under "
                  f"{floor:g} (unknown, not reported): {shown}{more}", stacklevel=2)
