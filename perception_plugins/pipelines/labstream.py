"""The lab's analysis (``LabStream``, ``analyse``) and the loop that feeds it a video (``run``):
the part of the ``lab`` plugin that needs scikit-learn and SciPy (colour kNN, trajectory SVM,
consequence detector), imported by ``lab.LabPipeline`` only once the video is checked, so a wrong
file is refused without loading them (see ``lab`` for the method)."""
from __future__ import annotations

import heapq
import warnings
from collections import Counter
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import (
    Consequence,
    ConsequenceKind,
    Hand,
    RobotGrasp,
    Triplet,
)

from ..consequences.calibrate import calibrated, consequence_calibration
from ..consequences.pipeline import (
    Progress,
    scaled_frame,
    single_threaded,
)
from ..hands.events import GraspEventStream
from ..hands.trajectory import trajectory_features
from ..hands.video_hands import HandTracker, hand_patch
from ..objects.colour_knn import nearest_object, object_map
from ..video import TruncatedVideoError, read_ahead
from .assembly import HandEventObs, ToolAction, assemble_triplets
from .confidence import grasp_calibration, grasp_name, grasp_regions, naming_calibration
from .worker import Consequences, ConsequenceWorker

if TYPE_CHECKING:     # the models (torch) are imported when they load, after the video is checked
    from .training import LabModels

PALM_RADIUS_M = 0.043   # half the palm breadth of a 19 cm hand (0.45 × 0.19 / 2)
_HANDS = (Hand.LEFT, Hand.RIGHT)
_GAP = 10                 # frames without contact that still continue a contact run
_HOLE = 1                 # frames without contact that still continue a stretch of contact
_VOTE_FRAMES = 5          # frames from a grasp's first over which its object is voted
_BATCH = 8                # hand patches classified together
_COLOUR_EVERY = 30        # frames between the checks that the video has colour at all


def _contact(omap, a: int, b: int, px: int) -> bool:
    ma = (omap == a).astype(np.uint8)
    if not ma.any():
        return False
    grown = cv2.dilate(ma, np.ones((2 * px + 1, 2 * px + 1), np.uint8)) > 0
    return bool((grown & (omap == b)).any())


def tool_contact(pair: set, tool: str, patient: str) -> bool:
    """Whether an ASSEMBLE of the objects ``pair`` is a tool action's contact: the tool and its
    patient, or one of them and an object the lab abstained from naming (``unknown_``: the
    tracker's segment of a tool the naming calibration did not trust, a knife's blade on the
    cucumber it cuts, or a part of the tool, its handle, tracked apart). The action's tool and
    patient are named from the hands' object votes, the consequence's objects from the
    tracker's views, so one object can carry a name in one and an abstention in the other."""
    if pair == {tool, patient}:
        return True
    rest = pair - {tool, patient}
    return len(pair) == 2 and len(rest) == 1 and next(iter(rest)).startswith("unknown_")


class _Hold:
    """One hand holding one object from ``start`` to ``end`` (None while held): the colour kNN's
    name ``obj`` (for the object maps) and the reported ``name`` with its probability ``p``."""
    __slots__ = ("end", "hand", "name", "obj", "p", "start")

    def __init__(self, hand, obj, name, p, start):
        self.hand, self.obj, self.name, self.p, self.start, self.end = hand, obj, name, p, start, None


class _Action:
    """A recognised tool action (``action``, in the colour kNN's names) between two holds."""
    __slots__ = ("action", "patient", "tool")

    def __init__(self, action: ToolAction, tool: _Hold, patient: _Hold):
        self.action, self.tool, self.patient = action, tool, patient

    def reported(self, factor: float) -> ToolAction:
        """As reported: the confidence ``factor`` times the naming probability of the less sure
        of its two objects (a low confidence where a grasp abstained from naming one: the
        trajectory, not the colour, says what the tool did)."""
        a = self.action
        return ToolAction(a.tool, a.action, a.patient, a.start, a.end,
                          float(factor * min(1.0, self.tool.p, self.patient.p)))


class LabStream:
    """The lab pipeline one frame at a time: ``step(image)`` (a frame at working resolution)
    returns the triplets that are settled, ``finish()`` the rest. ``consequences``: a
    ``ConsequenceStream`` fed the same frames, or a ``worker.ConsequenceWorker`` running one in
    a child process (or None)."""

    def __init__(self, models: LabModels, *, window: int = 5, min_run: int = 8, reach: float = 3.0,
                 contact_px: int = 3, min_contact: int = 3, consequences=None, calibration=None,
                 grasp_cal=None):
        self.models, self.reach, self.contact_px, self.min_contact = models, reach, contact_px, min_contact
        self.min_run = min_run
        self.cal = calibration or naming_calibration()         # tracked objects' names
        self.grasp_cal = grasp_cal or grasp_calibration()       # grasped objects' names
        self.grasp_evidence: list[tuple[int, Hand, Any]] = []   # (frame, hand, GraspEvidence) per grasp named
        self.classes = list(models.grasp.classes)
        self.rest_index = self.classes.index(RobotGrasp.REST.value) if RobotGrasp.REST.value in self.classes else None
        self.names = list(models.objects.classes)
        self.hands = HandTracker()
        self.events = {h: GraspEventStream({RobotGrasp.REST.value}, window=window, min_run=min_run) for h in _HANDS}
        self.tracks: dict[Hand, dict[int, Any]] = {h: {} for h in _HANDS}
        self.probs: dict[Hand, dict[int, np.ndarray]] = {h: {} for h in _HANDS}
        self.keep = max(64, 2 * (min_run + window + _BATCH) + _VOTE_FRAMES + 8)
        self.images: dict[int, np.ndarray] = {}
        self._maps: dict[tuple, np.ndarray] = {}
        self._patches: list[tuple[Hand, int, np.ndarray]] = []
        self._labelled = 0                                      # frames whose labels went to the events
        self._raw: dict[Hand, list] = {h: [] for h in _HANDS}   # decided events not yet turned into triplets
        self.current: dict[Hand, _Hold | None] = {h: None for h in _HANDS}
        self.holds: list[_Hold] = []
        self.in_scene: set[str] = set()
        self._checked = 0                                       # frames whose contacts are tested
        # (hold a, hold b) -> [first contact, last contact, this stretch from, lasting stretches from, to]
        self._runs: dict[tuple, list] = {}
        self._actions: list[ToolAction] = []                    # awaiting the consequences of their span
        self.actions: list[ToolAction] = []                     # every tool action reported
        self.consequence_cal = None
        if consequences is not None:
            self.consequence_cal = consequence_calibration()
            if not hasattr(consequences, "submit"):
                consequences = Consequences(consequences, models, self.cal)
        self.consequences = consequences
        self._named: list[Consequence] = []
        self.track_names: dict[str, tuple[str, float]] = {}     # tracked id -> a grasp's name of it
        self._merges: list[Consequence] = []
        self._heap: list = []
        self._seq = 0
        self.t = -1
        self.found = 0
        self.hand_frames = 0      # frames in which a hand was seen (said when nothing is found)
        self.grasps = 0           # grasp events, with or without an object in reach

    # ------------------------------------------------------------------ per frame
    def step(self, image: np.ndarray) -> list[Triplet]:
        self.t = t = self.t + 1
        self.images[t] = image
        self.images.pop(t - self.keep, None)
        for key in [k for k in self._maps if k[0] <= t - self.keep]:
            del self._maps[key]
        if self.consequences is not None:     # a worker tracks the objects while the hands are found
            self.consequences.submit(t, image)  # (its hand regions are the tracker's own: skin_hands)
        seen = False
        for hand, obs in self.hands.step(image, t).items():
            if obs is not None:
                seen = True
                self.tracks[hand][t] = obs
                self._patches.append((hand, t, hand_patch(image, obs, 32, skin_only=True)))
        self.hand_frames += seen
        if self.consequences is not None:
            self._consequences(*self.consequences.collect())
        if (t + 1) % _BATCH == 0:
            self._classify(t + 1)
        self._advance(final=False)
        return self._emit(self._safe())

    def finish(self) -> list[Triplet]:
        if self.t < 0:
            raise PerceptionError("lab: the video has no frames")
        self._classify(self.t + 1)
        if self.consequences is not None:
            self._consequences(*self.consequences.finish())
        for hand in _HANDS:
            self._raw[hand] += self.events[hand].finish()
        self._advance(final=True)
        return self._emit(None)

    def _classify(self, upto: int) -> None:
        """Grasp labels of the frames before ``upto`` (one CNN batch), fed to the event streams."""
        if self._patches:
            p = self.models.grasp.predict_proba(np.stack([x for _, _, x in self._patches]))
            for (hand, t, _), row in zip(self._patches, p):
                self.probs[hand][t] = row
            self._patches = []
        for t in range(self._labelled, upto):
            for hand in _HANDS:
                row = self.probs[hand].get(t)
                label = None if row is None else self.classes[int(np.argmax(row))]
                self._raw[hand] += self.events[hand].add(label)
        self._labelled = max(self._labelled, upto)

    def _omap(self, t: int, only=None) -> np.ndarray | None:
        key = (t, None if only is None else frozenset(only))
        if key not in self._maps:
            if t not in self.images:
                return None
            self._maps[key] = object_map(self.images[t], self.models.objects, only=only)
        return self._maps[key]

    # ------------------------------------------------------------------ hand events
    def _advance(self, final: bool) -> None:
        for hand in _HANDS:
            raw = self._raw[hand]
            while raw:
                e = raw[0]
                if e.kind == "Grasp" and not final and self.t < e.frame + _VOTE_FRAMES - 1:
                    break            # the votes need the grasp's first frames
                raw.pop(0)
                self._hand_event(hand, e)
        self._contacts(final)
        self._settle_actions(final)
        self._settle_merges(final)
        if self.t % 256 == 0 or final:
            self._prune()

    def _hand_event(self, hand: Hand, e) -> None:
        if e.kind == "Grasp":
            self.grasps += 1
            votes: Counter = Counter()
            views = []
            for t in range(e.frame, min(self.t + 1, e.frame + _VOTE_FRAMES)):
                o, omap = self.tracks[hand].get(t), self._omap(t)
                if o is not None and omap is not None:
                    views.append((self.images[t], omap, o))
                    name, _ = nearest_object(o.centre, omap, self.names, self.reach * o.radius)
                    if name:
                        votes[name] += 1
            if not votes:
                return       # a grasp with no object in reach: no triplet (documented)
            obj = votes.most_common(1)[0][0]
            agreement = votes[obj] / sum(votes.values())
            if self.tracks[hand].get(e.frame) is None:
                name, p = f"unknown_g{e.frame}_unseen", 0.0
            else:
                track = self._track_of(views, obj)
                name, p, evidence = grasp_name(views, obj, self.models, self._holding(hand, e.frame), self.grasp_cal,
                                               e.frame, track, agreement)
                self.grasp_evidence.append((e.frame, hand, evidence))
                if track is not None and not name.startswith("unknown_"):
                    self.track_names[track[0]] = (name, p)
            hold = _Hold(hand, obj, name, p, e.frame)
            self.current[hand] = hold
            self.holds.append(hold)
            self.in_scene.add(obj)
            # P is calibrated on all the evidence, the views' agreement included (it multiplied P before)
            self._push(e.frame, 0, assemble_triplets([HandEventObs(hand, "Grasp", name, e.frame, float(p))], [])[0])
        elif self.current[hand] is not None:
            hold = self.current[hand]
            hold.end = e.frame
            self.current[hand] = None
            self._push(e.frame, 3, assemble_triplets([HandEventObs(hand, "Ungrasp", hold.name, e.frame, float(hold.p))],
                                                     [])[0])

    def _track_of(self, views, obj: str):
        """(id, description) of the tracked object under the grasped region of ``views`` (the
        consequence stream's tracker), None without consequences or when none covers it."""
        if self.consequences is None:
            return None
        queries = [(frame, region) for _, region, frame in grasp_regions(views, obj, self.names)]
        return self.consequences.track_of(queries) if queries else None

    def _holding(self, hand: Hand, start: int) -> float:
        """The grasp CNN's mean probability that the hand is not at rest over the first ``min_run``
        frames of a grasp (1 when there is no Rest class)."""
        if self.rest_index is None:
            return 1.0
        rows = [self.probs[hand][t] for t in range(start, start + self.min_run) if t in self.probs[hand]]
        return float(np.mean([1.0 - r[self.rest_index] for r in rows])) if rows else 1.0

    def _frontier(self) -> int:
        """The first frame a hand event not yet turned into a triplet can fall on."""
        out = self._labelled
        for hand in _HANDS:
            out = min(out, self.events[hand].frontier)
            if self._raw[hand]:
                out = min(out, self._raw[hand][0].frame)
        return out

    # ------------------------------------------------------------------ tool actions
    def _contacts(self, final: bool) -> None:
        """Contact tests of the frames whose holds are decided (all of them when ``final``)."""
        upto = self.t + 1 if final else min(self._frontier(), self.t + 1)
        for t in range(self._checked, upto):
            active = [h for h in self.holds if h.start <= t and (h.end is None or t <= h.end)]
            for i, a in enumerate(active):
                for b in active[i + 1:]:
                    if a.hand == b.hand or a.obj == b.obj:
                        continue
                    left, right = (a, b) if a.hand == Hand.LEFT else (b, a)
                    omap = self._omap(t, self.in_scene)
                    if omap is not None and _contact(omap, self.names.index(left.obj), self.names.index(right.obj),
                                                     self.contact_px):
                        self._touch(left, right, t)
        self._checked = max(self._checked, upto)
        for (a, b), run in list(self._runs.items()):
            over = min(e if e is not None else np.inf for e in (a.end, b.end))
            if final or self._checked - 1 - run[1] > _GAP + 1 or self._checked - 1 >= over:
                self._close(a, b, run)

    def _touch(self, a: _Hold, b: _Hold, t: int) -> None:
        """The objects of holds ``a`` and ``b`` touch in frame ``t``: their contact run goes on
        (a new one after more than ``_GAP`` frames apart); a stretch of contact goes on over
        ``_HOLE`` frames apart at most and counts once it has lasted ``min_contact`` frames."""
        run = self._runs.get((a, b))
        if run is not None and t - run[1] > _GAP + 1:
            self._close(a, b, run)
            run = None
        if run is None:
            run = self._runs[(a, b)] = [t, t, t, None, None]
        elif t - run[1] > _HOLE + 1:
            run[2] = t                              # a new stretch of contact
        run[1] = t
        if t - run[2] + 1 >= self.min_contact:      # this stretch has lasted
            run[3] = run[2] if run[3] is None else run[3]
            run[4] = t

    def _close(self, a: _Hold, b: _Hold, run) -> None:
        """A contact run ends: its action spans its stretches of contact that lasted
        ``min_contact`` frames (a touch of a frame or two across a gap, as a knife put down
        beside the cut cucumber, neither starts nor prolongs it; none that lasted: no action)."""
        del self._runs[(a, b)]
        rs, re_ = run[3], run[4]
        if rs is None:
            return
        action = self._tool_action(a, b, rs, re_)
        if action is not None:
            self._actions.append(action)

    def _track_xy(self, hand, start, end):
        obs = [self.tracks[hand].get(t) for t in range(start, end + 1)]
        pts = [(o.centre if o is not None else (np.nan, np.nan)) for o in obs]
        radius = np.nanmedian([o.radius for o in obs if o is not None] or [np.nan])
        return np.asarray(pts, float), radius

    def _tool_action(self, a: _Hold, b: _Hold, rs: int, re_: int) -> ToolAction | None:
        """The action of the contact ``rs``..``re_`` between the objects of holds a (left hand) and b."""
        tr_a, ra = self._track_xy(a.hand, rs, re_)
        tr_b, rb = self._track_xy(b.hand, rs, re_)
        move = lambda tr: float(np.nansum(np.linalg.norm(np.diff(tr, axis=0), axis=1)))
        if move(tr_a) >= move(tr_b):
            tool, patient, tool_tr, other_tr, r = a, b, tr_a, tr_b, ra
        else:
            tool, patient, tool_tr, other_tr, r = b, a, tr_b, tr_a, rb
        if not np.isfinite(r) or r <= 0 or np.isfinite(tool_tr).all(axis=1).sum() < 2 \
                or np.isfinite(other_tr).all(axis=1).sum() < 2:
            return None
        m_per_px = PALM_RADIUS_M / r
        to_world = lambda tr: np.stack([tr[:, 0], -tr[:, 1]], axis=1) * m_per_px
        left, right = (to_world(tool_tr), to_world(other_tr)) if tool.hand == Hand.LEFT else \
            (to_world(other_tr), to_world(tool_tr))
        # the classifier was trained with the tool in the right hand: mirror a left-hand tool
        if tool.hand == Hand.LEFT:
            left, right = right * np.array([-1, 1]), left * np.array([-1, 1])
        action = self.models.actions.predict(trajectory_features(left, right))[0]
        return _Action(ToolAction(tool.obj, action, patient.obj, rs, re_), tool, patient)

    def _delay(self) -> int:
        return self.consequences.delay if self.consequences is not None else 0

    def _settle_actions(self, final: bool) -> None:
        """A tool action is reported once the consequences of its span are settled: a DIVIDE or
        DEFORM of its patient meanwhile keeps its confidence, none makes it 0.7 of it."""
        keep = []
        for x in self._actions:
            a = x.action
            if not final and self.t < a.end + self._delay():
                keep.append(x)
                continue
            confirmed = not self._named or any(
                a.patient in c.objects and c.start <= a.end and a.start <= c.end for c in self._named
                if c.kind.value in ("DIVIDE", "DEFORM"))
            self.actions.append(a)
            self._push_all(assemble_triplets([], [x.reported(1.0 if confirmed else 0.7)]))
        self._actions = keep

    # ------------------------------------------------------------------ consequences
    def _consequences(self, found, names, churn, border, border_load=None, lineage=None) -> None:
        """Consequences renamed to object names (``names``: ``object_names`` over the views so
        far, the colour kNN's calibrated majority, else ``unknown_<id>_<colour>_<shape>``), the
        score the calibrated probability (``consequences.calibrate``, capped by the tracker's
        ``churn``, the ``border`` flag and the ``border_load`` of each as ``mirror observe
        consequences`` caps it)
        times the naming confidence; a tracked object a grasp named (``track_names``) has the grasp's
        name where its own views abstain, and so has a track that continues it (``lineage``: the
        object lost and tracked again under a new id), else the name of the track it continues."""
        if not found:
            return
        # one object, one name: a tracked object the colour views abstain on but a grasp named
        # (its region over the grasp's first frames, ``track_of``) is that name; a track that
        # continues an earlier one (``ObjectViews.lineage``) is named as that one where its own
        # views abstain
        lineage = lineage or {}

        def one_name(o, v):
            if not v[0].startswith("unknown_"):
                return v
            root = lineage.get(o, o)
            for k in (o, root):
                if k in self.track_names:
                    return self.track_names[k]
            return names.get(root, v)
        names = {o: one_name(o, v) for o, v in names.items()}
        for c in calibrated(found, self.consequence_cal, churn=churn, border=border,
                            border_load=border_load):
            objs = tuple(dict.fromkeys(names[o][0] for o in c.objects if o in names))
            if not objs:
                continue
            conf = min([names[o][1] for o in c.objects if o in names] + [1.0])
            named = Consequence(kind=c.kind, objects=objs, start=c.start, end=c.end, score=float(c.score * conf))
            self._named.append(named)
            if named.kind == ConsequenceKind.ASSEMBLE and len(objs) >= 2:
                self._merges.append(named)

    def _settle_merges(self, final: bool) -> None:
        """An ASSEMBLE makes a triplet unless it is a tool action's contact (``tool_contact``)
        (decided once no contact run that could be one is open)."""
        keep = []
        for c in self._merges:
            pair = {c.objects[0], c.objects[1]}
            pending = self._checked <= c.end or any(tool_contact(pair, a.obj, b.obj) for a, b in self._runs) \
                or any(tool_contact(pair, x.action.tool, x.action.patient) for x in self._actions)
            if pending and not final:
                keep.append(c)
                continue
            if not any(tool_contact(pair, a.tool, a.patient) and c.start <= a.end and a.start <= c.end
                       for a in self.actions):
                self._push_all(assemble_triplets([], [], [c]))
        self._merges = keep

    # ------------------------------------------------------------------ output
    def _push_all(self, triplets: list[Triplet]) -> None:
        """A tool action's (or ASSEMBLE's) triplet and its destructive partner, in that order."""
        for rank, tr in enumerate(triplets, start=1):
            self._push(tr.start, rank, tr)

    def _push(self, frame: int, rank: int, triplet: Triplet) -> None:
        heapq.heappush(self._heap, (frame, rank, self._seq, triplet))
        self._seq += 1

    def _safe(self) -> int:
        """Every triplet still to come starts at this frame or later."""
        safe = min(self._frontier(), self._checked)
        safe = min([safe] + [r[0] for r in self._runs.values()] + [x.action.start for x in self._actions]
                   + [c.start for c in self._merges])
        if self.consequences is not None:   # an ASSEMBLE settles its delay after its end
            safe = min(safe, self.t - 2 * self._delay())
        return safe

    def _emit(self, safe: int | None) -> list[Triplet]:
        out = []
        while self._heap and (safe is None or self._heap[0][0] < safe):
            out.append(heapq.heappop(self._heap)[3])
        self.found += len(out)
        return out

    def _prune(self) -> None:
        """Forget per-frame hand data no later decision can look at."""
        opened = [h.start for h in self.current.values() if h is not None] + [r[0] for r in self._runs.values()]
        horizon = min([self._frontier(), self._checked] + opened) - self.keep
        for hand in _HANDS:
            for d in (self.tracks[hand], self.probs[hand]):
                for t in [t for t in d if t < horizon]:
                    del d[t]


def analyse(frames, models: LabModels, *, consequences: bool = False, **params) -> list[Triplet]:
    """The lab triplets of a list of frames (at the resolution they have), with the consequence
    detector when ``consequences``."""
    if not len(frames):
        raise PerceptionError("lab: the video has no frames")
    stream = consequence_stream(tuple(frames[0].shape[1::-1]), bool(consequences), required=bool(consequences))
    lab = LabStream(models, consequences=stream, **params)
    out = [tr for image in frames for tr in lab.step(image)]
    return out + lab.finish()


def consequence_stream(work, wanted: bool, required: bool, worker: bool = False):
    if not wanted:
        return None
    try:
        from ..consequences.pipeline import ConsequenceStream
    except ImportError:
        if required:
            raise PerceptionError("lab: consequences=on but the consequences package is not importable") from None
        return None
    return ConsequenceWorker(work) if worker else ConsequenceStream(work)



def has_colour(image: np.ndarray, spread: int = 24, share: float = 1e-3) -> bool:
    """Whether a BGR frame has colour: more than ``share`` of its pixels with channels ``spread``
    or more apart (a grey-scale video decodes to three equal channels, compression aside)."""
    img = image[::2, ::2]
    return bool(np.mean((img.max(axis=2).astype(np.int16) - img.min(axis=2)) >= spread) > share)


def _warn_input(frames: int, colour: bool, lab: LabStream) -> None:
    """One warning for a video the lab found nothing in (its triplets, none, are still reported):
    fewer frames than a grasp needs, no colour (hands are found by skin colour, objects named by
    colour), or else what it saw: no hand, no grasp (``min_run`` frames in a row), grasps with no
    object in reach. Nothing is said when something was found."""
    if frames < lab.min_run:
        warnings.warn(f"lab: {frames} frame(s) read; a grasp needs {lab.min_run} frames in a row (option min_run), "
                      f"so nothing can be found (a single image is no video)", stacklevel=3)
    elif not colour:
        warnings.warn("lab: the video is grey-scale: the lab finds hands by skin colour and names objects by "
                      "colour, so it can find nothing in it", stacklevel=3)
    elif not lab.found:
        if not lab.hand_frames:
            seen = "no hand was seen (hands are found as skin-coloured regions)"
        elif not lab.grasps:
            seen = (f"a hand was seen in {lab.hand_frames} of them, never grasping for {lab.min_run} frames in a "
                    f"row (option min_run)")
        else:
            seen = (f"a hand was seen in {lab.hand_frames} of them and grasped {lab.grasps} time(s), with no "
                    f"object within reach (option reach)")
        warnings.warn(f"lab: nothing found in {frames} frames: {seen}", stacklevel=3)


def _end_stopped(bar: Progress, n: int, found: int) -> None:
    """The progress line's last state, ``stopped``, ended with a newline (a stopped run's last
    line on stderr comes after it)."""
    bar.n = n
    bar.done(found, stage="stopped")


def run(lab: LabStream, video, scale: float, bar: Progress, ahead: bool) -> Iterator[Triplet]:
    """Feed the video to ``lab`` (decoded and scaled a few frames ahead in a reader thread when
    ``ahead``)."""
    bar.restart()
    c0, worker_cpu = bar.c0, (lambda: lab.consequences.cpu if lab.consequences is not None else 0.0)
    w0 = worker_cpu()
    n, colour, stopped = 0, False, False
    with single_threaded():
        try:
            try:
                frames = (scaled_frame(frame, scale).image for frame in video)
                for image in (read_ahead(frames) if ahead else frames):
                    if not colour and n % _COLOUR_EVERY == 0:
                        colour = has_colour(image)
                    yield from lab.step(image)
                    n += 1
                    bar.c0 = c0 - (worker_cpu() - w0)     # the rate per CPU second counts the worker's too
                    bar.update(n, lab.found, "tracking hands and objects")
            except TruncatedVideoError:
                yield from lab.finish()    # what the frames read show, then the error
                raise
            bar.update(n, lab.found, "finishing")
            yield from lab.finish()
            _warn_input(n, colour, lab)
        except KeyboardInterrupt as exc:    # Ctrl-C or SIGTERM (reasoner.cli.Stopped): say how far it got
            stopped = True
            exc.add_note(f"lab: at frame {n}" + (f" of {video.frame_count}" if video.frame_count else ""))
            raise
        finally:
            if stopped:
                _end_stopped(bar, n, lab.found)
            else:
                bar.done(lab.found)
