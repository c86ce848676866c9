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

Section ``heldout`` (only when named: ``--section heldout``) scores the photographs of
``benchmarks/realdata_heldout.tsv`` (images in ``../realdata_heldout`` beside the data folder; other
repositories, labelled blind) the way ``photos`` does, holding judged by the shipped ``holding.json``
(fitted on the development set only: ``--write-holding`` and the folds never read the held-out images).
Section ``heldout2`` (``--section heldout2``) scores the second held-out set the same way:
``benchmarks/realdata_heldout2.tsv``, images in ``../realdata_heldout2``.

The one model fitted on real photographs is the holding model; its figures here are leave one
repository out (each image judged by a fit that has not seen its repository). Everything else is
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
from functools import lru_cache
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

DEFAULT_DATA = HERE.parent.parent / "shared" / "realdata"
#: further labelled real photographs: the images beside the data folder (never committed), their labels
#: in the project (MANIFEST.tsv's columns plus commit and sha256; its header says how to rebuild the folder)
EXTRA_NAME = "realdata_extra"
EXTRA_LABELS = HERE / "realdata_extra.tsv"
#: the held-out photographs (other repositories, labelled blind): images beside the data folder, labels in the
#: project; scored by section ``heldout`` only, never part of a fit (``--write-holding`` and the folds read
#: ``_photo_items`` and ``_frame_items``, which do not include them)
HELDOUT_NAME = "realdata_heldout"
HELDOUT_LABELS = HERE / "realdata_heldout.tsv"
#: the second held-out set (built after the appearance rule was fixed on the first: ``realhands.grasp``),
#: scored by section ``heldout2`` the same way
HELDOUT2_NAME = "realdata_heldout2"
HELDOUT2_LABELS = HERE / "realdata_heldout2.tsv"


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
    from perception_plugins.realhands.images import read_image
    items = [(label, lambda label=label: read_image(data / label.file)) for label in read_manifest(data)]
    what = f"{len(items)} labelled photographs from {data}"
    extra = data.parent / EXTRA_NAME
    labels = read_manifest(extra, EXTRA_LABELS)
    present = [label for label in labels if (extra / label.file).is_file()]
    if present:
        more = [(replace(label, source=f"{label.source} [extra]"), lambda label=label: read_image(extra / label.file))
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


def _heldout_items(data: Path, name: str | None = None, labels_file: Path | None = None, mark: str = "held out"):
    """(items, description): the held-out photographs of ``labels_file`` (default
    ``benchmarks/realdata_heldout.tsv``) whose images lie in folder ``name`` beside the data folder (sources
    marked ``[mark]``); no items when the label file or the images are absent. (Defaults read at call time.)"""
    from dataclasses import replace

    from perception_plugins.realhands.evaluate import read_manifest
    from perception_plugins.realhands.images import read_image
    folder = data.parent / (name or HELDOUT_NAME)
    labels_file = labels_file or HELDOUT_LABELS
    if not labels_file.is_file():
        return [], f"no {labels_file.name}"
    labels = read_manifest(folder, labels_file)
    present = [label for label in labels if (folder / label.file).is_file()]
    items = [(replace(label, source=f"{label.source} [{mark}]"), lambda label=label: read_image(folder / label.file))
             for label in present]
    what = f"{len(items)} held-out photographs from {folder}"
    if len(present) < len(labels):
        what += f" ({len(labels) - len(present)} of the {len(labels)} labelled in {labels_file.name} missing)"
    return items, what


def _detect_all(items) -> dict:
    """label → (hands, person mask as 0/1 uint8, detection seconds) of ``ours`` (``DEFAULT_PASSES``) on ``items``."""
    import numpy as np

    from perception_plugins.realhands import DEFAULT_PASSES, HandDetector
    from perception_plugins.realhands.holding import person_mask
    detector = HandDetector(DEFAULT_PASSES)
    out = {}
    for label, load in items:
        image = load()
        t = time.perf_counter()
        hands = detector.detect(image)
        seconds = time.perf_counter() - t
        out[label] = (hands, (person_mask(image) >= 0.5).astype(np.uint8), seconds)
    return out


@lru_cache(maxsize=2)
def _ours_detections(data: Path) -> dict:
    """``_detect_all`` on every labelled photograph and clip frame of the development set, detected once for
    every section (and the holding folds)."""
    return _detect_all(_photo_items(data)[0] + _frame_items(data)[0])


def _holding_rows(data: Path) -> list:
    """[(label, [holding cues of each hand with keypoints])] of every labelled photograph and frame."""
    from perception_plugins.realhands.holding import hand_cues
    found = _ours_detections(data)
    return [(label, [hand_cues(h.keypoints, h.world, found[label][1]) for h in found[label][0]
                     if h.keypoints is not None])
            for label, _ in _photo_items(data)[0] + _frame_items(data)[0]]


@lru_cache(maxsize=2)
def _fold_holding(data: Path) -> dict:
    """repository → the holding model (``realhands.holding``) fitted on the hands of every *other*
    repository's labelled photographs and frames (None when those lack a class): what ``ours`` is scored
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


def write_holding_model(data: Path) -> int:
    """Fit the holding model on the hands of all labelled photographs and frames and write it to
    ``perception_plugins/realhands/holding.json`` (what ``mirror hands`` uses)."""
    import numpy as np

    from perception_plugins.realhands.evaluate import holding_training_rows
    from perception_plugins.realhands.holding import (
        MODEL_FILE,
        HoldingModel,
        write_model,
    )
    images = _holding_rows(data)
    x, y = holding_training_rows(images, [0, 1])
    model = HoldingModel.fit(x, y, note=f"fitted by benchmarks/bench_real.py --write-holding on {len(y)} hands "
                                        f"({int(y.sum())} holding) of {len(images)} labelled real photographs and clip "
                                        f"frames of ../shared/{data.name} and ../shared/{EXTRA_NAME}")
    write_model(model)
    print(f"wrote {MODEL_FILE}: {model.note}; coef {np.round(model.coef, 3).tolist()}, "
          f"intercept {model.intercept:.3f}")
    return 0


def photos(data: Path, quick: bool) -> int:
    """The photographs of MANIFEST.tsv and ``realdata_extra``."""
    items, what = _photo_items(data)
    return _still_images("photos", what, items, quick, data)


def frames(data: Path, quick: bool) -> int:
    """Still frames of the real clips, labelled by us (``bench_real_frames.tsv``)."""
    items, what = _frame_items(data)
    return _still_images("frames", what, items, quick, data)


def heldout(data: Path, quick: bool, *, section: str = "heldout", name: str | None = None,
            labels_file: Path | None = None, mark: str = "held out") -> int:
    """The held-out photographs (``realdata_heldout.tsv``: other repositories, labelled blind), scored as
    section ``photos`` is (same detector, grasp model and baselines) except for holding: every image is
    judged by the shipped ``holding.json``, the fit on the development set (``--write-holding``), which
    never saw these images."""
    from perception_plugins.realhands.evaluate import repository
    from perception_plugins.realhands.holding import MODEL_FILE, default_holding_model
    from perception_plugins.realhands.landmarker import mediapipe_available
    items, what = _heldout_items(data, name, labels_file, mark)
    if not items:
        print(f"{section}: skipped ({what})")
        return 0
    if not mediapipe_available():
        print(f"{section}: skipped (MediaPipe not installed: make setup installs it)")
        return 0
    model = default_holding_model()
    dev = {repository(label.source) for label, _ in _photo_items(data)[0] + _frame_items(data)[0]}
    shared = sorted({repository(label.source) for label, _ in items} & dev)
    what += f"; holding from the shipped {MODEL_FILE.name} ({model.note})"
    if shared:
        what += f"; NOT independent of the development set: {', '.join(shared)} in both"
    return _still_images(section, what, items, quick, data, found=_detect_all(items), holding_for=lambda label: model)


def heldout2(data: Path, quick: bool) -> int:
    """The second held-out set (``realdata_heldout2.tsv``, images in ``../realdata_heldout2``), scored by
    ``heldout``'s code: row ``appearance`` is the rule fixed on the first set before this one was scored."""
    return heldout(data, quick, section="heldout2", name=HELDOUT2_NAME, labels_file=HELDOUT2_LABELS, mark="held out 2")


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


def _kind(label) -> str:
    return "clip frames" if label.source.endswith("(video frames)") else "photographs"


def _still_images(section: str, what: str, items, quick: bool, data: Path, *, found=None, holding_for=None) -> int:
    """Score ``items`` per source. ``found``: their detections (``_detect_all``; default the development
    set's, ``_ours_detections``); ``holding_for(label)``: the holding model that judges an image (default the
    fold fitted without its repository, ``_fold_holding``)."""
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
    if holding_for is None:
        folds = _fold_holding(data)

        def holding_for(label):
            return folds.get(repository(label.source)) or False
    results = defaultdict(list)
    ours = {}
    for label, load in items:
        image = load()
        hands, mask, seconds = found[label]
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
        runs = [("ours", readings, seconds), ("appearance", look, look_seconds), ("app+person", mixed, mixed_seconds),
                ("ours-gen", hand_readings(image, hands, holding=False), seconds)]
        for name, det in detectors.items():
            t = time.perf_counter()
            runs.append((name, read_hands(image, det, holding=fold, mask=mask), time.perf_counter() - t))
        for name, rs, secs in runs:
            holding, cls = image_truth(rs)
            results[name].append(ImageResult(label, len(rs), holding, cls, secs, power_or_precision(rs)))
        results["always-no"].append(ImageResult(label, 0, False, "rest", 0.0))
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
        for method in ("ours", "appearance", "app+person", "ours-gen", "ours-all", "mediapipe", "skeleton4", "hog", "always-no"):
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


SECTIONS = {"photos": photos, "frames": frames, "holding": holding, "heldout": heldout, "heldout2": heldout2}
# the video sections (fps at native resolution, calibration/ECE, consequence P/R per generator)
from real_video import SECTIONS as _VIDEO_SECTIONS

SECTIONS.update(_VIDEO_SECTIONS)
#: sections run only when named (``--section heldout``): the held-out photographs are scored once, on purpose
ON_REQUEST = ("heldout", "heldout2")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--quick", action="store_true", help="smaller baseline training set")
    ap.add_argument("--section", nargs="*", choices=sorted(SECTIONS), default=None,
                    help=f"default: all but {', '.join(ON_REQUEST)} (run only when named)")
    ap.add_argument("--write-holding", action="store_true",
                    help="fit the holding model on all labelled photographs and frames of the development set "
                         "(never the held-out ones), write holding.json, stop")
    args = ap.parse_args()
    if not (args.data / "MANIFEST.tsv").is_file():
        print(f"bench_real: skipped ({args.data} has no MANIFEST.tsv)")
        return 0
    if args.write_holding:
        return write_holding_model(args.data)
    failed = 0
    for name in args.section or [name for name in SECTIONS if name not in ON_REQUEST]:
        print(f"\n--- {name}")
        failed += SECTIONS[name](args.data, args.quick)
    return failed


if __name__ == "__main__":
    sys.exit(main())
