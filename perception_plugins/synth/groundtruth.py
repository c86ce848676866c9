"""Ground truth of a rendered scene: events, triplets, per-frame object and hand boxes.

Written beside the video as JSON (``GroundTruth.to_json`` / ``load_ground_truth``). Boxes are
``(x0, y0, x1, y1)`` pixel rectangles, ``None`` while the thing is not visible.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from reasoner.errors import PerceptionError
from reasoner.fileio import atomic_write, read_text
from reasoner.observations import Consequence, ConsequenceKind, Triplet
from reasoner.streams import load_json

__all__ = ["Event", "HandTruth", "GroundTruth", "load_ground_truth"]

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class Event:
    """A consequence that happens in the scene over frames ``start..end`` (inclusive)."""
    kind: str
    objects: tuple[str, ...]
    start: int
    end: int

    def __post_init__(self):
        if self.kind not in ConsequenceKind.__members__:
            raise PerceptionError(f"unknown consequence kind {self.kind!r}")
        if self.end < self.start:
            raise PerceptionError(f"event {self.kind} ends ({self.end}) before it starts ({self.start})")

    def to_consequence(self) -> Consequence:
        return Consequence(kind=self.kind, objects=self.objects, start=self.start, end=self.end)


@dataclass(frozen=True)
class HandTruth:
    """One hand over time: its box, its image grasp type and the object it holds, per frame."""
    boxes: tuple[Box | None, ...]
    grasps: tuple[str, ...]
    holding: tuple[str | None, ...]


@dataclass(frozen=True)
class GroundTruth:
    """Everything the generator knows about a rendered scene."""
    kind: str
    seed: int
    size: tuple[int, int]
    fps: float
    frames: int
    events: tuple[Event, ...]
    objects: dict = field(hash=False)           # name -> tuple of boxes per frame
    hands: dict = field(hash=False)             # "LeftHand"/"RightHand" -> HandTruth
    triplets: tuple[Triplet, ...] = ()
    video: str | None = None
    masks: str | None = None                    # .npz file with per-object masks, if written

    def events_of(self, kind: str) -> list[Event]:
        return [e for e in self.events if e.kind == kind]

    def to_dict(self) -> dict:
        return {
            "kind": self.kind, "seed": self.seed, "size": list(self.size), "fps": self.fps,
            "frames": self.frames, "video": self.video, "masks": self.masks,
            "events": [{"kind": e.kind, "objects": list(e.objects), "start": e.start, "end": e.end}
                       for e in self.events],
            "triplets": [json.loads(t.model_dump_json(exclude_none=True)) for t in self.triplets],
            "objects": {n: [list(b) if b else None for b in boxes] for n, boxes in sorted(self.objects.items())},
            "hands": {n: {"boxes": [list(b) if b else None for b in h.boxes], "grasps": list(h.grasps),
                          "holding": list(h.holding)} for n, h in sorted(self.hands.items())},
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1) + "\n"

    def write(self, path) -> Path:
        return atomic_write(path, self.to_json())

    @classmethod
    def from_dict(cls, d: dict, source: str = "<ground truth>") -> "GroundTruth":
        try:
            box = lambda b: tuple(int(v) for v in b) if b else None  # noqa: E731
            return cls(
                kind=str(d["kind"]), seed=int(d["seed"]), size=tuple(int(v) for v in d["size"]),
                fps=float(d["fps"]), frames=int(d["frames"]),
                events=tuple(Event(e["kind"], tuple(e["objects"]), int(e["start"]), int(e["end"]))
                             for e in d["events"]),
                objects={n: tuple(box(b) for b in bs) for n, bs in d.get("objects", {}).items()},
                hands={n: HandTruth(tuple(box(b) for b in h["boxes"]), tuple(h["grasps"]), tuple(h["holding"]))
                       for n, h in d.get("hands", {}).items()},
                triplets=tuple(Triplet.model_validate(t) for t in d.get("triplets", [])),
                video=d.get("video"), masks=d.get("masks"))
        except PerceptionError as exc:
            raise PerceptionError(exc.message, source=source) from None
        except (KeyError, TypeError, ValueError) as exc:
            raise PerceptionError(f"malformed ground truth: {type(exc).__name__}: {exc}", source=source) from None


def load_ground_truth(path) -> GroundTruth:
    """Read a ground-truth JSON file written by the generator."""
    text = read_text(path)
    data = load_json(text, str(path), error=PerceptionError, what="not JSON")
    if not isinstance(data, dict):
        raise PerceptionError("ground truth must be a JSON object", source=str(path))
    return GroundTruth.from_dict(data, source=str(path))
