"""Motion patterns per action, read from ``data/motions.json`` (data per action, not code).

``expand`` turns a pattern into concrete waypoints of the tool's reference point: positions in
the torso frame, the tool's tilt and roll, and the events at each waypoint.
"""
from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reasoner.errors import ExecutionError
from reasoner.fileio import read_text

MOTIONS_PATH = Path(__file__).parent / "data" / "motions.json"
POINTS = ("working", "bottom")
EVENTS = ("attach", "detach", "release")


@dataclass(frozen=True)
class Waypoint:
    position: tuple[float, float, float]   # reference point, torso frame
    tilt: float = 0.0                      # rad, about the tool's horizontal cross axis
    roll: float = 0.0                      # rad, about the tool's heading
    event: str | None = None
    free: bool = False                     # after a release: the gripper moves without the tool


@dataclass(frozen=True)
class Motion:
    name: str
    point: str
    consequence: str
    steps: tuple  # the raw step dicts, validated


@dataclass(frozen=True)
class MotionLibrary:
    motions: dict
    aliases: dict

    def get(self, action: str) -> Motion | None:
        """The pattern of an action (names and aliases match case-insensitively and ignoring
        underscores, so the lexicon's ``Put_on_top`` finds the alias ``PutOnTop``)."""
        def fold(name: str) -> str:
            return name.replace("_", "").lower()
        by_fold = {fold(k): v for k, v in self.motions.items()}
        alias = {fold(k): v for k, v in self.aliases.items()}
        key = fold(action)
        key = fold(alias[key]) if key in alias else key
        return by_fold.get(key)

    @property
    def actions(self) -> tuple[str, ...]:
        return tuple(sorted(self.motions))


def _check_step(step, where: str) -> None:
    if not isinstance(step, dict):
        raise ExecutionError(f"{where}: a step is an object")
    unknown = set(step) - {"to", "r", "tilt", "roll", "circle", "repeat", "steps", "event", "free"}
    if unknown:
        raise ExecutionError(f"{where}: unknown step keys {sorted(unknown)}")
    for key in ("to", "r"):
        v = step.get(key)
        if v is not None and (not isinstance(v, list) or len(v) != 3
                              or not all(isinstance(x, (int, float)) for x in v)):
            raise ExecutionError(f"{where}: {key!r} must be three numbers")
    if step.get("event") is not None and step["event"] not in EVENTS:
        raise ExecutionError(f"{where}: unknown event {step['event']!r} (known: {', '.join(EVENTS)})")
    if "repeat" in step:
        if not isinstance(step["repeat"], int) or not 1 <= step["repeat"] <= 50:
            raise ExecutionError(f"{where}: 'repeat' must be an integer 1..50")
        for i, s in enumerate(step.get("steps") or []):
            _check_step(s, f"{where}.steps[{i}]")
    if "circle" in step:
        c = step["circle"]
        if not isinstance(c, dict) or not isinstance(c.get("points", 8), int) or c.get("points", 8) < 3:
            raise ExecutionError(f"{where}: 'circle' needs r, z_r, turns, points (>= 3)")


def library_from_dict(data: dict, source: str = "<motions>") -> MotionLibrary:
    if not isinstance(data, dict) or not isinstance(data.get("actions"), dict):
        raise ExecutionError(f"{source}: expected an object with 'actions'")
    motions = {}
    for name, m in data["actions"].items():
        where = f"{source}: action {name}"
        if not isinstance(m, dict) or not isinstance(m.get("steps"), list) or not m["steps"]:
            raise ExecutionError(f"{where}: needs a non-empty 'steps' list")
        point = m.get("point", "working")
        if point not in POINTS:
            raise ExecutionError(f"{where}: unknown point {point!r} (known: {', '.join(POINTS)})")
        for i, s in enumerate(m["steps"]):
            _check_step(s, f"{where}.steps[{i}]")
        motions[name] = Motion(name, point, str(m.get("consequence", "")), tuple(m["steps"]))
    aliases = dict(data.get("aliases", {}))
    for alias, target in aliases.items():
        if target not in motions:
            raise ExecutionError(f"{source}: alias {alias!r} names unknown action {target!r}")
    return MotionLibrary(motions, aliases)


@functools.lru_cache(maxsize=4)
def load_motions(path: str | None = None) -> MotionLibrary:
    p = MOTIONS_PATH if path is None else Path(path)
    try:
        data = json.loads(read_text(p))
    except json.JSONDecodeError as exc:
        raise ExecutionError(f"not valid JSON: {exc.msg}", source=str(p), line=exc.lineno, column=exc.colno) from None
    return library_from_dict(data, str(p))


def flatten_steps(steps) -> list[dict]:
    out = []
    for s in steps:
        if "repeat" in s:
            inherited = {k: v for k, v in s.items() if k in ("tilt", "roll")}
            for _ in range(s["repeat"]):
                out.extend({**inherited, **x} for x in flatten_steps(s.get("steps") or []))
        elif "circle" in s:
            c = s["circle"]
            n, turns = int(c.get("points", 8)), float(c.get("turns", 1))
            total = max(1, int(round(n * turns)))
            for k in range(total + 1):
                a = 2 * math.pi * k / n
                out.append({**{k2: v for k2, v in s.items() if k2 != "circle"},
                            "r": [c.get("r", 0.5) * math.cos(a), c.get("r", 0.5) * math.sin(a), c.get("z_r", 0.0)],
                            "to": [0, 0, c.get("z", 0.0)]})
        else:
            out.append(s)
    return out


def expand(motion: Motion, top_centre: np.ndarray, heading: float, half_extent: float,
           height: float) -> tuple[Waypoint, ...]:
    """The pattern's waypoints for a patient whose top centre, horizontal half-extent and
    height are given, with the tool heading ``heading`` (rad)."""
    c, s = math.cos(heading), math.sin(heading)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    scale = np.array([half_extent, half_extent, height])
    out = []
    for step in flatten_steps(motion.steps):
        local = np.array(step.get("to", [0, 0, 0]), dtype=float) + scale * np.array(step.get("r", [0, 0, 0]), dtype=float)
        p = top_centre + R @ local
        out.append(Waypoint(tuple(float(v) for v in p), math.radians(step.get("tilt", 0.0)),
                            math.radians(step.get("roll", 0.0)), step.get("event"), bool(step.get("free", False))))
    return tuple(out)
