"""Scene rendering and writing (the body of :mod:`perception_plugins.synth`, which re-exports
these names lazily so that ``mirror synth``'s registration does not import OpenCV or numpy)."""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from reasoner.errors import PerceptionError

from ..video import write_video
from .groundtruth import GroundTruth, HandTruth
from .render import SKIN_BGR, compose, hand_mask, table
from .scenes import KITCHEN, SCENES, SceneOptions, Script

__all__ = ["SCENE_KINDS", "Rendered", "render_scene", "write_scene", "load_masks", "render_kitchen_episode"]

SCENE_KINDS = tuple(SCENES)


@dataclass(frozen=True, eq=False)
class Rendered:
    """A rendered scene: BGR frames (T×H×W×3 uint8), per-object and per-hand visible masks
    (name → T×H×W bool; hands include the arm) and the ground truth."""
    frames: np.ndarray
    masks: dict
    truth: GroundTruth


def _box(mask: np.ndarray):
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return None
    return (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)


def render_scene(kind: str, seed: int = 0, options: SceneOptions | None = None, **overrides) -> Rendered:
    """Render scene ``kind`` with seed ``seed``; ``overrides`` replace fields of ``options``
    (width, height, frames, fps, noise, drift, occlusion)."""
    if kind not in SCENES:
        raise PerceptionError(f"unknown scene kind {kind!r} (known: {', '.join(SCENE_KINDS)})")
    opts = options or SceneOptions()
    if overrides:
        try:
            opts = replace(opts, **overrides)
        except TypeError as exc:
            raise PerceptionError(f"bad scene option: {exc}") from None
    rng = np.random.default_rng(seed)
    noise = opts.noise if opts.noise is not None else float(rng.uniform(2.0, 6.0))
    drift = opts.drift if opts.drift is not None else float(rng.uniform(0.02, 0.08))
    script: Script = SCENES[kind](rng, opts)
    W, H, T = opts.width, opts.height, opts.frames
    background = table(rng, W, H, tuple(float(v) for v in rng.uniform(100, 140, 3)))
    frames = np.empty((T, H, W, 3), np.uint8)
    names = sorted({layer[0] for fr in script.frames for layer in fr} |
                   {layer[0] for fr in script.tools for layer in fr}) + ["LeftHand", "RightHand"]
    masks = {n: np.zeros((T, H, W), bool) for n in names}
    hand_boxes = {h: [] for h in ("LeftHand", "RightHand")}
    for t in range(T):
        layers = list(script.frames[t])
        tools = script.tools[t] if t < len(script.tools) else []
        hands = script.hands[t]
        hand_layers = []
        for hname, st in sorted(hands.items()):
            side = "left" if hname == "LeftHand" else "right"
            m = hand_mask(W, H, st.palm, script.hand_size, st.grasp, side)
            hand_layers.append((hname, m, SKIN_BGR))
        if opts.occlusion:
            ordered = layers + list(tools) + hand_layers
        else:
            ordered = hand_layers + list(tools) + layers
        img, visible = compose(background, ordered, rng, t / opts.fps, noise, drift)
        frames[t] = img
        for n in names:
            if n in visible:
                masks[n][t] = visible[n]
        r = 1.5 * script.hand_size
        for hname, st in hands.items():
            m = visible.get(hname)
            if m is None:
                hand_boxes[hname].append(None)
                continue
            x0, y0 = max(0, int(st.palm[0] - r)), max(0, int(st.palm[1] - r))
            x1, y1 = min(W, int(st.palm[0] + r) + 1), min(H, int(st.palm[1] + r) + 1)
            sub = np.zeros_like(m)
            if x1 > x0 and y1 > y0:
                sub[y0:y1, x0:x1] = m[y0:y1, x0:x1]
            hand_boxes[hname].append(_box(sub))
    hands_truth = {h: HandTruth(tuple(hand_boxes[h]), tuple(script.hands[t][h].grasp for t in range(T)),
                                tuple(script.hands[t][h].holding for t in range(T))) for h in hand_boxes}
    truth = GroundTruth(kind=script.kind, seed=int(seed), size=(W, H), fps=float(opts.fps), frames=T,
                        events=tuple(sorted(script.events, key=lambda e: (e.start, e.kind))),
                        objects={n: tuple(_box(masks[n][t]) for t in range(T)) for n in names},
                        hands=hands_truth, triplets=tuple(script.triplets))
    return Rendered(frames, masks, truth)


def write_scene(path, kind: str, seed: int = 0, options: SceneOptions | None = None,
                write_masks: bool = False, **overrides) -> GroundTruth:
    """Render and write ``path`` (.avi/.mp4, or a PNG folder) and ``<path stem>.json`` beside it
    (plus ``<stem>.masks.npz`` when ``write_masks``). Returns the ground truth as written."""
    path = Path(path)
    r = render_scene(kind, seed, options, **overrides)
    if not path.parent.exists():
        raise PerceptionError("output folder does not exist", source=str(path.parent))
    write_video(path, list(r.frames), r.truth.fps)
    masks_name = None
    if write_masks:
        masks_path = path.with_name(path.stem + ".masks.npz")
        tmp = path.with_name(f".{path.stem}.masks.tmp.npz")
        np.savez_compressed(tmp, **{n: np.packbits(m, axis=-1) for n, m in r.masks.items()},
                            shape=np.array(r.frames.shape[:3]))
        tmp.replace(masks_path)
        masks_name = masks_path.name
    truth = replace(r.truth, video=path.name, masks=masks_name)
    truth.write(path.with_name(path.stem + ".json"))
    return truth


def load_masks(path) -> dict:
    """Masks written by ``write_scene(..., write_masks=True)``: name → T×H×W bool."""
    with np.load(path) as data:
        t, h, w = (int(v) for v in data["shape"])
        return {k: np.unpackbits(data[k], axis=-1, count=w).astype(bool) for k in data.files if k != "shape"}


def render_kitchen_episode(path, seed: int = 0, width: int = 320, height: int = 240, frames: int = 120,
                           fps: float = 30.0, noise: float | None = None, drift: float | None = None,
                           write_masks: bool = False) -> GroundTruth:
    """Write a kitchen episode video to ``path`` (+ ``.json`` ground truth) and return its truth.

    Script (times are fractions of ``frames``, jittered by ``seed``): the left hand grasps the
    knife (≈0.18, power cylindrical), the right hand grasps the cucumber (≈0.26, precision
    pinch), the knife cuts the cucumber (≈0.42–0.64; it divides at ≈0.55 and the right piece is
    pulled away), the left hand puts the knife down (≈0.78) and the right hand lets go (≈0.82).
    The truth holds the five triplets (``LeftHand Grasp Knife``, ``RightHand Grasp Cucumber``,
    ``Knife Cut Cucumber``, ``LeftHand Ungrasp Knife``, ``RightHand Ungrasp Cucumber``) with
    frame spans, the consequence events (TRANSFER of the knife, DIVIDE of the cucumber) and, per
    frame, each hand's box, grasp type and held object, and each object's box.
    """
    return write_scene(path, KITCHEN, seed, SceneOptions(width=width, height=height, frames=frames, fps=fps,
                                                         noise=noise, drift=drift), write_masks=write_masks)
