"""Perception on real material (issue 23), in sections; each prints its own table.

    python benchmarks/bench_real.py [--data ../shared/realdata] [--quick] [--section photos ...]

Section ``photos`` (real photographs of ``images/`` in MANIFEST.tsv, and of ``../realdata_extra``
beside it when present, labelled in the project's ``benchmarks/realdata_extra.tsv``: that file's
header says how to rebuild the folder from the source repositories) and section ``frames`` (still
frames of the real clips of ``videos/``, labelled by us in ``bench_real_frames.tsv`` the way
MANIFEST.tsv labels photographs), per source: hands found /
labelled (precision, recall; count match, see ``perception_plugins.realhands.evaluate``), holding
accuracy, power/precision/rest accuracy and seconds per image, then the images where ``ours`` fails
and how, for

- ``ours``: MediaPipe's landmarker on the default views (``realhands.detect.DEFAULT_PASSES``: whole
  image, windows, its keypoint model alone on turned crops, the body pose's wrists) + the keypoint
  grasp classifier (``realhands.grasp``, trained on generated hands only) for the grasp type +
  holding from the person around the hand and the thumb (``realhands.holding``), the holding model
  fitted on the hands of the *other* repositories' labelled photographs and frames (leave one
  repository out; ``mirror hands`` uses the fit on all of them, ``--write-holding`` writes it);
- ``appearance``: the same hands, grasp type and holding from each hand's crop
  (``hand_readings(grasp_from="appearance")``: ``realhands.grasp.AppearanceGraspModel``, the ``hog`` row's
  baseline trained on rendered patches only, answering per hand; an image holds when a hand does, its class
  that of the hand with the highest holding score). The rule chosen from the first held-out set (``hog``
  13/19 power/precision and 24/36 holding there against ``ours`` 7/19 and 20/36) and fixed before the
  second (section ``heldout2``) was scored; differs from ``hog`` in the image's class (``hog``: the first
  holding hand's) and in SVM vote ties (one-vs-rest decision values break them);
- ``app+person``: the type from the crop as in ``appearance``, holding from ``ours``' holding model where
  its cues are measured (``grasp_from="appearance+person"``): a second candidate, reported beside the
  fixed rule, not the rule (on the development set it held as ``ours`` and typed worse: 4/15 power/precision
  on photographs and frames against ``ours`` 6/15 and ``appearance`` 5/15);
- ``learnt``: the same hands, holding and power/precision from ``realhands.learnt`` (logistic regressions on
  each hand's cues: the appearance SVM's decision values, keypoint geometry, the object-in-hand cue, the
  person around the hand), fitted per fold without the image's repository as ``ours``' holding is;
- ``always-yes``: holding every time, class power (the majority holding class);
- ``ours-gen``: the same hands with the generated-hands classifier's own holding (before
  ``realhands.holding``);
- ``ours-all``: the same on all views (``PASSES``: rotations, finer windows, skin regions too);
- ``mediapipe``: MediaPipe on the whole image only, same grasp classifier;
- ``skeleton4``: the project's 4-type skeleton-arch classifier (``hands.skeleton``) on the hands
  ``ours`` found (firm → power, delicate → precision, rest/extension → not holding);
- ``hog``: the HoG + bag-of-words + SVM baseline of ``perception_plugins.grasp.hog_baseline``,
  trained on the rendered 6-type hand patches, applied to the crops of the hands ``ours`` found;
- ``always-no``: the trivial answer (no hand, never holding, class rest): a holding accuracy no
  better than its own says the method has not learnt holding.

The held-out sets are one table, ``HELDOUT_SETS`` (section, folder beside the data folder, label file, mark,
pooled), each scored by its own section, only when named (``--section heldout``, ``heldout2``, ``heldout3``,
``heldout4``), the way ``photos`` is, holding and learnt rows judged by the shipped ``holding.json`` and
``learnt_hands.json``. Sets 1, 2 and 3 (``benchmarks/realdata_heldout.tsv``, ``realdata_heldout2.tsv``,
``realdata_heldout3.tsv``) have been seen and scored: they are part of the *pool* every fit and fold reads
(``_pool_items``: development photographs and frames + held-out sets 1, 2 and 3) and their sections say they are
NOT independent. Set 4 (``benchmarks/realdata_heldout4.tsv``, images in ``../realdata_heldout4``) is read by
section ``heldout4`` only: never by a fit, a fold or ``--write-holding``.

Section ``learnt``: holding and power/precision measured leave one repository out over the whole pool,
per set (dev photos, dev frames, held-out 1, 2 and 3), for always-no, always-yes, ``ours``, ``appearance``
and the learnt model with its stored columns and with each column set tried (``LEARNT_TRIED``): the
figures the learnt model's columns and ``mirror hands``' default were chosen on.

The models fitted on real photographs are the holding model and the learnt model; their figures here are
leave one repository out (each image judged by a fit that has not seen its repository). Everything else is
trained on generated data with thresholds fixed at 0.5.
Video sections (fps at native resolution, calibration error) belong in this file as further
entries of ``SECTIONS``. The data folder is never copied into the project; a missing one skips.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from collections import defaultdict
from functools import lru_cache, partial
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

DEFAULT_DATA = HERE.parent.parent / "shared" / "realdata"
#: further labelled real photographs: the images beside the data folder (never committed), their labels
#: in the project (MANIFEST.tsv's columns plus commit and sha256; its header says how to rebuild the folder)
EXTRA_NAME = "realdata_extra"
EXTRA_LABELS = HERE / "realdata_extra.tsv"
#: the held-out photograph sets, one row each: (section, folder beside the data folder, label file in the project,
#: the mark their sources get, pooled). Each was built from other repositories and labelled blind; a *pooled*
#: set has been seen and scored and is part of the pool every fit and fold reads (``_pool_items``), its section
#: (on request) saying it is NOT independent; an unpooled set is read by its own section only, never by a fit,
#: a fold or ``--write-holding``.
HELDOUT_SETS = (
    ("heldout", "realdata_heldout", HERE / "realdata_heldout.tsv", "held out", True),
    ("heldout2", "realdata_heldout2", HERE / "realdata_heldout2.tsv", "held out 2", True),
    ("heldout3", "realdata_heldout3", HERE / "realdata_heldout3.tsv", "held out 3", True),
    ("heldout4", "realdata_heldout4", HERE / "realdata_heldout4.tsv", "held out 4", False),
)


def _held_out_set(section: str) -> tuple:
    """The row of ``HELDOUT_SETS`` of ``section`` (read at call time)."""
    return next(row for row in HELDOUT_SETS if row[0] == section)


def _pct(a: int, b: int) -> str:
    return f"{a}/{b} {100.0 * a / b:5.1f}%" if b else "  n/a"


def _fmt(x: float) -> str:
    return "  n/a" if math.isnan(x) else f"{100 * x:5.1f}%"


@lru_cache(maxsize=2)
def _hog_model(quick: bool):
    """The HoG baseline: the appearance model's training (``realhands.grasp.appearance_model``, rendered
    6-type patches), 40 a type with ``--quick``, else 120; not cached, as before."""
    from perception_plugins.realhands.grasp import appearance_model
    return appearance_model(40 if quick else 120, 0, cache=False).hog


def _hog_read(model, image, hands):
    """(holding, class) of an image from the HoG baseline on each found hand's crop (``realhands.grasp.hand_crop``)."""
    import cv2

    from perception_plugins.realhands.grasp import hand_crop
    from reasoner.observations import grasp_class, parse_robot_grasp
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    classes = [grasp_class(parse_robot_grasp(model.predict([hand_crop(grey, h.box)])[0])).value for h in hands]
    held = [c for c in classes if c != "rest"]
    return (True, held[0]) if held else (False, "rest")


def _skeleton_read(readings):
    """(holding, class) from the project's 4-type skeleton-arch classifier (``hands.skeleton``, generated
    3-D hands): firm → power, delicate → precision (holding); rest and extension → not holding."""
    from perception_plugins.hands.skeleton import default_skeleton_model
    from reasoner.observations import GraspClass, grasp_class
    model = default_skeleton_model(3)
    best = None
    for r in readings:
        if r.hand.world is None:                 # placed by the body pose: no keypoints
            continue
        proba, ok = model.predict_proba(r.hand.world)
        if not ok[0]:
            continue
        classes = model.classes
        i = int(proba[0].argmax())
        cls = grasp_class(classes[i])
        if cls != GraspClass.REST and (best is None or proba[0, i] > best[0]):
            best = (float(proba[0, i]), cls.value)
    return (True, best[1]) if best else (False, "rest")


def _photo_items(data: Path):
    """(items, description): the photographs of MANIFEST.tsv, and of ``realdata_extra`` beside it when
    present (further real photographs labelled the same way; their sources are marked ``[extra]``)."""
    from dataclasses import replace

    from perception_plugins.realhands.evaluate import read_manifest
    from perception_plugins.realhands.images import read_photo
    items = [(label, lambda label=label: read_photo(data / label.file).image) for label in read_manifest(data)]
    what = f"{len(items)} labelled photographs from {data}"
    extra = data.parent / EXTRA_NAME
    labels = read_manifest(extra, EXTRA_LABELS)
    present = [label for label in labels if (extra / label.file).is_file()]
    if present:
        more = [(replace(label, source=f"{label.source} [extra]"), lambda label=label: read_photo(extra / label.file).image)
                for label in present]
        items += more
        what += f" and {len(more)} from {extra}"
    if len(present) < len(labels):
        what += (f" ({len(labels) - len(present)} of the {len(labels)} extra photographs missing: see "
                 f"{EXTRA_LABELS.name}'s header to rebuild {extra})")
    return items, what


def _frame_items(data: Path):
    """(items, description): still frames of the real clips, labelled by us (``bench_real_frames.tsv``)."""
    from perception_plugins.realhands.evaluate import read_frame, read_frame_labels
    rows = read_frame_labels(HERE / "bench_real_frames.tsv", data)
    items = [(label, lambda v=video, i=index: read_frame(v, i)) for label, video, index in rows]
    return items, (f"{len(items)} frames of {len({str(v) for _, v, _ in rows})} real clips, labelled in "
                   "benchmarks/bench_real_frames.tsv")


def _heldout_items(data: Path, section: str = "heldout"):
    """(items, description): the photographs of held-out set ``section`` (its row of ``HELDOUT_SETS``: label file,
    images in its folder beside the data folder, sources marked ``[mark]``); no items when the label file or the
    images are absent."""
    from dataclasses import replace

    from perception_plugins.realhands.evaluate import read_manifest
    from perception_plugins.realhands.images import read_photo
    _, name, labels_file, mark, _ = _held_out_set(section)
    folder = data.parent / name
    if not labels_file.is_file():
        return [], f"no {labels_file.name}"
    labels = read_manifest(folder, labels_file)
    present = [label for label in labels if (folder / label.file).is_file()]
    items = [(replace(label, source=f"{label.source} [{mark}]"), lambda label=label: read_photo(folder / label.file).image)
             for label in present]
    what = f"{len(items)} held-out photographs from {folder}"
    if len(present) < len(labels):
        what += f" ({len(labels) - len(present)} of the {len(labels)} labelled in {labels_file.name} missing)"
    return items, what


def _detect_one(detector, image) -> tuple:
    """(hands, person mask as 0/1 uint8, detection seconds) of ``ours`` on one image."""
    import numpy as np

    from perception_plugins.realhands.holding import person_mask
    t = time.perf_counter()
    hands = detector.detect(image)
    seconds = time.perf_counter() - t
    return hands, (person_mask(image) >= 0.5).astype(np.uint8), seconds


def _detect_all(items) -> dict:
    """label → ``_detect_one`` of ``ours`` (``DEFAULT_PASSES``) on each of ``items``."""
    from perception_plugins.realhands import DEFAULT_PASSES, HandDetector
    detector = HandDetector(DEFAULT_PASSES)
    return {label: _detect_one(detector, load()) for label, load in items}


def _seen_heldout_items(data: Path):
    """The pooled held-out sets' items (``HELDOUT_SETS``: seen and scored, now used for development: fits and
    folds read them), sources marked with their sets' marks; absent images are left out. (Read at call time.)"""
    return [item for section, *_, pooled in HELDOUT_SETS if pooled for item in _heldout_items(data, section)[0]]


def _pool_items(data: Path):
    """Every labelled image a fit or a fold may read: the development photographs and clip frames and the
    pooled held-out sets (1, 2 and 3; never an unpooled one: held-out set 4)."""
    return _photo_items(data)[0] + _frame_items(data)[0] + _seen_heldout_items(data)


def _set_of(label) -> str:
    """Which labelled set an image is of: dev photos, dev frames, held-out 1, 2, ... (by its source's mark)."""
    for section, _, _, mark, _ in HELDOUT_SETS:
        if label.source.endswith(f"[{mark}]"):
            return "held-out " + (section.removeprefix("heldout") or "1")
    return "dev frames" if label.source.endswith("(video frames)") else "dev photos"


@lru_cache(maxsize=2)
def _ours_detections(data: Path) -> dict:
    """``_detect_all`` on every image of ``_pool_items``, detected once for every section (and the folds)."""
    return _detect_all(_pool_items(data))


def _holding_rows(data: Path) -> list:
    """[(label, [holding cues of each hand with keypoints])] of every image of ``_pool_items``."""
    from perception_plugins.realhands.holding import hand_cues
    found = _ours_detections(data)
    return [(label, [hand_cues(h.keypoints, h.world, found[label][1]) for h in found[label][0]
                     if h.keypoints is not None])
            for label, _ in _pool_items(data)]


@lru_cache(maxsize=2)
def _fold_holding(data: Path) -> dict:
    """repository → the holding model (``realhands.holding``) fitted on the hands of every *other*
    repository's labelled images of ``_pool_items`` (None when those lack a class): what ``ours`` is scored
    with, so that no image is judged by a model fitted on its own repository."""
    from perception_plugins.realhands.evaluate import holding_training_rows, repository
    from perception_plugins.realhands.holding import HoldingModel
    images = _holding_rows(data)
    models = {}
    for repo in sorted({repository(label.source) for label, _ in images}):
        x, y = holding_training_rows([(label, rows) for label, rows in images if repository(label.source) != repo],
                                     [0, 1])
        models[repo] = HoldingModel.fit(x, y, note=f"without {repo}") if len(set(y.tolist())) == 2 else None
    return models


@lru_cache(maxsize=2)
def _pool_cues(data: Path) -> tuple:
    """((label, (hands, len(learnt.FEATURES)) cue rows, the appearance rule's (holding, class))...) of every image
    of ``_pool_items``, its hands those ``ours`` found (``realhands.learnt.hand_rows``; ``hand_readings`` with
    ``grasp_from="appearance"``), each image decoded once."""
    from perception_plugins.realhands import hand_readings
    from perception_plugins.realhands.evaluate import image_truth
    from perception_plugins.realhands.learnt import hand_rows
    found = _ours_detections(data)
    out = []
    for label, load in _pool_items(data):
        image = load()
        hands, mask, _ = found[label]
        out.append((label, hand_rows(image, hands, mask), image_truth(hand_readings(image, hands, grasp_from="appearance"))))
    return tuple(out)


def _learnt_rows(data: Path) -> tuple:
    """((label, (hands, len(learnt.FEATURES)) cue rows)...) of every image of ``_pool_items`` (``_pool_cues``)."""
    return tuple((label, rows) for label, rows, _ in _pool_cues(data))


def _fit_learnt(images, choice=None, note: str = ""):
    """``learnt.LearntChoice.fit`` of ``choice`` (default the stored fit's, ``learnt.STORED``); None when
    ``images`` lack a label one of its parts needs."""
    from perception_plugins.realhands import learnt
    from reasoner.errors import PerceptionError
    try:
        return (choice or learnt.STORED).fit(images, note)
    except PerceptionError:
        return None


@lru_cache(maxsize=2)
def _fold_learnt(data: Path) -> dict:
    """repository → the learnt model (``realhands.learnt``, the stored fit's columns) fitted on the images of
    every *other* repository of ``_pool_items`` (None when those lack a label)."""
    from perception_plugins.realhands.evaluate import repository
    images = _learnt_rows(data)
    return {repo: _fit_learnt([(label, rows) for label, rows in images if repository(label.source) != repo],
                              note=f"without {repo}")
            for repo in sorted({repository(label.source) for label, _ in images})}


def write_holding_model(data: Path) -> int:
    """Fit the holding model (person + thumb: ``realhands/holding.json``) and the learnt holding and
    power/precision model (``realhands/learnt_hands.json``) on the hands of every image of ``_pool_items``
    (development photographs and frames, the pooled held-out sets 1-3; never held-out set 4) and write them
    (what ``mirror hands`` uses)."""
    import numpy as np

    from perception_plugins.realhands import learnt
    from perception_plugins.realhands.evaluate import holding_training_rows, repository
    from perception_plugins.realhands.holding import (
        MODEL_FILE,
        HoldingModel,
        write_model,
    )
    images = _holding_rows(data)
    sets = sorted({_set_of(label) for label, _ in images})
    where = (f"{len(images)} labelled real images ({', '.join(sets)}; "
             f"{len({repository(label.source) for label, _ in images})} repositories)")
    x, y = holding_training_rows(images, [0, 1])
    model = HoldingModel.fit(x, y, note=f"fitted by benchmarks/bench_real.py --write-holding on {len(y)} hands "
                                        f"({int(y.sum())} holding) of {where}")
    write_model(model)
    print(f"wrote {MODEL_FILE}: {model.note}; coef {np.round(model.coef, 3).tolist()}, "
          f"intercept {model.intercept:.3f}")
    fitted = _fit_learnt(list(_learnt_rows(data)))
    if fitted is None:
        print("learnt model: not written (a part lacks one of its labels)")
        return 1
    fitted = learnt.LearntHands(fitted.holding, fitted.power,
                                f"fitted by benchmarks/bench_real.py --write-holding on {where}; "
                                f"{learnt.STORED.describe()}; {fitted.holding.note}; {fitted.power.note}")
    learnt.write_learnt(fitted)
    for part in (fitted.holding, fitted.power):
        said = (f"{dict(zip(part.columns, np.round(part.coef, 3).tolist()))}, intercept {part.intercept:.3f}"
                if hasattr(part, "coef") else f"tree of {len(part.value)} nodes on {', '.join(part.columns)}")
        print(f"wrote {learnt.MODEL_FILE} {part.note}: {said}")
    return 0


def photos(data: Path, quick: bool) -> int:
    """The photographs of MANIFEST.tsv and ``realdata_extra``."""
    items, what = _photo_items(data)
    return _still_images("photos", what, items, quick, data)


def frames(data: Path, quick: bool) -> int:
    """Still frames of the real clips, labelled by us (``bench_real_frames.tsv``)."""
    items, what = _frame_items(data)
    return _still_images("frames", what, items, quick, data)


def heldout(data: Path, quick: bool, *, section: str = "heldout") -> int:
    """A held-out set's photographs (its row of ``HELDOUT_SETS``: other repositories, labelled blind), scored as
    section ``photos`` is (same detector, grasp model and baselines) except for the fitted models: every image
    is judged by the shipped ``holding.json`` and ``learnt_hands.json`` (``--write-holding``: the fits on
    ``_pool_items``). A pooled set is in those fits and its section says it is NOT independent (as it does when
    a repository of the set is in the pool); each photograph is decoded once (detected and scored from the same
    decode)."""
    from perception_plugins.realhands.evaluate import repository
    from perception_plugins.realhands.holding import MODEL_FILE, default_holding_model
    from perception_plugins.realhands.landmarker import mediapipe_available
    from perception_plugins.realhands.learnt import MODEL_FILE as LEARNT_FILE
    from perception_plugins.realhands.learnt import default_learnt_model
    *_, mark, pooled = _held_out_set(section)
    items, what = _heldout_items(data, section)
    if not items:
        print(f"{section}: skipped ({what})")
        return 0
    if not mediapipe_available():
        print(f"{section}: skipped (MediaPipe not installed: make setup installs it)")
        return 0
    model, learnt = default_holding_model(), default_learnt_model()
    dev = {repository(label.source) for label, _ in _pool_items(data) if not label.source.endswith(f"[{mark}]")}
    shared = sorted({repository(label.source) for label, _ in items} & dev)
    what += (f"; holding from the shipped {MODEL_FILE.name} ({model.note}); row learnt from the shipped "
             f"{LEARNT_FILE.name} ({learnt.note})")
    if pooled:
        what += "; NOT independent: this set is in the pool the shipped models were fitted and chosen on"
    if shared:
        what += f"; NOT independent of the sets the models were fitted on: {', '.join(shared)} in both"
    return _still_images(section, what, items, quick, data, found="detect", holding_for=lambda label: model,
                         learnt_for=lambda label: learnt)


def holding(data: Path, quick: bool) -> int:
    """Can holding be learnt from real hands? The cues of ``realhands.evidence`` (finger geometry from
    the 3-D keypoints; object evidence in the image next to the hand; the share of person pixels around
    the hand in MediaPipe's selfie segmentation) of every hand ``ours`` finds in the photographs and the
    clips' frames, a logistic regression fitted on the hands of all but one repository and scored on
    that one's images (leave-one-source-out; photographs and frames counted apart, each fold fitted on
    both kinds of the other repositories); beside it, on the same images, the generated-hands classifier
    ``ours`` uses and the always-no answer."""
    from perception_plugins.realhands import hand_readings
    from perception_plugins.realhands.evaluate import leave_one_source_out, repository
    from perception_plugins.realhands.evidence import (
        FEATURE_NAMES,
        GEOMETRY,
        IMAGE,
        hand_features,
    )
    from perception_plugins.realhands.landmarker import mediapipe_available
    if not mediapipe_available():
        print("holding: skipped (MediaPipe not installed: make setup installs it)")
        return 0
    photo_items, what = _photo_items(data)
    frame_items, what2 = _frame_items(data)
    found = _ours_detections(data)
    images, ours = [], {}
    for label, load in photo_items + frame_items:
        image = load()
        hands, mask, _ = found[label]
        images.append((label, [hand_features(image, h.keypoints, h.world, mask) for h in hands
                               if h.keypoints is not None]))
        if label.holding is not None:
            readings = hand_readings(image, hands, holding=False)          # the generated-hands classifier
            key = (repository(label.source), _kind(label))
            t = ours.setdefault(key, [0, 0])
            t[0] += any(r.grasp is not None and r.grasp.holding for r in readings) == label.holding
            t[1] += 1
    print(f"holding: {what}; {what2}; {sum(len(rows) for _, rows in images)} hands with keypoints")
    col = FEATURE_NAMES.index
    sets = {"geometry": [col(n) for n in GEOMETRY], "image": [col(n) for n in IMAGE],
            "all cues": list(range(len(FEATURE_NAMES))), "flex_thumb": [col("flex_thumb")],
            "person": [col("person_ring")], "person+thumb": [col("person_ring"), col("flex_thumb")]}
    print(f"{'held-out fold':44s} {'images':>6s} {'always-no':>10s} {'ours (generated)':>17s} "
          + " ".join(f"{name:>13s}" for name in sets))
    runs = [("leave one repository out: " + kind, None, lambda label, kind=kind: _kind(label) == kind)
            for kind in ("photographs", "clip frames")]
    # (no "[extra] held out" run: the extra photographs come from repositories the rest has too,
    # open-mmlab/mmpose and google-ai-edge/mediapipe-samples, so a fit on the rest has seen their sources)
    for title, fold, scored in runs:
        tables = {name: leave_one_source_out(images, cols, fold=fold, scored=scored) for name, cols in sets.items()}
        print(f"-- {title}")
        rows = [(h.fold, h.total, h.always_no) for h in tables["all cues"]]
        kind = title.rsplit(": ", 1)[-1]
        gen_all = [0, 0]
        for i, (name, total, no) in enumerate(rows):
            if not total:
                continue
            gen = ours.get((name, kind)) if fold is None else None
            if gen:
                gen_all = [gen_all[0] + gen[0], gen_all[1] + gen[1]]
            print(f"{name[:44]:44s} {total:6d} {_pct(no, total):>10s} {_pct(*gen) if gen else '':>17s} "
                  + " ".join(f"{_pct(t[i].correct, t[i].total):>13s}" for t in tables.values()))
        total, no = sum(r[1] for r in rows), sum(r[2] for r in rows)
        print(f"{'ALL (sum of folds)':44s} {total:6d} {_pct(no, total):>10s} "
              f"{_pct(*gen_all) if fold is None else '':>17s} "
              + " ".join(f"{_pct(sum(h.correct for h in t), total):>13s}" for t in tables.values()))
    print("(an image holds when any hand's p >= 0.5; training hands: every hand of a not-holding image, the one "
          "hand of a holding image that has one; the semi-synthetic ContactPose composite is a fold of its own; "
          "'person': the share of selfie-segmentation person pixels in a ring around the hand)")
    return 0

#: the learnt model's column sets tried by section ``learnt`` (each under leave one repository out, the other
#: part at the stored fit's columns); the stored fit's own are ``realhands.learnt.HOLDING_COLUMNS`` and
#: ``POWER_COLUMNS``
LEARNT_TRIED = {
    "holding": {
        "appearance": ("app_hold",),
        "app+kp": ("app_hold", "kp_hold"),
        "app+kp+object": ("app_hold", "kp_hold", "gap_object", "pinch_object"),
        "app+kp+person": ("app_hold", "kp_hold", "person_ring"),
        "app+kp+size": ("app_hold", "kp_hold", "rel_size"),
        "app+kp+geometry": ("app_hold", "kp_hold", "flex_thumb", "flex_index", "flex_middle", "flex_ring", "flex_pinky",
                            "thumb_index", "thumb_tips", "tips_palm"),
        "app+kp+object+person": ("app_hold", "kp_hold", "gap_object", "pinch_object", "person_ring"),
        "person+thumb": ("person_ring", "flex_thumb"),
        "app+person": ("app_hold", "person_ring"),
        "app+person+thumb": ("app_hold", "person_ring", "flex_thumb"),
        "object cue": ("gap_object", "pinch_object"),
        "app+object": ("app_hold", "gap_object", "pinch_object"),
        "app+person+object": ("app_hold", "person_ring", "gap_object", "pinch_object"),
        "geometry": ("flex_thumb", "flex_index", "flex_middle", "flex_ring", "flex_pinky", "thumb_index",
                     "thumb_tips", "tips_palm"),
        "keypoint classifier": ("kp_hold",),
        "image cues": ("gap", "gap_unlike_hand", "ring_unlike_hand", "gap_vs_ring", "gap_edges",
                       "pinch_unlike_hand", "pinch_gap", "gap_object", "pinch_object", "gap_texture"),
    },
    "power": {
        "appearance": ("app_power",),
        "keypoint classifier": ("kp_power",),
        "app+kp": ("app_power", "kp_power"),
        "thumb gap": ("thumb_index", "thumb_tips"),
        "geometry": ("flex_thumb", "flex_index", "flex_middle", "flex_ring", "flex_pinky", "thumb_index",
                     "thumb_tips", "tips_palm"),
        "app+geometry": ("app_power", "flex_thumb", "flex_index", "flex_middle", "flex_ring", "flex_pinky",
                         "thumb_index", "thumb_tips", "tips_palm"),
    },
}
_CV_SETS = ("dev photos", "dev frames", "held-out 1", "held-out 2", "held-out 3")
#: the grid the stored fit is chosen from (``_choose_learnt``): holding column sets (``LEARNT_TRIED``) x holder
#: rules x holding model (kind, class-balanced), then power column sets x power model (kind, class-balanced,
#: threshold: power where P(power) >= it, so a threshold under 0.5 says precision only when the fit is sure);
#: the stored fit is its choice on the whole pool, and the nested row of section ``learnt`` that choice made
#: again inside each outer fold
LEARNT_GRID = {"holding": ("appearance", "app+kp", "app+object", "app+kp+object", "object cue", "app+kp+geometry"),
               "holder": ("one", "largest"),
               "holding model": (("logistic", True), ("logistic", False), ("tree", True)),
               "power": ("appearance", "thumb gap", "keypoint classifier", "app+kp"),
               "power model": (("logistic", True, 0.5), ("logistic", False, 0.5), ("logistic", False, 0.3),
                               ("logistic", False, 0.15), ("tree", False, 0.5))}


def _grid_answers(images, choice, group) -> dict:
    """label → (holding, class) of each of ``images`` from a fit of ``choice`` on the other groups' images."""
    from perception_plugins.realhands import learnt
    from perception_plugins.realhands.evaluate import leave_one_group_out
    return dict(leave_one_group_out(images, lambda train: _fit_learnt(train, choice),
                                    lambda model, r: learnt.image_answer(model, r) if model else (False, "rest"),
                                    group=group))


def _right(answers) -> tuple[int, int]:
    """(holding right, power/precision right) of per-image answers label → (holding, class)."""
    return (sum(h == label.holding for label, (h, _) in answers.items() if label.holding is not None),
            sum(c == label.grasp_class for label, (_, c) in answers.items() if label.grasp_class in ("power", "precision")))


def _choose_learnt(images, folds: int = 4):
    """The ``learnt.LearntChoice`` of ``LEARNT_GRID`` with the most right answers under grouped cross-validation
    on ``images`` (repositories dealt into ``folds`` folds in sorted order): first the holding columns, holder
    and model by holding accuracy (ties: power/precision; the power part the stored fit's), then, with them,
    the power columns and model by power/precision accuracy (ties: holding); ties left in the grid's order."""
    from dataclasses import replace

    from perception_plugins.realhands import learnt
    from perception_plugins.realhands.evaluate import repository
    repos = sorted({repository(label.source) for label, _ in images})
    deal = {repo: k % folds for k, repo in enumerate(repos)}

    def group(label):
        return deal[repository(label.source)]

    tried, power = LEARNT_TRIED["holding"], LEARNT_TRIED["power"]
    first = [replace(learnt.STORED, holding=tried[h], holder=holder, holding_kind=kind, holding_balanced=balanced)
             for h in LEARNT_GRID["holding"] for holder in LEARNT_GRID["holder"]
             for kind, balanced in LEARNT_GRID["holding model"]]
    score = {c: _right(_grid_answers(images, c, group)) for c in first}
    best = max(first, key=lambda c: (score[c], -first.index(c)))
    second = [replace(best, power=power[p], power_kind=kind, power_balanced=balanced, power_threshold=t)
              for p in LEARNT_GRID["power"] for kind, balanced, t in LEARNT_GRID["power model"]]
    score = {c: _right(_grid_answers(images, c, group))[::-1] for c in second}
    return max(second, key=lambda c: (score[c], -second.index(c)))


def _cv_line(name: str, answers: dict) -> str:
    """One row of section ``learnt``: holding and power/precision per set and over all (``evaluate.score``
    of the per-image answers label → (holding, class))."""
    from perception_plugins.realhands.evaluate import ImageResult, score
    cells = []
    for which in _CV_SETS + ("ALL",):
        sc = score(ImageResult(label, 0, h, c, 0.0) for label, (h, c) in answers.items()
                   if which == "ALL" or _set_of(label) == which)
        cells.append(f"{_pct(sc.holding_correct, sc.holding_total):>12s} {_pct(sc.pp_correct, sc.pp_total):>12s}")
    return f"{name[:30]:30s} " + " | ".join(cells)


def _nested_answers(rows) -> tuple[dict, dict]:
    """(label → (holding, class), choice → how many outer folds chose it): leave one repository out over
    ``rows`` = [(label, hand rows)...], each outer fold's ``learnt.LearntChoice`` made by ``_choose_learnt`` on
    that fold's training images only (its inner folds deal the training repositories), then fitted on them."""
    from perception_plugins.realhands import learnt
    from perception_plugins.realhands.evaluate import leave_one_group_out
    chosen = {}

    def nested_fit(train):
        choice = _choose_learnt(train)
        chosen[choice] = chosen.get(choice, 0) + 1
        return _fit_learnt(train, choice)

    answers = dict(leave_one_group_out(rows, nested_fit, lambda model, r: learnt.image_answer(model, r) if model
                                       else (False, "rest")))
    return answers, chosen


def learnt_cv(data: Path, quick: bool) -> int:
    """Holding and power/precision learnt from real photographs, measured leave one repository out over the
    development photographs and frames and the pooled held-out sets 1-3 together (``_pool_items``; group =
    ``source_repo``): each image answered by a model fitted on the other repositories' images only
    (``evaluate.leave_one_group_out``), per set, beside always-no, always-yes (power), ``ours`` (keypoint
    types, person+thumb holding fitted per fold the same way), ``appearance`` (nothing fitted) and the shipped
    ``learnt_hands.json`` (in sample wherever its fit read the set: its note says which) on the same hands; the
    stored choice (``learnt.STORED``); the NESTED row, the honest figure of choosing: ``_choose_learnt`` made
    again inside each outer fold on its own training repositories; then each tried column set and model
    (``LEARNT_TRIED``, ``LEARNT_GRID``). An image's answer is ``evaluate.image_truth``'s rule."""
    from dataclasses import replace

    from perception_plugins.realhands import hand_readings, learnt
    from perception_plugins.realhands.evaluate import (
        image_truth,
        leave_one_group_out,
        repository,
    )
    from perception_plugins.realhands.landmarker import mediapipe_available
    if not mediapipe_available():
        print("learnt: skipped (MediaPipe not installed: make setup installs it)")
        return 0
    items = _pool_items(data)
    found = _ours_detections(data)
    folds = _fold_holding(data)
    cues = _pool_cues(data)
    rows = _learnt_rows(data)
    shipped = learnt.default_learnt_model()
    base = {"always-no": {}, "always-yes": {}, "keypoints (ours)": {}, "appearance": {}, "learnt as shipped": {}}
    for label, r, look in cues:
        hands, mask, _ = found[label]
        base["always-no"][label], base["always-yes"][label] = (False, "rest"), (True, "power")
        base["keypoints (ours)"][label] = image_truth(hand_readings(None, hands, mask=mask,
                                                                    holding=folds.get(repository(label.source)) or False))
        base["appearance"][label] = look
        base["learnt as shipped"][label] = learnt.image_answer(shipped, r)

    def cv(choice):
        return dict(leave_one_group_out(rows, lambda train: _fit_learnt(train, choice),
                                        lambda model, r: learnt.image_answer(model, r) if model else (False, "rest")))

    counts = {which: sum(_set_of(label) == which for label, _ in items) for which in _CV_SETS}
    print(f"learnt: leave one repository out over {len(items)} images "
          f"({', '.join(f'{k} {v}' for k, v in counts.items())}; "
          f"{len({repository(label.source) for label, _ in items})} repositories, "
          f"{sum(len(r) for _, r in rows)} hands); each cell holding, power/precision")
    print(f"{'method':30s} " + " | ".join(f"{which:>25s}" for which in _CV_SETS + ("ALL",)))
    for name, answers in base.items():
        print(_cv_line(name, answers))
    print(f"  (learnt as shipped: {shipped.note})")
    print(_cv_line("learnt (stored choice)", cv(learnt.STORED)))
    nested, chosen = _nested_answers(rows)
    print(_cv_line("NESTED (chosen in each fold)", nested))
    print("  (nested: each outer fold's choice made from LEARNT_GRID by 4-fold grouped CV on its own training "
          "repositories; chosen: " + "; ".join(f"{c.describe()} x{n}"
                                               for c, n in sorted(chosen.items(), key=lambda kv: -kv[1])) + ")")
    whole = _choose_learnt(list(rows))
    print(f"  the grid's choice on the whole pool: {whole.describe()}")
    print(_cv_line("whole-pool choice (not nested)", cv(whole)))
    print(f"  stored: {learnt.STORED.describe()}")
    print(f"-- holding columns tried (the rest as stored: {learnt.STORED.describe()})")
    for name, columns in LEARNT_TRIED["holding"].items():
        print(_cv_line(name, cv(replace(learnt.STORED, holding=columns))))
    for kind, balanced in LEARNT_GRID["holding model"]:
        print(_cv_line(f"holding {kind}{' balanced' if balanced else ''}",
                       cv(replace(learnt.STORED, holding_kind=kind, holding_balanced=balanced))))
    print("-- power/precision tried (the rest as stored)")
    for name, columns in LEARNT_TRIED["power"].items():
        print(_cv_line(name, cv(replace(learnt.STORED, power=columns))))
    for kind, balanced, t in LEARNT_GRID["power model"]:
        print(_cv_line(f"power {kind}{' balanced' if balanced else ''} t={t:g}",
                       cv(replace(learnt.STORED, power_kind=kind, power_balanced=balanced, power_threshold=t))))
    return 0


def _kind(label) -> str:
    return "clip frames" if label.source.endswith("(video frames)") else "photographs"


def _still_images(section: str, what: str, items, quick: bool, data: Path, *, found=None, holding_for=None,
                  learnt_for=None) -> int:
    """Score ``items`` per source. ``found``: their detections (``_detect_all``; default the pool's,
    ``_ours_detections``; ``"detect"``: each image detected here, from the decode it is scored on); ``holding_for(label)`` / ``learnt_for(label)``: the holding model and the learnt
    model that judge an image (default the folds fitted without its repository, ``_fold_holding`` and
    ``_fold_learnt``)."""
    from perception_plugins.realhands import (
        MEDIAPIPE_ALONE,
        PASSES,
        HandDetector,
        hand_readings,
        read_hands,
    )
    from perception_plugins.realhands.evaluate import (
        ImageResult,
        image_truth,
        power_or_precision,
        repository,
        score,
    )
    from perception_plugins.realhands.landmarker import mediapipe_available
    from perception_plugins.realhands.learnt import learnt_readings
    if not mediapipe_available():
        print(f"{section}: skipped (MediaPipe not installed: make setup installs it)")
        return 0
    labels = [label for label, _ in items]
    from perception_plugins.hands.skeleton import default_skeleton_model
    from perception_plugins.realhands.grasp import (
        default_appearance_model,
        default_grasp_model,
    )
    default_grasp_model()                 # trained once on generated hands, outside the timings
    default_appearance_model()            # trained once on rendered patches (or read from the cache), likewise
    default_skeleton_model(3)
    t0 = time.perf_counter()
    hog = _hog_model(quick)
    hog_train = time.perf_counter() - t0
    detectors = {"ours-all": HandDetector(PASSES), "mediapipe": HandDetector(MEDIAPIPE_ALONE)}
    if found is None:
        found = _ours_detections(data)
    elif found == "detect":
        from perception_plugins.realhands import DEFAULT_PASSES
        ours_detector = HandDetector(DEFAULT_PASSES)
        found = None
    if holding_for is None:
        folds = _fold_holding(data)

        def holding_for(label):
            return folds.get(repository(label.source)) or False
    if learnt_for is None:
        learnt_folds = _fold_learnt(data)

        def learnt_for(label):
            return learnt_folds.get(repository(label.source))
    results = defaultdict(list)
    ours = {}
    for label, load in items:
        image = load()
        hands, mask, seconds = found[label] if found is not None else _detect_one(ours_detector, image)
        fold = holding_for(label)
        t = time.perf_counter()
        readings = hand_readings(image, hands, holding=fold, mask=mask)
        seconds += time.perf_counter() - t
        ours[label] = readings
        t = time.perf_counter()
        look = hand_readings(image, hands, grasp_from="appearance")
        look_seconds = seconds + time.perf_counter() - t
        t = time.perf_counter()
        mixed = hand_readings(image, hands, holding=fold, mask=mask, grasp_from="appearance+person")
        mixed_seconds = seconds + time.perf_counter() - t
        t = time.perf_counter()
        chosen = learnt_for(label)
        learnt = learnt_readings(image, hands, mask=mask, model=chosen) if chosen is not None else ()
        learnt_seconds = seconds + time.perf_counter() - t
        runs = [("ours", readings, seconds), ("appearance", look, look_seconds), ("app+person", mixed, mixed_seconds),
                ("learnt", learnt, learnt_seconds),
                ("ours-gen", hand_readings(image, hands, holding=False), seconds)]
        for name, det in detectors.items():
            t = time.perf_counter()
            runs.append((name, read_hands(image, det, holding=fold, mask=mask), time.perf_counter() - t))
        for name, rs, secs in runs:
            holding, cls = image_truth(rs)
            results[name].append(ImageResult(label, len(rs), holding, cls, secs, power_or_precision(rs)))
        results["always-no"].append(ImageResult(label, 0, False, "rest", 0.0))
        results["always-yes"].append(ImageResult(label, 0, True, "power", 0.0))
        t = time.perf_counter()
        holding, cls = _hog_read(hog, image, [r.hand for r in readings])
        results["hog"].append(ImageResult(label, len(readings), holding, cls, seconds + time.perf_counter() - t))
        t = time.perf_counter()
        holding, cls = _skeleton_read(readings)
        results["skeleton4"].append(ImageResult(label, len(readings), holding, cls,
                                                seconds + time.perf_counter() - t))
    sources = sorted({lab.source for lab in labels})
    real = [s for s in sources if "semi-synthetic" not in s]
    print(f"{section}: {what} (HoG baseline trained in {hog_train:.1f} s on rendered patches)")
    head = (f"{'source':44s} {'method':10s} {'hands found/labelled':>21s} {'precision':>9s} {'recall':>7s} "
            f"{'holding acc':>16s} {'pow/prec/rest acc':>17s} {'power/prec acc':>15s} {'given holding':>14s} "
            f"{'s/image':>8s}")
    print(head)
    groups = [(s, [s]) for s in sources] + [("ALL REAL", real)] * (len(real) > 1 or len(sources) > 1)
    for title, members in groups:
        for method in ("ours", "appearance", "app+person", "learnt", "ours-gen", "ours-all", "mediapipe", "skeleton4", "hog", "always-no",
                       "always-yes"):
            rs = [r for r in results[method] if r.label.source in members]
            sc = score(rs)
            print(f"{title[:44]:44s} {method:10s} {sc.true_pos:>4d} of {sc.found:>3d} / {sc.labelled_hands:>3d} "
                  f"{_fmt(sc.precision):>12s} {_fmt(sc.recall):>7s} {_pct(sc.holding_correct, sc.holding_total):>16s} "
                  f"{_pct(sc.class_correct, sc.class_total):>17s} {_pct(sc.pp_correct, sc.pp_total):>15s} "
                  f"{_pct(sc.given_correct, sc.given_total):>14s} {sc.seconds / max(sc.images, 1):8.2f}")
    _failures(results["ours"], ours)
    print("goals on real photographs: hand recall >= 85%, holding accuracy >= 85%, power/precision >= 80%")
    print("('given holding': power vs precision on the labelled power/precision images, from the hand most likely to "
          "hold whether or not it was judged to hold: the grasp type apart from holding; grasp-model rows only)")
    print("(skeleton4 and hog classify the hands 'ours' found: their detection columns repeat ours, their time "
          "adds their own; times are wall-clock on this machine, whatever else runs on it)")
    return 0


def _hand_line(reading) -> str:
    """One hand of 'ours' in the failure list: size, the view that found it, holding p (and from what),
    the grasp type said and P(power | holding) of its belief."""
    from reasoner.observations import GraspClass, RobotGrasp, grasp_class
    h, g = reading.hand, reading.grasp
    where = f"{int(h.size)} px ({h.view})"
    if g is None:
        return f"{where}: no keypoints, no grasp"
    power = sum(g.belief[t.code] for t in RobotGrasp if grasp_class(t) == GraspClass.POWER)
    precision = sum(g.belief[t.code] for t in RobotGrasp if grasp_class(t) == GraspClass.PRECISION)
    share = power / (power + precision) if power + precision > 0 else float("nan")
    return (f"{where}: p_holding {g.p_holding:.2f} ({reading.holding_from}) {g.grasp}, "
            f"P(power|holding) {share:.2f}")


def _failures(results, readings=None) -> None:
    """Per image, what 'ours' got wrong: hands missed or extra (count match), holding, class; with
    ``readings`` (label → ours' hand readings) each found hand's size, holding p and grasp below it."""
    bad, lines = [], []
    for r in results:
        lab, why = r.label, []
        if r.found != lab.hands:
            why.append(f"found {r.found} of {lab.hands} hands")
        if lab.holding is not None and r.holding != lab.holding:
            why.append(f"holding {'yes' if r.holding else 'no'} (label {'yes' if lab.holding else 'no'})")
        if lab.grasp_class is not None and r.grasp_class != lab.grasp_class:
            why.append(f"class {r.grasp_class} (label {lab.grasp_class})")
        if why:
            bad.append(lab)
            lines.append(f"  {Path(lab.file).name:44s} {'; '.join(why)}  [{lab.source}]")
            lines += [f"      hand {k}: {_hand_line(reading)}" for k, reading in enumerate((readings or {}).get(lab, ()), 1)]
    print(f"where 'ours' fails ({len(bad)} of {len(results)} images):")
    print("\n".join(lines) if lines else "  nowhere")


SECTIONS = {"photos": photos, "frames": frames, "holding": holding, "learnt": learnt_cv,
            **{row[0]: partial(heldout, section=row[0]) for row in HELDOUT_SETS}}
# the video sections (fps at native resolution, calibration/ECE, consequence P/R per generator)
from real_video import SECTIONS as _VIDEO_SECTIONS

SECTIONS.update(_VIDEO_SECTIONS)
#: sections run only when named (``--section heldout``): the held-out photographs are scored on purpose only
ON_REQUEST = tuple(row[0] for row in HELDOUT_SETS)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--quick", action="store_true", help="smaller baseline training set")
    ap.add_argument("--section", nargs="*", choices=sorted(SECTIONS), default=None,
                    help=f"default: all but {', '.join(ON_REQUEST)} (run only when named)")
    ap.add_argument("--write-holding", action="store_true",
                    help="fit the holding model and the learnt model on every labelled image of the development "
                         "set and held-out sets 1-3 (never held-out set 4), write holding.json and "
                         "learnt_hands.json, then stop, or run the --section named (detections shared)")
    args = ap.parse_args()
    if not (args.data / "MANIFEST.tsv").is_file():
        print(f"bench_real: skipped ({args.data} has no MANIFEST.tsv)")
        return 0
    if args.write_holding:
        wrote = write_holding_model(args.data)
        if wrote or args.section is None:
            return wrote
    failed = 0
    for name in args.section or [name for name in SECTIONS if name not in ON_REQUEST]:
        print(f"\n--- {name}")
        failed += SECTIONS[name](args.data, args.quick)
    return failed


if __name__ == "__main__":
    sys.exit(main())
