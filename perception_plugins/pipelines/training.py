"""Models the pipelines use by default, trained on data the project generates (no downloads):

- the video grasp CNN (``grasp6``, 32×32 grey): hand patches cut by our own hand tracker from
  synthetic scenes (``perception_plugins.synth``, seeds from 1000, all scene kinds; each frame
  JPEG-compressed, patch scale jittered), labelled with the generator's per-frame grasp type
  mapped to the 6 robot types; only the hand's own skin component is kept in a patch;
- the colour kNN: kernel-weighted HSV histograms of the scenes' object masks, every 6th frame
  (the class models), and, as neighbours only, of their parts beside a hand that touches them
  (``covered_examples``: a grasped object seen with its handle under the palm), from 6 scene
  seeds (the CNN's 3 and 3 more: ``colour_examples``, ``COLOUR_SEEDS``);
- the action classifier: generated trajectories seen in the image plane (x across, z up).
Evaluation videos use other seeds (the kitchen episode with seeds 0…), so no test frame is
trained on; they share the renderer, which makes the task easier than real video (said in the
report).
"""
from __future__ import annotations

import io
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

from reasoner.fileio import atomic_write
from reasoner.observations import ImageGrasp, image_to_robot

from ..grasp.cnn import TrainedCNN, load_cnn, train_cnn
from ..grasp.patches import grasp_classes
from ..hands.trajectory import (
    ActionClassifier,
    fit_action_classifier,
    generated_action_set,
)
from ..hands.video_hands import hand_patch, track_hands
from ..objects.colour_knn import ColourKNN, fit_colour_knn
from ..tracking.colour import bin_image, mask_histogram, n_bins

TRAIN_KINDS = ("kitchen", "divide", "assemble", "transfer", "deform", "create", "consume")
COLOUR_SEEDS = 6          # scene seeds of the colour kNN's examples (the grasp CNN's 3 and 3 more)
LAB_ACTIONS = ("Cut", "Saw", "Stir", "Spread", "Pour", "Transfer")


@dataclass(frozen=True, eq=False)
class LabModels:
    grasp: TrainedCNN
    objects: ColourKNN
    actions: ActionClassifier


def _codec(image: np.ndarray, quality: int) -> np.ndarray:
    """A JPEG round trip: video files (MJPG, mp4) carry compression artefacts, so training does too."""
    ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
    return cv2.imdecode(buf, cv2.IMREAD_COLOR) if ok else image


def scene_training_data(seeds, kinds=TRAIN_KINDS, frames: int = 60, object_every: int = 6):
    """(hand patches, robot-grasp labels, object histograms, object names) from rendered scenes,
    each frame through a JPEG round trip (quality 70–95), patch scale jittered ±15%."""
    from ..synth import render_scene
    patches, labels, hists, names = [], [], [], []
    for seed in seeds:
        rng = np.random.default_rng(int(seed))
        for kind in kinds:
            r = render_scene(kind, seed=int(seed), frames=frames)
            images = [_codec(f, int(rng.integers(70, 96))) for f in r.frames]
            tracks = track_hands(images)
            for hand, obs in tracks.items():
                truth = r.truth.hands[hand.value].grasps
                for t, o in enumerate(obs):
                    if o is None or r.truth.hands[hand.value].boxes[t] is None:
                        continue
                    patches.append(hand_patch(images[t], o, 32, scale=float(rng.uniform(0.85, 1.15)), skin_only=True))
                    labels.append(image_to_robot(ImageGrasp(truth[t])).value)
            _object_views(r, images, frames, object_every, hists, names)
    return np.stack(patches), labels, np.stack(hists), names


def _object_views(r, images, frames: int, object_every: int, hists: list, names: list) -> None:
    """Append the histograms of every object's visible mask (30 px or more), every ``object_every``-th frame."""
    for name, masks in sorted(r.masks.items()):
        if name.endswith("Hand"):
            continue
        for t in range(0, frames, object_every):
            if masks[t].sum() >= 30:
                hists.append(mask_histogram(bin_image(images[t]), masks[t], n_bins(False)))
                names.append(name)


def covered_examples(seeds, kinds=TRAIN_KINDS, frames: int = 60, object_every: int = 6, reach: int = 12):
    """(histograms, names) of objects as a hand touching them leaves them seen: the object's
    visible pixels within ``reach`` px of a hand's mask (the part the lab reads a grasped object
    from, beside the palm), where a hand touches the object and that part is 30 px or more and
    under 80 % of the object; every ``object_every``-th frame, through the same JPEG round trip."""
    from ..synth import render_scene
    hists, names = [], []
    for seed in seeds:
        rng = np.random.default_rng(int(seed) + 7919)
        for kind in kinds:
            _covered_views(render_scene(kind, seed=int(seed), frames=frames), rng, frames, object_every, reach,
                           hists, names)
    return np.stack(hists) if hists else np.zeros((0, n_bins(False))), names


def _covered_views(r, rng, frames: int, object_every: int, reach: int, hists: list, names: list) -> None:
    """Append ``covered_examples``' histograms of one rendered scene."""
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1, 2 * reach + 1))
    hands = [m for n, m in r.masks.items() if n.endswith("Hand")]
    for t in range(0, frames, object_every):
        near = np.zeros(r.frames[t].shape[:2], bool)
        for m in hands:
            if m[t].any():
                near |= cv2.dilate(m[t].astype(np.uint8), kernel) > 0
        if not near.any():
            continue
        image = None
        for name, masks in sorted(r.masks.items()):
            if name.endswith("Hand"):
                continue
            part = masks[t] & near
            if part.sum() >= 30 and part.sum() < 0.8 * masks[t].sum():
                image = _codec(r.frames[t], int(rng.integers(70, 96))) if image is None else image
                hists.append(mask_histogram(bin_image(image), part, n_bins(False)))
                names.append(name)


def colour_examples(seeds, kinds=TRAIN_KINDS, frames: int = 60, object_every: int = 6, reach: int = 12):
    """(histograms, names, covered histograms, covered names): the colour kNN's examples of more
    scenes than the grasp CNN is trained on (``scene_training_data``'s object views and
    ``covered_examples``, the same frames and JPEG round trips, each scene rendered once)."""
    from ..synth import render_scene
    hists, names, chists, cnames = [], [], [], []
    for seed in seeds:
        rng, crng = np.random.default_rng(int(seed)), np.random.default_rng(int(seed) + 7919)
        for kind in kinds:
            r = render_scene(kind, seed=int(seed), frames=frames)
            images = [_codec(f, int(rng.integers(70, 96))) for f in r.frames]
            _object_views(r, images, frames, object_every, hists, names)
            _covered_views(r, crng, frames, object_every, reach, chists, cnames)
    empty = np.zeros((0, n_bins(False)))
    return (np.stack(hists) if hists else empty), names, (np.stack(chists) if chists else empty), cnames


@lru_cache(maxsize=2)
def default_lab_models(seed: int = 0, n_scene_seeds: int = 3, epochs: int = 8,
                       cache: str | None = None, colour_seeds: int = COLOUR_SEEDS) -> LabModels:
    """Train the lab pipeline's models; with ``cache`` (a folder) the grasp CNN and the colour
    examples are saved there and loaded on later calls (the action SVM is refitted: < 1 s).
    The colour kNN's examples come from ``colour_seeds`` scene seeds (at least the CNN's
    ``n_scene_seeds``; the rest through ``colour_examples``): a thin object's histogram takes in
    the table's colour at its edges, and three tables left a knife on another table 0.4-0.5
    from every knife example (issue 23: the kitchen episodes' hand-covered knife abstained)."""
    seeds = range(1000 + 10 * seed, 1000 + 10 * seed + n_scene_seeds)
    path = Path(cache) / f"lab-grasp6-v5-s{seed}-n{n_scene_seeds}-e{epochs}.pt" if cache else None
    examples = path.with_suffix(".objects.npz") if path is not None else None
    if path is not None and path.exists() and examples.exists():
        grasp = load_cnn(path)
        with np.load(examples) as data:
            hists, names = data["hists"], [str(n) for n in data["names"]]
    else:
        patches, labels, hists, names = scene_training_data(seeds)
        grasp = train_cnn("grasp6", patches, labels, classes=grasp_classes("robot6"), epochs=epochs,
                          batch_size=32, lr=0.03, seed=seed, balance=True)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            grasp.save(path)
            buf = io.BytesIO()
            np.savez(buf, hists=hists, names=np.array(names))
            atomic_write(examples, buf.getvalue())
    covered = path.with_name(path.name.replace("grasp6-v5", "covered-v1")).with_suffix(".npz") if path else None
    got = _cached_npz(covered, lambda: dict(zip(("hists", "names"), covered_examples(seeds))))
    chists, cnames = got["hists"], [str(n) for n in got["names"]]
    more = range(1000 + 10 * seed + n_scene_seeds, 1000 + 10 * seed + max(colour_seeds, n_scene_seeds))
    if len(more):
        extra = path.with_name(f"lab-colour-v1-s{seed}-{more.start}-{more.stop - 1}.npz") if path else None
        got = _cached_npz(extra, lambda: dict(zip(("hists", "names", "chists", "cnames"), colour_examples(more))))
        eh, en, ech, ecn = got["hists"], [str(n) for n in got["names"]], got["chists"], [str(n) for n in got["cnames"]]
        hists, names = np.concatenate([hists, eh]), list(names) + en
        chists, cnames = np.concatenate([np.asarray(chists).reshape(-1, eh.shape[1]), ech]), list(cnames) + ecn
    x, y = generated_action_set(LAB_ACTIONS, 40, seed=seed, plane="xz", frames=(20, 91))
    return LabModels(grasp, lab_colour_knn(hists, names, chists, cnames), fit_action_classifier(x, y, seed=seed))


def _cached_npz(path: Path | None, compute) -> dict:
    """The arrays ``compute()`` gives (a dict of name -> array or list), read from the ``.npz`` file
    ``path`` when it is there, else computed and written there atomically (``path`` None: no cache)."""
    if path is not None and path.exists():
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    got = compute()
    if path is not None:
        buf = io.BytesIO()
        np.savez(buf, **{k: np.asarray(v) for k, v in got.items()})
        atomic_write(path, buf.getvalue())
    return got


def lab_colour_knn(hists, names, covered_hists=(), covered_names=()) -> ColourKNN:
    """The lab's colour kNN: class models (the per-pixel object maps) from the whole objects'
    examples, nearest neighbours also among their hand-covered parts (``covered_examples``)."""
    knn = fit_colour_knn(hists, names)
    if not len(covered_names):
        return knn
    both = fit_colour_knn(np.concatenate([np.asarray(hists), np.asarray(covered_hists)]),
                          list(names) + list(covered_names))
    return ColourKNN(both.knn, knn.classes, knn.models, knn.max_distance)
