"""The appearance grasp model (``realhands.grasp.AppearanceGraspModel``: the HoG baseline on a hand's crop),
``hand_readings(grasp_from="appearance")`` and bench_real's second held-out section, without MediaPipe or
any photograph."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from perception_plugins.realhands import grasp as gm
from reasoner.observations import Hand

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def patches():
    from perception_plugins.grasp.patches import render_hand_patches
    return render_hand_patches("robot6", 3, size=64, seed=11)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """(cache folder, model) of a small appearance model (8 patches a type)."""
    folder = tmp_path_factory.mktemp("appearance")
    return folder, gm.appearance_model(8, 0, cache=folder)


def test_the_estimate_is_the_svms_one_vs_rest_answer(small, patches):
    _, model = small
    images, _ = patches
    for crop in images:
        e = model.estimate_crop(crop)
        d = model.hog.svm.decision_function(model.hog.histograms([crop]))[0]
        best = str(model.hog.svm.classes_[int(np.argmax(d))])
        assert e.holding == (best != "Rest") == (e.p_holding >= 0.5)
        assert e.grasp == best
        assert sum(e.belief[c] for c in gm.CODES) == pytest.approx(1.0)
        assert e.belief["Rest"] == pytest.approx(1.0 - e.p_holding) and e.p == pytest.approx(e.belief[e.grasp])


def test_the_cached_model_answers_as_the_trained_one_and_bad_files_retrain(small, patches, monkeypatch):
    folder, trained = small
    images, _ = patches
    files = list(folder.glob("grasp-appearance-*.npz"))
    assert len(files) == 1 and gm.appearance_key(8, 0)[:24] in files[0].name
    calls = []
    real_train = gm._appearance_train
    monkeypatch.setattr(gm, "_appearance_train", lambda *a: calls.append(a) or real_train(*a))
    cached = gm.appearance_model(8, 0, cache=folder)                 # read back, SVM refitted, not rendered
    assert calls == []
    assert [cached.estimate_crop(c) for c in images] == [trained.estimate_crop(c) for c in images]
    assert gm.appearance_key(9, 0) != gm.appearance_key(8, 0)
    # a truncated file: a warning naming it, retrained and rewritten
    good = files[0].read_bytes()
    files[0].write_bytes(good[:100])
    with pytest.warns(RuntimeWarning, match=r"appearance model cache .*grasp-appearance-.*retraining"):
        gm.appearance_model(8, 0, cache=folder)
    assert calls == [(8, 0)] and files[0].read_bytes() == good
    # an unwritable cache folder only warns
    blocker = folder / "file"
    blocker.write_text("x")
    with pytest.warns(RuntimeWarning, match="not written"):
        gm.appearance_model(8, 0, cache=blocker / "sub")


def test_the_numpy_svm_decides_as_scikit_learns_svc(patches):
    from perception_plugins.grasp.hog_baseline import RbfSvm
    trained = gm.appearance_model(8, 0, cache=False).hog                 # scikit-learn's SVC, freshly fitted
    svm = RbfSvm.from_svc(trained.svm)
    images, _ = patches
    hist = trained.histograms(list(images))
    assert np.abs(svm.ovo(hist) - trained.svm._decision_function(hist)).max() < 1e-9
    assert np.abs(svm.decision_function(hist) - trained.svm.decision_function(hist)).max() < 1e-9
    for k in range(len(hist)):                                           # one crop at a time, as the model asks
        assert np.abs(svm.decision_function(hist[k:k + 1]) - trained.svm.decision_function(hist[k:k + 1])).max() < 1e-9
    assert svm.predict(hist).tolist() == [str(c) for c in trained.svm.predict(hist)]
    assert svm.classes_.tolist() == [str(c) for c in trained.svm.classes_]
    back = RbfSvm.from_arrays(svm.arrays())
    assert np.array_equal(back.decision_function(hist), svm.decision_function(hist))
    from reasoner.errors import PerceptionError
    with pytest.raises(PerceptionError, match="missing: svm_gamma"):
        RbfSvm.from_arrays({k: v for k, v in svm.arrays().items() if k != "svm_gamma"})
    with pytest.raises(PerceptionError, match="wrong shape"):
        RbfSvm.from_arrays({**svm.arrays(), "svm_dual": svm.dual[:, :-1]})


def test_a_warm_cache_decides_without_importing_scikit_learn(small, tmp_path):
    import subprocess
    folder, model = small
    code = (f"import sys, numpy as np\n"
            f"from perception_plugins.realhands import grasp\n"
            f"m = grasp.appearance_model(8, 0, cache={str(folder)!r})\n"
            f"crop = (np.arange(64 * 64) % 251).astype(np.uint8).reshape(64, 64)\n"
            f"e = m.estimate_crop(crop)\n"
            f"from perception_plugins.realhands.learnt import appearance_scores\n"
            f"s = appearance_scores(m, np.dstack([crop] * 3), (0, 0, 64, 64))\n"
            f"print(e.grasp, round(e.p_holding, 12), sorted(s), 'sklearn' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120,
                         cwd=Path(__file__).resolve().parents[2])
    assert out.returncode == 0, out.stderr
    crop = (np.arange(64 * 64) % 251).astype(np.uint8).reshape(64, 64)
    e = model.estimate_crop(crop)
    assert out.stdout.split() == [e.grasp, str(round(e.p_holding, 12)), *str(sorted(gm.CODES)).split(), "False"]


def test_a_cache_of_the_previous_layout_is_refitted_once_and_rewritten(small, patches, tmp_path, monkeypatch):
    import io
    folder, model = small
    (path,) = folder.glob("grasp-appearance-*.npz")
    with np.load(path, allow_pickle=False) as z:
        assert {"svm_support", "svm_dual", "svm_intercept", "svm_n_support", "svm_gamma", "svm_classes"} <= set(z.files)
        old = {k: z[k] for k in ("key", "centres", "hist", "labels")}
    buf = io.BytesIO()
    np.savez(buf, **old)
    (tmp_path / path.name).write_bytes(buf.getvalue())
    monkeypatch.setattr(gm, "_appearance_train", lambda *a: pytest.fail("retrained"))
    upgraded = gm.appearance_model(8, 0, cache=tmp_path)                  # SVM refitted on the histograms
    images, _ = patches
    assert [upgraded.estimate_crop(c) for c in images] == [model.estimate_crop(c) for c in images]
    assert (tmp_path / path.name).read_bytes() == path.read_bytes()      # rewritten with the SVM's arrays
    with np.load(path, allow_pickle=False) as z:                         # arrays of another codebook: retrained
        bad = {k: z[k] for k in z.files}
    bad["svm_support"] = bad["svm_support"][:, :-1]
    buf = io.BytesIO()
    np.savez(buf, **bad)
    (tmp_path / path.name).write_bytes(buf.getvalue())
    monkeypatch.undo()
    with pytest.warns(RuntimeWarning, match="retraining"):
        gm.appearance_model(8, 0, cache=tmp_path)
    assert (tmp_path / path.name).read_bytes() == path.read_bytes()


def test_the_crop_is_the_square_around_the_box_scaled_to_64():
    grey = np.zeros((100, 200), np.uint8)
    grey[40:60, 150:170] = 255                                       # a 20-px square
    crop = gm.hand_crop(grey, (150, 40, 170, 60))
    assert crop.shape == (64, 64) and crop[8:56, 8:56].min() == 255   # fills the crop (edges interpolated)
    wide = gm.hand_crop(grey, (140, 40, 180, 60))                     # side 40: the square is half the crop
    assert wide[20:44, 20:44].min() == 255 and wide[:, :12].max() == 0 and wide[:10].max() == 0
    edge = gm.hand_crop(grey, (190, 90, 230, 130))                    # past the corner: edges replicated
    assert edge.shape == (64, 64)


def test_hand_readings_from_appearance_give_every_hand_a_grasp(small, monkeypatch):
    from perception_plugins import realhands
    from perception_plugins.realhands import detect as det
    _, model = small
    monkeypatch.setattr(gm, "default_appearance_model", lambda: model)
    image = np.full((120, 160, 3), 90, np.uint8)
    image[30:80, 40:90] = (60, 120, 200)
    hands = [det.DetectedHand(Hand.RIGHT, (40, 30, 90, 80), None, None, 0.9, 1, "pose")]   # no keypoints
    (r,) = realhands.hand_readings(image, hands, grasp_from="appearance")
    assert r.holding_from == "appearance" and r.grasp == model.estimate(image, hands[0].box)
    j = r.to_json()
    assert j["holding_from"] == "appearance" and j["grasp"] in gm.CODES and j["holding"] == r.grasp.holding
    assert realhands.hand_readings(image, hands)[0].grasp is None      # the keypoint default: no keypoints, no grasp
    with pytest.raises(ValueError, match="grasp_from 'colour'"):
        realhands.hand_readings(image, hands, grasp_from="colour")


@pytest.fixture
def bench(load_benchmark):
    return load_benchmark("bench_real")


def test_the_second_held_out_set_is_scored_by_the_first_ones_code(tmp_path, monkeypatch, bench, capsys):
    import cv2
    data = tmp_path / "realdata"
    data.mkdir()
    folder = tmp_path / "realdata_heldout2"
    (folder / "images").mkdir(parents=True)
    labels = tmp_path / "heldout2.tsv"
    cols = ["file", "source_repo", "realism", "n_hands", "hand_grasps_object", "grasp_kind"]
    rows = [["images/a.jpg", "r/one", "real photo", "1", "yes", "power"], ["images/b.jpg", "r/two", "real photo", "0", "no", "n/a"]]
    labels.write_text("\n".join("\t".join(r) for r in [cols] + rows) + "\n", encoding="utf-8")
    cv2.imwrite(str(folder / "images" / "a.jpg"), np.full((32, 32, 3), 128, np.uint8))       # b.jpg absent
    monkeypatch.setattr(bench, "HELDOUT_SETS", tuple(r[:2] + (labels,) + r[3:] if r[0] == "heldout2" else r
                                                    for r in bench.HELDOUT_SETS))
    seen = {}

    def still(section, what, items, quick, data_, *, found=None, holding_for=None, learnt_for=None):
        seen.update(section=section, what=what, sources=[label.source for label, _ in items],
                    shapes=[load().shape for _, load in items], found=found)
        return 0

    monkeypatch.setattr(bench, "_still_images", still)
    monkeypatch.setattr(bench, "_photo_items", lambda d: ([], ""))
    monkeypatch.setattr(bench, "_frame_items", lambda d: ([], ""))
    import perception_plugins.realhands.landmarker as lmk
    monkeypatch.setattr(lmk, "mediapipe_available", lambda: True)
    assert bench.SECTIONS["heldout2"](data, True) == 0
    assert seen["section"] == "heldout2" and seen["sources"] == ["r/one [held out 2]"]
    assert seen["shapes"] == [(32, 32, 3)] and seen["found"] == "detect"       # detected from the decode it is scored on
    assert "1 of the 2 labelled in heldout2.tsv missing" in seen["what"] and str(folder) in seen["what"]
    assert "heldout2" in bench.ON_REQUEST and "heldout" in bench.ON_REQUEST


def test_the_second_held_out_set_absent_is_a_skip(tmp_path, monkeypatch, bench, capsys):
    monkeypatch.setattr(bench, "HELDOUT_SETS", tuple(r[:2] + (tmp_path / "realdata_heldout2.tsv",) + r[3:]
                                                    if r[0] == "heldout2" else r for r in bench.HELDOUT_SETS))
    assert bench.SECTIONS["heldout2"](tmp_path / "realdata", True) == 0
    assert capsys.readouterr().out == "heldout2: skipped (no realdata_heldout2.tsv)\n"


def test_appearance_plus_person_takes_holding_from_the_holding_model_where_it_answers(small, monkeypatch):
    from perception_plugins.hands.poses import ROBOT_POSTURES, PoseNoise, generate_poses
    from perception_plugins.realhands import detect as det
    from perception_plugins.realhands import hand_readings
    from perception_plugins.realhands.holding import COLUMNS, HoldingModel, hand_cues
    _, model = small
    monkeypatch.setattr(gm, "default_appearance_model", lambda: model)
    world = generate_poses(ROBOT_POSTURES, 1, seed=4, dims=3, noise=PoseNoise(max_rotation_deg=30.0))[0][0] * 0.08
    keypoints = world[:, :2] * 400 + 60
    image = np.full((120, 160, 3), 90, np.uint8)
    mask = np.zeros((120, 160), np.uint8)
    mask[:, :80] = 1
    box = (int(keypoints[:, 0].min()), int(keypoints[:, 1].min()), int(keypoints[:, 0].max()) + 1,
           int(keypoints[:, 1].max()) + 1)
    hands = [det.DetectedHand(Hand.RIGHT, box, keypoints, world, 0.9, 1, "full"),
             det.DetectedHand(Hand.LEFT, (100, 20, 140, 60), None, None, 0.9, 1, "pose")]
    holding = HoldingModel(COLUMNS, np.zeros(2), np.ones(2), np.array([4.0, 0.0]), -1.0)
    kp_hand, pose_hand = hand_readings(image, hands, holding=holding, mask=mask, grasp_from="appearance+person")
    p = holding.p(hand_cues(keypoints, world, mask))
    look = model.estimate(image, box)
    assert kp_hand.holding_from == "person+thumb" and kp_hand.grasp.p_holding == pytest.approx(p)
    assert kp_hand.grasp.holding == (p >= 0.5)
    held = [c for c in gm.CODES if c != "Rest"]
    if kp_hand.grasp.holding:                                  # the type is the crop's best holding type
        assert kp_hand.grasp.grasp == max(held, key=lambda c: look.belief[c])
    assert pose_hand.holding_from == "appearance" and pose_hand.grasp == model.estimate(image, hands[1].box)
    off = hand_readings(image, hands, holding=False, mask=mask, grasp_from="appearance+person")
    assert [r.holding_from for r in off] == ["appearance", "appearance"]
