"""Assembly of the lab pipeline's evidence into one time-ordered Triplet stream (SPEC §2, §8):
hand events (Grasp/Ungrasp with the associated object), tool actions recognised from
trajectories, and consequence events (ASSEMBLE makes ``o1 Assemble o2``: it has no distinctive
trajectory), each constructive tool action followed by its destructive partner (``FinishedCut``)
from the MACFG action table. Also the triplet scoring used for the headline figure."""
from __future__ import annotations

from dataclasses import dataclass

from reasoner.macfg import default_action_table
from reasoner.observations import Consequence, ConsequenceKind, Hand, Triplet


@dataclass(frozen=True)
class HandEventObs:
    hand: Hand
    kind: str            # Grasp | Ungrasp
    obj: str
    frame: int
    confidence: float = 1.0


@dataclass(frozen=True)
class ToolAction:
    tool: str
    action: str
    patient: str
    start: int
    end: int
    confidence: float = 1.0


# order within one frame: grasps, then tool actions, then their ends, then releases
_RANK = {"Grasp": 0, "action": 1, "destructive": 2, "Ungrasp": 3}


def assemble_triplets(hand_events, tool_actions, consequences=(), table=None) -> list[Triplet]:
    """The merged stream, sorted by frame (ties: Grasp, action, destructive partner, Ungrasp)."""
    table = table or default_action_table()
    items = []
    for e in hand_events:
        items.append(((e.frame, _RANK[e.kind]), Triplet(subject=e.hand.value, action=e.kind, patient=e.obj,
                                                        start=e.frame, end=e.frame, confidence=e.confidence)))
    actions = list(tool_actions)
    for c in consequences:
        if isinstance(c, Consequence) and c.kind == ConsequenceKind.ASSEMBLE and len(c.objects) >= 2:
            actions.append(ToolAction(c.objects[0], "Assemble", c.objects[1], c.start or 0,
                                      c.end if c.end is not None else (c.start or 0), c.score))
    for a in actions:
        items.append(((a.start, _RANK["action"]), Triplet(subject=a.tool, action=a.action, patient=a.patient,
                                                          start=a.start, end=a.end, confidence=a.confidence)))
        partner = table.destructive_of(a.action)
        if partner is not None:
            items.append(((a.end, _RANK["destructive"]), Triplet(subject=a.tool, action=partner, patient=a.patient,
                                                                 start=a.end, end=a.end, confidence=a.confidence)))
    items.sort(key=lambda kv: kv[0])
    return [t for _, t in items]


def with_destructive_partners(truth, table=None) -> list[Triplet]:
    """Ground truth plus the destructive partner of every tool action at its end frame (the
    generators list ``Knife Cut Cucumber`` with a span; the stream also says when it ended)."""
    table = table or default_action_table()
    out = list(truth)
    names = {(t.subject, t.action, t.patient) for t in truth}
    for t in truth:
        partner = table.destructive_of(t.action) if not t.subject_is_hand else None
        if partner and (t.subject, partner, t.patient) not in names:
            end = t.end if t.end is not None else t.start
            out.append(Triplet(subject=t.subject, action=partner, patient=t.patient, start=end, end=end))
    return sorted(out, key=lambda t: (t.start or 0))


@dataclass(frozen=True)
class TripletScore:
    correct: int
    detected: int
    truth: int

    @property
    def precision(self) -> float:
        return self.correct / self.detected if self.detected else 0.0

    @property
    def recall(self) -> float:
        return self.correct / self.truth if self.truth else 0.0


def _close(d: Triplet, t: Triplet, tolerance: int) -> bool:
    ds, de = d.start or 0, d.end if d.end is not None else (d.start or 0)
    ts, te = t.start or 0, t.end if t.end is not None else (t.start or 0)
    if de > ds and te > ts:                     # two spans: they must overlap
        return ds <= te and ts <= de
    return abs(ds - ts) <= tolerance


def score_triplets(detected, truth, tolerance: int = 15) -> TripletScore:
    """One-to-one matching (greedy by start difference): same subject, action and patient, and in
    time: two spanned triplets (Cut over frames s..e) must overlap, point triplets (Grasp,
    FinishedCut) must start within ``tolerance`` frames."""
    pairs = sorted((abs((d.start or 0) - (t.start or 0)), i, j) for i, d in enumerate(detected)
                   for j, t in enumerate(truth)
                   if (d.subject, d.action, d.patient) == (t.subject, t.action, t.patient)
                   and _close(d, t, tolerance))
    used_d, used_t = set(), set()
    for _, i, j in pairs:
        if i not in used_d and j not in used_t:
            used_d.add(i)
            used_t.add(j)
    return TripletScore(len(used_d), len(detected), len(truth))
