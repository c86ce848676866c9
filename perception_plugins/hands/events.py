"""Per-frame grasp labels → Grasp / Ungrasp events (SPEC §8: leaving Rest emits Grasp, returning
to Rest emits Ungrasp), with a 1-D mode filter against single-frame flicker."""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Hashable, Sequence


def mode_filter(labels: Sequence[Hashable | None], window: int) -> list:
    """Replace each label by the most frequent label in the centred window of ``window`` frames.
    None (unusable frames) is ignored in the vote and filled from its neighbours; ties keep the
    frame's own label when it is among the tied, else the label seen first in the window."""
    if window < 1:
        raise ValueError(f"mode filter window must be >= 1, got {window}")
    half = window // 2
    out = []
    n = len(labels)
    for i in range(n):
        votes = Counter(l for l in labels[max(0, i - half): i + half + 1] if l is not None)
        if not votes:
            out.append(out[-1] if out else None)
            continue
        best = max(votes.values())
        tied = [l for l in labels[max(0, i - half): i + half + 1] if l is not None and votes[l] == best]
        out.append(labels[i] if labels[i] in tied else tied[0])
    return out


@dataclass(frozen=True)
class HandEvent:
    """A grasp event of one hand at one frame; ``grasp`` is the type grasped into (or released)."""
    frame: int
    kind: str          # "Grasp" | "Ungrasp"
    grasp: Hashable


def grasp_events(labels: Sequence[Hashable | None], rest: Hashable | set, *, window: int = 5,
                 min_run: int = 5) -> list[HandEvent]:
    """Events from per-frame labels: ``Grasp`` at the first frame of a non-rest run after rest,
    ``Ungrasp`` at the first rest frame after a grasp; the event's type is the one held longest. ``rest`` is the rest label or a set of labels
    counting as rest. After the mode filter, a grasp/rest run shorter than ``min_run`` frames is
    ignored (hysteresis). A sequence that starts grasping emits Grasp at its first frame; one that
    ends grasping emits no Ungrasp (the grasp is still open). None frames are skipped."""
    rests = rest if isinstance(rest, (set, frozenset)) else {rest}
    smooth = mode_filter(labels, window)
    runs: list[list] = []          # [is_rest, first frame, length, label counts]
    for t, label in enumerate(smooth):
        if label is None:
            continue
        is_rest = label in rests
        if runs and runs[-1][0] == is_rest:
            runs[-1][2] += 1
            runs[-1][3][label] += 1
        else:
            runs.append([is_rest, t, 1, Counter([label])])
    events, holding = [], False
    for i, (is_rest, first, length, counts) in enumerate(runs):
        label = counts.most_common(1)[0][0]   # the type held longest in the run
        if length < min_run and 0 < i < len(runs) - 1:
            continue
        if not is_rest and not holding:
            events.append(HandEvent(first, "Grasp", label))
            holding = True
        elif is_rest and holding:
            events.append(HandEvent(first, "Ungrasp", events[-1].grasp))
            holding = False
    return events
