"""The ``web`` perception plugin: one clip → one VisualSentence (SPEC §3, thesis 7.3.1).

Per frame: both hands found and tracked (skin colour + CamShift), each hand's 32×32 grey patch
through the 6-type grasp CNN; object candidate regions (colours rare in the frame border) through
the 48-class object CNN, each region belonging to the nearer hand (Euclidean distance between
centres). Per clip: the per-frame outputs summed and normalised (frames without the hand or
without an object near it are skipped). Action: eq. 7.1's language prior P_Action from the
language package when it is importable, else a uniform belief over the ten actions (and the
sentence's id says ``uniform-action-prior``).
"""
from __future__ import annotations

from collections.abc import Iterator
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Belief, Hand, VisualSentence

from ..grasp.beliefs import clip_belief
from ..grasp.cnn import TrainedCNN, load_cnn, train_cnn
from ..grasp.patches import object_classes, render_object_patches
from ..hands.video_hands import hand_patch, track_hands
from ..objects.regions import region_patch, salient_regions
from ..video import open_video
from .lab import cache_folder

SPEC_ACTIONS = ("Cut", "Pour", "Transfer", "Spread", "Grip", "Stir", "Sprinkle", "Chop", "Peel", "Mix")
_OPTIONS = ("seed", "grasp_model", "object_model", "cache", "top_objects", "id")


@lru_cache(maxsize=2)
def default_object_model(seed: int = 0, n_per_class: int = 60, epochs: int = 6, cache: str | None = None) -> TrainedCNN:
    """The 48-class object CNN trained on rendered object patches (cached as a file in ``cache``)."""
    path = Path(cache) / f"object48-s{seed}-n{n_per_class}-e{epochs}.pt" if cache else None
    if path is not None and path.exists():
        return load_cnn(path)
    x, y = render_object_patches(n_per_class, seed=seed)
    model = train_cnn("object48", x, y, classes=object_classes(), epochs=epochs, batch_size=32, lr=0.03, seed=seed)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        model.save(path)
    return model


def language_action_prior(left: Belief, right: Belief, top: int = 5) -> tuple[Belief, str]:
    """(P_Action, where it came from). Object beliefs are cut to their ``top`` labels first (the
    double sum of eq. 7.1 is over 48² pairs otherwise)."""
    try:
        from ..language.stats import action_prior
    except ImportError:
        return Belief({a: 1.0 for a in SPEC_ACTIONS}), "uniform-action-prior"
    cut = lambda b: Belief({k.lower(): v for k, v in b.top(top)})
    return action_prior(cut(left), cut(right), SPEC_ACTIONS), "language-prior"


def sentence_of_frames(frames: list[np.ndarray], grasp: TrainedCNN, objects: TrainedCNN,
                       top_objects: int = 5, clip_id: str | None = None) -> VisualSentence:
    tracks = track_hands(frames)
    n_obj = len(objects.classes)
    grasp_out = {h: np.full((len(frames), len(grasp.classes)), np.nan) for h in tracks}
    obj_out = {h: np.full((len(frames), n_obj), np.nan) for h in tracks}
    for h, obs in tracks.items():
        idx = [t for t, o in enumerate(obs) if o is not None]
        if idx:
            grasp_out[h][idx] = grasp.predict_proba(np.stack([hand_patch(frames[t], obs[t], 32, skin_only=True) for t in idx]))
    for t, image in enumerate(frames):
        regions = salient_regions(image)
        if not regions:
            continue
        probs = objects.predict_proba(np.stack([region_patch(image, r) for r in regions]))
        hands = {h: obs[t] for h, obs in tracks.items() if obs[t] is not None}
        if not hands:
            continue
        best: dict = {}
        for r, p in zip(regions, probs):
            d = {h: np.hypot(r.centroid[0] - o.centre[0], r.centroid[1] - o.centre[1]) for h, o in hands.items()}
            owner = min(d, key=d.get)
            if owner not in best or d[owner] < best[owner][0]:
                best[owner] = (d[owner], p)
        for h, (_, p) in best.items():
            obj_out[h][t] = p
    beliefs = {}
    for h in (Hand.LEFT, Hand.RIGHT):
        for kind, out, classes in (("grasp", grasp_out[h], grasp.classes), ("object", obj_out[h], objects.classes)):
            if np.isfinite(out).all(axis=1).any():
                beliefs[(h, kind)] = clip_belief(out, classes).belief
            else:   # never seen: an uninformative belief (documented)
                beliefs[(h, kind)] = Belief({c: 1.0 for c in classes})
    action, origin = language_action_prior(beliefs[(Hand.LEFT, "object")], beliefs[(Hand.RIGHT, "object")], top_objects)
    return VisualSentence(left_grasp=beliefs[(Hand.LEFT, "grasp")], left_object=beliefs[(Hand.LEFT, "object")],
                          action=action, right_grasp=beliefs[(Hand.RIGHT, "grasp")],
                          right_object=beliefs[(Hand.RIGHT, "object")],
                          id=clip_id or origin, start=0, end=len(frames) - 1)


class WebPipeline:
    """``mirror observe web CLIP``: one VisualSentence per clip (options: seed, grasp_model,
    object_model = saved CNN files, cache = folder for trained defaults, top_objects, id). Without
    ``cache`` the defaults follow ``perception_plugins.cachedir``: the grasp CNN is the lab's
    (``$MIRROR_CACHE/lab`` or ``~/.cache/mirror/lab``), the object CNN in ``.../web``; a cache at
    the old place (``$MIRROR_CACHE`` itself or ``./.mirror-cache``) is not read, the models are
    trained again once (``lab.cache_folder``)."""
    name = "web"
    api_version = 1

    def observe(self, source: Any, **options: Any) -> Iterator[Any]:
        unknown = sorted(set(options) - set(_OPTIONS))
        if unknown:
            raise PerceptionError(f"web: unknown options {', '.join(unknown)} (known: {', '.join(_OPTIONS)})")
        seed = int(options.get("seed", 0))
        if options.get("grasp_model"):
            grasp = load_cnn(options["grasp_model"])
        else:
            from .training import default_lab_models
            grasp = default_lab_models(seed, cache=cache_folder(options, "lab")).grasp
        objects = load_cnn(options["object_model"]) if options.get("object_model") else \
            default_object_model(seed, cache=cache_folder(options, "web"))
        if grasp.arch != "grasp6" or objects.arch != "object48":
            raise PerceptionError(f"web: needs a grasp6 and an object48 network, got {grasp.arch} and {objects.arch}")
        frames = [f.image for f in open_video(source)]
        if not frames:
            raise PerceptionError("web: the clip has no frames", source=str(source))
        yield sentence_of_frames(frames, grasp, objects, int(options.get("top_objects", 5)), options.get("id"))
