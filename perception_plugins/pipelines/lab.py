"""The ``lab`` perception plugin: a video of hands manipulating objects → a time-ordered Triplet
stream for the on-line MACFG parser (SPEC §2, §8).

Per frame: both hands found by skin colour and tracked (CamShift), each hand patch classified by
the 6-type grasp CNN, every pixel labelled by the colour-kNN object models. Per hand: Grasp when
the (mode-filtered) grasp leaves rest, Ungrasp when it returns; the object is the one nearest
the palm (Euclidean, within ``reach`` palm radii) over the first frames of the grasp. Tool
actions: while two held objects touch, the one whose hand moves more is the tool; its hand's
track over the contact (judged on an object map restricted to the held objects; in metres, from the palm radius ≈ 4.3 cm) is classified by the 30-d
trajectory features; each action gets its destructive partner at the end of contact. With the
consequences package (option ``consequences``: auto = when importable, on, off) its events,
renamed to object names by the colour kNN, confirm tool actions (a DIVIDE/DEFORM of the patient
during the action keeps confidence 1, else 0.7) and its ASSEMBLE events add ``o1 Assemble o2``
when they are not the contact of a recognised tool action.
"""
from __future__ import annotations

import os
from collections import Counter
from typing import Any, Iterator

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Consequence, Hand, RobotGrasp

from ..hands.events import grasp_events
from ..hands.trajectory import trajectory_features
from ..hands.video_hands import hand_patch, track_hands
from ..consequences.pipeline import WORK_PIXELS
from ..objects.colour_knn import nearest_object
from .assembly import HandEventObs, ToolAction, assemble_triplets
from .confidence import LazyObjectMaps, ObjectViews, honest_triplets, object_names, read_working_frames
from .training import LabModels, default_lab_models

PALM_RADIUS_M = 0.043   # half the palm breadth of a 19 cm hand (0.45 × 0.19 / 2)
_OPTIONS = ("seed", "window", "min_run", "reach", "contact_px", "min_contact", "cache", "models", "consequences",
            "work_pixels", "progress")
#: Most frames the lab pipeline keeps (at working resolution, PNG-compressed in memory: about
#: 100 kB each, so 5400 frames — 3 minutes at 30 fps — ≈ 0.5 GB); a longer video is read up to
#: here, with a warning.
MAX_FRAMES = 5400


def _as_int(name, value, lo):
    try:
        v = int(value)
    except (TypeError, ValueError):
        raise PerceptionError(f"lab: option {name} must be an integer, got {value!r}") from None
    if v < lo:
        raise PerceptionError(f"lab: option {name} must be >= {lo}, got {v}")
    return v


def analyse(frames: list[np.ndarray], models: LabModels, *, window: int = 5, min_run: int = 8,
            reach: float = 3.0, contact_px: int = 3, min_contact: int = 3, consequences=()) -> dict:
    """Everything the lab pipeline sees in ``frames``: tracks, grasp labels, events, triplets."""
    tracks = track_hands(frames)
    classes = models.grasp.classes
    rest = {RobotGrasp.REST.value}
    labels, probs = {}, {}
    for hand, obs in tracks.items():
        idx = [t for t, o in enumerate(obs) if o is not None]
        lab = [None] * len(frames)
        if idx:
            p = models.grasp.predict_proba(np.stack([hand_patch(frames[t], obs[t], 32, skin_only=True) for t in idx]))
            for t, row in zip(idx, p):
                lab[t] = classes[int(np.argmax(row))]
            probs[hand] = (idx, p)
        labels[hand] = lab
    omaps = LazyObjectMaps(frames, models.objects)
    names = models.objects.classes
    hand_events, held = [], []
    for hand, obs in tracks.items():
        events = grasp_events(labels[hand], rest, window=window, min_run=min_run)
        current = None
        for e in events:
            if e.kind == "Grasp":
                votes = Counter()
                for t in range(e.frame, min(len(frames), e.frame + 5)):
                    o = obs[t]
                    if o is not None:
                        name, _ = nearest_object(o.centre, omaps[t], names, reach * o.radius)
                        if name:
                            votes[name] += 1
                if not votes:
                    continue   # a grasp with no object in reach: no triplet (documented)
                obj = votes.most_common(1)[0][0]
                hand_events.append(HandEventObs(hand, "Grasp", obj, e.frame, votes[obj] / sum(votes.values())))
                current = (obj, e.frame)
            elif current is not None:
                hand_events.append(HandEventObs(hand, "Ungrasp", current[0], e.frame))
                held.append((hand, current[0], current[1], e.frame))
                current = None
        if current is not None:
            held.append((hand, current[0], current[1], len(frames) - 1))
    in_scene = {obj for _, obj, _, _ in held}
    if in_scene:   # contacts are judged among the objects the hands were seen to hold
        omaps = LazyObjectMaps(frames, models.objects, only=in_scene)
    actions = _tool_actions(held, tracks, omaps, names, models, contact_px, min_contact)
    # a tool action whose patient divides or deforms meanwhile is confirmed by the consequence
    changed = [(c.objects, c.start, c.end) for c in consequences if c.kind.value in ("DIVIDE", "DEFORM")]
    actions = [a if any(a.patient in objs and s0 <= a.end and a.start <= e0 for objs, s0, e0 in changed)
               or not consequences else ToolAction(a.tool, a.action, a.patient, a.start, a.end, 0.7)
               for a in actions]
    # ASSEMBLE makes a triplet unless it is a tool action's contact between the same objects
    merges = [c for c in consequences if c.kind.value == "ASSEMBLE" and len(c.objects) >= 2
              and not any({c.objects[0], c.objects[1]} == {a.tool, a.patient} and c.start <= a.end
                          and a.start <= c.end for a in actions)]
    triplets = assemble_triplets(hand_events, actions, merges)
    return {"tracks": tracks, "labels": labels, "probs": probs, "classes": classes, "hand_events": hand_events,
            "held": held, "actions": actions, "triplets": triplets, "min_run": min_run}


def _contact(omap, a: int, b: int, px: int) -> bool:
    ma = (omap == a).astype(np.uint8)
    if not ma.any():
        return False
    grown = cv2.dilate(ma, np.ones((2 * px + 1, 2 * px + 1), np.uint8)) > 0
    return bool((grown & (omap == b)).any())


def _runs(flags, min_len: int, gap: int = 10):
    runs, start, last = [], None, None
    for t, f in enumerate(flags):
        if f:
            if start is None:
                start = t
            elif t - last > gap + 1:
                runs.append((start, last))
                start = t
            last = t
    if start is not None:
        runs.append((start, last))
    return [(s, e) for s, e in runs if e - s + 1 >= min_len]


def _track_xy(obs, start, end):
    pts = [(o.centre if o is not None else (np.nan, np.nan)) for o in obs[start:end + 1]]
    radius = np.nanmedian([o.radius for o in obs[start:end + 1] if o is not None] or [np.nan])
    return np.asarray(pts, float), radius


def _tool_actions(held, tracks, omaps, names, models, contact_px, min_contact) -> list[ToolAction]:
    out = []
    for i, (ha, oa, sa, ea) in enumerate(held):
        for hb, ob, sb, eb in held[i + 1:]:
            if ha == hb or oa == ob:
                continue
            s, e = max(sa, sb), min(ea, eb)
            if e - s + 1 < min_contact:
                continue
            ia, ib = names.index(oa), names.index(ob)
            flags = [False] * len(omaps)
            for t in range(s, e + 1):
                flags[t] = _contact(omaps[t], ia, ib, contact_px)
            for rs, re_ in _runs(flags, min_contact):
                tr_a, ra = _track_xy(tracks[ha], rs, re_)
                tr_b, rb = _track_xy(tracks[hb], rs, re_)
                move = lambda tr: float(np.nansum(np.linalg.norm(np.diff(tr, axis=0), axis=1)))  # noqa: E731
                if move(tr_a) >= move(tr_b):
                    tool, patient, tool_hand, tool_tr, other_tr, r = oa, ob, ha, tr_a, tr_b, ra
                else:
                    tool, patient, tool_hand, tool_tr, other_tr, r = ob, oa, hb, tr_b, tr_a, rb
                if not np.isfinite(r) or r <= 0 or np.isfinite(tool_tr).all(axis=1).sum() < 2 \
                        or np.isfinite(other_tr).all(axis=1).sum() < 2:
                    continue
                m_per_px = PALM_RADIUS_M / r
                to_world = lambda tr: np.stack([tr[:, 0], -tr[:, 1]], axis=1) * m_per_px  # noqa: E731  x across, z up
                left, right = (to_world(tool_tr), to_world(other_tr)) if tool_hand == Hand.LEFT else \
                    (to_world(other_tr), to_world(tool_tr))
                # the classifier was trained with the tool in the right hand: mirror a left-hand tool
                if tool_hand == Hand.LEFT:
                    left, right = right * np.array([-1, 1]), left * np.array([-1, 1])
                action = models.actions.predict(trajectory_features(left, right))[0]
                out.append(ToolAction(tool, action, patient, rs, re_))
    return out


class LabPipeline:
    """``mirror observe lab VIDEO``: Triplets from a lab video (options: seed, window, min_run,
    reach, contact_px, min_contact, cache = folder for the trained grasp CNN)."""
    name = "lab"
    api_version = 1

    def observe(self, source: Any, **options: Any) -> Iterator[Any]:
        unknown = sorted(set(options) - set(_OPTIONS))
        if unknown:
            raise PerceptionError(f"lab: unknown options {', '.join(unknown)} (known: {', '.join(_OPTIONS)})")
        seed = _as_int("seed", options.get("seed", 0), 0)
        params = dict(window=_as_int("window", options.get("window", 5), 1),
                      min_run=_as_int("min_run", options.get("min_run", 8), 1),
                      reach=_as_float("reach", options.get("reach", 3.0)),
                      contact_px=_as_int("contact_px", options.get("contact_px", 3), 0),
                      min_contact=_as_int("min_contact", options.get("min_contact", 3), 1))
        mode = str(options.get("consequences", "auto"))
        if mode not in ("auto", "on", "off"):
            raise PerceptionError(f"lab: option consequences must be auto, on or off, got {mode!r}")
        work = _as_int("work_pixels", options.get("work_pixels", WORK_PIXELS), 0)
        progress = str(options.get("progress", "0")).lower() in ("1", "true", "yes", "on")
        frames = read_working_frames(source, work, max_frames=MAX_FRAMES, progress=progress)
        models = options.get("models") or default_lab_models(
            seed, cache=options.get("cache", os.environ.get("MIRROR_CACHE", ".mirror-cache")))
        consequences = [] if mode == "off" else named_consequences(frames, models, required=mode == "on")
        result = analyse(frames, models, consequences=consequences, **params)
        yield from honest_triplets(result["triplets"], models, frames, result)


def _as_float(name, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise PerceptionError(f"lab: option {name} must be a number, got {value!r}") from None
    if not v > 0:
        raise PerceptionError(f"lab: option {name} must be positive, got {v}")
    return v


def named_consequences(frames, models: LabModels, required: bool = False) -> list:
    """The consequences package's events on ``frames`` with its tracker ids renamed to object
    names (``object_names``: the colour kNN's calibrated majority, else ``unknown_<id>_<colour>_<shape>``);
    the score is multiplied by the naming confidence. [] when the package is absent (an error
    when ``required``)."""
    try:
        from ..consequences import stream_consequences
    except ImportError:
        if required:
            raise PerceptionError("lab: consequences=on but the consequences package is not importable") from None
        return []
    seen = ObjectViews()
    found = list(stream_consequences(frames, work_pixels=None, on_frame=seen))
    names = object_names(seen, models)
    out = []
    for c in found:
        objs = tuple(dict.fromkeys(names[o][0] for o in c.objects if o in names))
        if objs:
            conf = min([names[o][1] for o in c.objects if o in names] + [1.0])
            out.append(Consequence(kind=c.kind, objects=objs, start=c.start, end=c.end,
                                   score=float(c.score * conf)))
    return out
