"""The ``consequences`` perception plugin: ``mirror observe consequences VIDEO [--option ...]``."""
from __future__ import annotations

from dataclasses import fields, replace
from typing import Any, Iterator

from reasoner.errors import PerceptionError

from ..tracking import TrackerConfig
from .detector import DetectorConfig, check_config
from .pipeline import run_pipeline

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
        raise PerceptionError(f"consequences: option {name}={value!r} is not a {type(default).__name__}") from None
    return value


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
        if name in ("depth", "debug_dir", "seed"):
            run[name] = int(value) if name == "seed" else value
        elif name in d_names:
            detector = replace(detector, **{name: _coerce(key, value, d_names[name])})
        elif name in t_names:
            tracker = replace(tracker, **{name: _coerce(key, value, t_names[name])})
        else:
            known = ", ".join(["depth", "debug_dir", "seed"] + sorted(d_names) + sorted(t_names))
            raise PerceptionError(f"consequences: unknown option {key!r} (known: {known})")
    return run, tracker, check_config(detector)


class ConsequencesPlugin:
    """Detects DIVIDE, ASSEMBLE, CREATE, CONSUME, TRANSFER and DEFORM in a video (SPEC §6).

    ``source``: a video file, an image folder or an iterable of frames. Options: ``depth`` (aligned
    depth: PNG folder or .npy), ``debug_dir`` (overlays and the measures timeline), ``seed``,
    ``flow`` (Farnebäck flow), any threshold (``divide``, ``assemble``, ``create``, ``consume``,
    ``transfer``, ``deform``) and other tracker/detector settings by name. Consequences are
    yielded in order of their start frame once the video is read.
    """
    name = "consequences"
    api_version = 1

    def observe(self, source: Any, **options: Any) -> Iterator[Any]:
        run, tracker, detector = parse_options(options)
        result = run_pipeline(source, run.get("depth"), tracker=tracker, detector=detector,
                              seed=run.get("seed", 0), debug_dir=run.get("debug_dir"))
        yield from result.consequences
