"""Per-frame grasp labels → Grasp / Ungrasp events (SPEC §8: leaving Rest emits Grasp, returning
to Rest emits Ungrasp), with a 1-D mode filter against single-frame flicker."""
from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass
from typing import Hashable, Sequence


def _mode_at(window_labels: Sequence, own) -> Hashable | None:
    """The mode filter's value for one frame: ``own`` its label, ``window_labels`` its window
    (None when the window holds no usable label)."""
    votes = Counter(l for l in window_labels if l is not None)
    if not votes:
        return None
    best = max(votes.values())
    tied = [l for l in window_labels if l is not None and votes[l] == best]
    return own if own in tied else tied[0]


def mode_filter(labels: Sequence[Hashable | None], window: int) -> list:
    """Replace each label by the most frequent label in the centred window of ``window`` frames.
    None (unusable frames) is ignored in the vote and filled from its neighbours; ties keep the
    frame's own label when it is among the tied, else the label seen first in the window."""
    if window < 1:
        raise ValueError(f"mode filter window must be >= 1, got {window}")
    half = window // 2
    out = []
    for i in range(len(labels)):
        v = _mode_at(labels[max(0, i - half): i + half + 1], labels[i])
        out.append(v if v is not None else (out[-1] if out else None))
    return out


@dataclass(frozen=True)
class HandEvent:
    """A grasp event of one hand at one frame; ``grasp`` is the type grasped into (or released)."""
    frame: int
    kind: str          # "Grasp" | "Ungrasp"
    grasp: Hashable


class GraspEventStream:
    """``grasp_events`` one label at a time: ``add(label)`` returns the events that no later
    label can change, ``finish()`` the rest; memory is the filter's window and the open run.

    A run (after the mode filter) is decided once it is ``min_run`` frames long (kept: the
    hysteresis cannot drop it) or once the next run has begun (a shorter run between two others
    is dropped); the first and the last run are always kept. With ``eager=False`` nothing is
    decided before ``finish`` (``grasp_events``: an event's type is then the one held longest
    over the whole run; eagerly, over the run as far as it was read when it was decided).
    ``frontier`` is the first frame a future event can fall on."""

    def __init__(self, rest: Hashable | set, *, window: int = 5, min_run: int = 5, eager: bool = True):
        if window < 1:
            raise ValueError(f"mode filter window must be >= 1, got {window}")
        self.rests = rest if isinstance(rest, (set, frozenset)) else {rest}
        self.half, self.min_run, self.eager = window // 2, min_run, eager
        self._raw: deque = deque(maxlen=2 * self.half + 1)   # labels i-half .. i+half
        self._n = 0                  # labels added
        self._next = 0               # the next frame to filter
        self._prev = None            # the last filtered label (fills a window with no usable label)
        self._runs: list[list] = []  # undecided runs: [is_rest, first frame, length, counts, index]
        self._cur: list | None = None  # the latest run (decided or not)
        self._count = 0              # runs begun so far
        self._holding = False
        self._held = None            # the type of the open grasp

    @property
    def frontier(self) -> int:
        return self._runs[0][1] if self._runs else self._next

    @property
    def holding(self) -> bool:
        """Whether the hand holds at ``frontier`` − 1 (the decided state)."""
        return self._holding

    def add(self, label: Hashable | None) -> list[HandEvent]:
        self._raw.append(label)
        self._n += 1
        out: list[HandEvent] = []
        while self._next + self.half < self._n:
            self._filter(self._next)
            out += self._decide(final=False)
        return out

    def finish(self) -> list[HandEvent]:
        while self._next < self._n:
            self._filter(self._next)
        return self._decide(final=True)

    def _filter(self, i: int) -> None:
        first = self._n - len(self._raw)                 # frame of self._raw[0]
        window = list(self._raw)[max(0, i - self.half) - first: i + self.half + 1 - first]
        v = _mode_at(window, self._raw[i - first])
        v = v if v is not None else self._prev
        self._prev = v
        self._next = i + 1
        if v is None:
            return
        is_rest = v in self.rests
        cur = self._cur
        if cur is not None and cur[0] == is_rest:
            cur[2] += 1
            cur[3][v] += 1
        else:
            self._cur = [is_rest, i, 1, Counter([v]), self._count]
            self._count += 1
            self._runs.append(self._cur)

    def _decide(self, final: bool) -> list[HandEvent]:
        out: list[HandEvent] = []
        while self._runs:
            is_rest, first, length, counts, index = run = self._runs[0]
            complete = run is not self._cur
            if not (complete or final or self.eager):
                break
            if index == 0 or length >= self.min_run:
                keep = True
            elif complete:
                keep = False            # a short run between two others (hysteresis)
            elif final:
                keep = True             # the last run
            else:
                break
            self._runs.pop(0)
            if not keep:
                continue
            label = counts.most_common(1)[0][0]   # the type held longest in the run
            if not is_rest and not self._holding:
                out.append(HandEvent(first, "Grasp", label))
                self._holding, self._held = True, label
            elif is_rest and self._holding:
                out.append(HandEvent(first, "Ungrasp", self._held))
                self._holding = False
        return out


def grasp_events(labels: Sequence[Hashable | None], rest: Hashable | set, *, window: int = 5,
                 min_run: int = 5) -> list[HandEvent]:
    """Events from per-frame labels: ``Grasp`` at the first frame of a non-rest run after rest,
    ``Ungrasp`` at the first rest frame after a grasp; the event's type is the one held longest. ``rest`` is the rest label or a set of labels
    counting as rest. After the mode filter, a grasp/rest run shorter than ``min_run`` frames is
    ignored (hysteresis). A sequence that starts grasping emits Grasp at its first frame; one that
    ends grasping emits no Ungrasp (the grasp is still open). None frames are skipped."""
    stream = GraspEventStream(rest, window=window, min_run=min_run, eager=False)
    events = [e for label in labels for e in stream.add(label)]
    return events + stream.finish()
