"""The holding and power/precision model learnt from real photographs (``realhands.learnt``), the grouped
cross-validation it is measured by (``evaluate.leave_one_group_out``) and bench_real's third held-out
section. Tests that need MediaPipe or the real photographs skip without them."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

np = pytest.importorskip("numpy")
pytest.importorskip("cv2")
pytest.importorskip("sklearn")

from perception_plugins.realhands import learnt
from perception_plugins.realhands.evaluate import (
    PhotoLabel,
    image_truth,
    leave_one_group_out,
)
from perception_plugins.realhands.landmarker import mediapipe_available
from reasoner.errors import PerceptionError
from reasoner.observations import Hand

ROOT = Path(__file__).resolve().parents[2]
REALDATA = ROOT.parent / "shared" / "realdata"
needs_mediapipe = pytest.mark.skipif(not mediapipe_available(), reason="MediaPipe not installed (make setup)")
needs_realdata = pytest.mark.skipif(not (REALDATA / "MANIFEST.tsv").is_file(),
                                    reason=f"real photographs not present ({REALDATA})")
F = len(learnt.FEATURES)


def _rows(rng, holds: bool, power: bool, n: int = 1) -> np.ndarray:
    r = rng.normal(size=(n, F))
    r[:, learnt.FEATURES.index("app_hold")] += 3.0 * holds
    r[:, learnt.FEATURES.index("app_power")] += 3.0 * (power if holds else 0)
    return r


def _images(seed: int = 0, repos=("a/one", "b/two", "c/three", "d/four")):
    rng = np.random.default_rng(seed)
    out = []
    for repo in repos:
        for k, (holds, kind) in enumerate(((True, "power"), (False, "rest"), (True, "precision"), (False, "rest"),
                                           (True, "power"), (True, "precision"))):
            out.append((PhotoLabel(f"images/{repo[0]}{k}.jpg", repo, 1, holds, kind),
                        _rows(rng, holds, kind == "power")))
    return out


def test_the_grouped_cv_never_fits_on_the_group_it_scores():
    images = _images() + [(PhotoLabel("images/e.jpg", "a/one [held out]", 1, False, "rest"), np.zeros((1, F)))]
    seen = []

    def fit(train):
        groups = {label.source.split()[0] for label, _ in train}
        seen.append(groups)
        return groups

    judged = leave_one_group_out(images, fit, lambda groups, rows: groups)
    assert len(judged) == len(images) and {label for label, _ in judged} == {label for label, _ in images}
    for label, trained_on in judged:
        assert label.source.split()[0] not in trained_on           # a/one [held out] is repository a/one too
        assert trained_on == {"a/one", "b/two", "c/three", "d/four"} - {label.source.split()[0]}
    assert len(seen) == 4


def test_the_learnt_model_separates_what_it_was_fitted_on_and_answers_as_image_truth():
    images = _images()
    model = learnt.fit_learnt(images, ("app_hold", "person_ring"), ("app_power",), note="test")
    assert model.holding.columns == ("app_hold", "person_ring") and model.power.columns == ("app_power",)
    assert model.holding.coef[0] > 0 and model.power.coef[0] > 0
    rng = np.random.default_rng(5)
    for holds, power in ((True, True), (True, False), (False, False)):
        rows = _rows(rng, holds, power, 2)
        rows[:, learnt.FEATURES.index("person_ring")] = np.nan            # a missing cue: the fit's mean
        ph, pp = model.p_holding(rows), model.p_power(rows)
        assert np.isfinite(ph).all() and np.isfinite(pp).all()
        scores = {c: 0.0 for c in ("PoS", "PoL", "PoP", "PrS", "PrL", "Rest")}
        readings = [type("R", (), {"grasp": learnt.learnt_estimate(float(a), float(b), scores)})() for a, b in zip(ph, pp)]
        assert learnt.image_answer(model, rows) == image_truth(readings)
    g = learnt.learnt_estimate(0.8, 0.3, {"PoS": 5.0, "PoL": 0.0, "PoP": 0.0, "PrS": 0.0, "PrL": 1.0, "Rest": 0.0})
    assert g.holding and g.grasp == "PrL" and g.grasp_class.value == "precision"     # the class p_power says
    assert sum(g.belief[c] for c in ("PoS", "PoL", "PoP")) == pytest.approx(0.8 * 0.3)
    assert g.belief["Rest"] == pytest.approx(0.2)
    assert learnt.learnt_estimate(0.4, 0.9, dict.fromkeys(("PoS", "PoL", "PoP", "PrS", "PrL", "Rest"), 0.0)).grasp == "Rest"


def test_training_hands_take_only_images_whose_holding_hand_is_known():
    rng = np.random.default_rng(1)
    images = [(PhotoLabel("a", "r", 2, False, "rest"), rng.normal(size=(2, F))),       # both negatives
              (PhotoLabel("b", "r", 1, True, "power"), rng.normal(size=(1, F))),       # positive, power
              (PhotoLabel("c", "r", 2, True, "precision"), rng.normal(size=(2, F))),   # which hand: unknown
              (PhotoLabel("d", "r", 1, None, None), rng.normal(size=(1, F)))]          # unlabelled
    x, y = learnt.training_hands(images, "holding")
    assert y.tolist() == [0, 0, 1] and np.array_equal(x[2], images[1][1][0])
    x, y = learnt.training_hands(images, "power")
    assert y.tolist() == [1]
    with pytest.raises(PerceptionError, match=r"power.*need both labels"):
        learnt.fit_learnt(images, ("app_hold",), ("app_power",))
    with pytest.raises(PerceptionError, match=r"unknown columns \['colour'\]"):
        learnt.fit_learnt(_images(), ("colour",), ("app_power",))


def test_the_model_reads_back_and_bad_json_is_a_clear_error(tmp_path):
    model = learnt.fit_learnt(_images(), ("app_hold", "flex_thumb"), ("app_power", "kp_power"), note="n")
    path = learnt.write_learnt(model, tmp_path / "m.json")
    back = learnt.LearntHands.from_json(path.read_text(encoding="utf-8"), str(path))
    rows = _rows(np.random.default_rng(2), True, False, 3)
    assert np.allclose(back.p_holding(rows), model.p_holding(rows)) and np.allclose(back.p_power(rows), model.p_power(rows))
    good = json.loads(model.to_json())
    bad = {"truncated": model.to_json()[:40], "a list": "[1, 2]",
           "another format": json.dumps({**good, "format": "mirror-holding-1"}),
           "no power part": json.dumps({k: v for k, v in good.items() if k != "power"}),
           "unknown column": json.dumps({**good, "holding": {**good["holding"], "columns": ["app_hold", "colour"]}}),
           "short coefficients": json.dumps({**good, "power": {**good["power"], "coef": [1.0]}})}
    said = {"truncated": "not JSON", "a list": "format 'list'", "another format": "format 'mirror-holding-1'",
            "no power part": "no 'power' model", "unknown column": "unknown columns ['colour']",
            "short coefficients": "wrong shape"}
    for what, text in bad.items():
        with pytest.raises(PerceptionError, match=re.escape(said[what])) as exc:
            learnt.LearntHands.from_json(text, "models/x.json")
        assert exc.value.source == "models/x.json" or "models/x.json" in str(exc.value), what


def test_the_stored_model_reads_and_uses_its_stated_choice():
    model = learnt.default_learnt_model()
    stored = learnt.STORED
    assert model.holding.columns == stored.holding and model.power.columns == stored.power
    assert isinstance(model.holding, learnt.TreeModel) == (stored.holding_kind == "tree")
    assert isinstance(model.power, learnt.TreeModel) == (stored.power_kind == "tree")
    assert "bench_real.py --write-holding" in model.note and stored.describe() in model.note
    assert "held-out 3" in model.note and "held-out 4" not in model.note        # fitted on the five pools, never set 4


@needs_mediapipe
@needs_realdata
def test_the_fitted_model_reads_a_real_development_photo(capsys):
    from perception_plugins.realhands import DEFAULT_PASSES, HandDetector, hand_readings
    from perception_plugins.realhands.images import read_image
    from reasoner.cli import main
    path = REALDATA / "images" / "mps_hand_thumb_up.jpg"
    image = read_image(path)
    hands = HandDetector(DEFAULT_PASSES).detect(image)
    readings = hand_readings(image, hands, grasp_from="learnt")
    assert len(readings) == len(hands) >= 1
    rows = learnt.hand_rows(image, hands, None)
    assert rows.shape == (len(hands), F) and np.isfinite(rows[:, :4]).all()
    for r in readings:
        assert r.holding_from == "learnt" and 0.0 <= r.grasp.p_holding <= 1.0
        assert r.grasp.holding == (r.grasp.p_holding >= 0.5)
    assert main(["hands", str(path), "--json", "--grasp-from", "learnt"]) == 0
    (obj,) = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [h["holding_from"] for h in obj["hands"]] == ["learnt"] * len(hands)
    assert [h["p_holding"] for h in obj["hands"]] == [round(r.grasp.p_holding, 3) for r in readings]


def test_hand_rows_of_a_pose_hand_have_the_crop_cues_only():
    from perception_plugins.realhands.detect import DetectedHand
    image = np.full((80, 80, 3), 100, np.uint8)
    mask = np.zeros((80, 80), np.uint8)
    mask[:, :40] = 1
    (row,) = learnt.hand_rows(image, [DetectedHand(Hand.LEFT, (30, 30, 50, 50), None, None, 0.5, 1, "pose")], mask)
    f = learnt.FEATURES.index
    assert np.isfinite(row[[f("app_hold"), f("app_power"), f("person_ring"), f("rel_size")]]).all()
    assert np.isnan(row[f("kp_hold")]) and np.isnan(row[f("flex_thumb")]) and np.isnan(row[f("gap_object")])
    assert row[f("rel_size")] == pytest.approx(20 / 80)


@pytest.fixture
def bench(load_benchmark):
    return load_benchmark("bench_real")


def test_the_third_held_out_set_is_on_request_and_scored_by_the_heldout_code(tmp_path, monkeypatch, bench):
    import cv2
    data = tmp_path / "realdata"
    data.mkdir()
    folder = tmp_path / "realdata_heldout3"
    (folder / "images").mkdir(parents=True)
    labels = tmp_path / "heldout3.tsv"
    cols = ["file", "source_repo", "realism", "n_hands", "hand_grasps_object", "grasp_kind"]
    rows = [["images/a.jpg", "r/one", "real photo", "1", "yes", "power"]]
    labels.write_text("\n".join("\t".join(r) for r in [cols] + rows) + "\n", encoding="utf-8")
    cv2.imwrite(str(folder / "images" / "a.jpg"), np.full((32, 32, 3), 128, np.uint8))
    monkeypatch.setattr(bench, "HELDOUT_SETS", tuple(r[:2] + (labels,) + r[3:] if r[0] == "heldout3" else r
                                                    for r in bench.HELDOUT_SETS))
    seen = {}

    def still(section, what, items, quick, data_, *, found=None, holding_for=None, learnt_for=None):
        label = items[0][0]
        seen.update(section=section, sources=[lab.source for lab, _ in items], holding=holding_for(label),
                    learnt=learnt_for(label))
        return 0

    shipped_learnt = type("M", (), {"note": "shipped"})()
    import perception_plugins.realhands.holding as holding_mod
    import perception_plugins.realhands.landmarker as lmk
    monkeypatch.setattr(bench, "_still_images", still)
    monkeypatch.setattr(bench, "_detect_all", lambda items: {})
    monkeypatch.setattr(bench, "_pool_items", lambda d: [])
    monkeypatch.setattr(lmk, "mediapipe_available", lambda: True)
    monkeypatch.setattr(holding_mod, "default_holding_model", lambda: type("H", (), {"note": "h"})())
    monkeypatch.setattr(learnt, "default_learnt_model", lambda: shipped_learnt)
    assert bench.SECTIONS["heldout3"](data, True) == 0
    assert seen["section"] == "heldout3" and seen["sources"] == ["r/one [held out 3]"]
    assert seen["learnt"] is shipped_learnt
    assert "heldout3" in bench.ON_REQUEST


def test_no_fit_reads_the_fourth_held_out_set(tmp_path, monkeypatch, bench):
    """The pool every fit and fold reads is the development set and held-out sets 1, 2 and 3, never set 4."""
    from perception_plugins.realhands.evaluate import PhotoLabel
    read = []

    def items(mark):
        return [(PhotoLabel(f"images/{mark}.jpg", f"r/{mark} [{mark}]", 1, True, "power"), lambda: read.append(mark))]

    marks = {row[0]: row[3] for row in bench.HELDOUT_SETS}
    monkeypatch.setattr(bench, "_photo_items", lambda d: (items("dev"), ""))
    monkeypatch.setattr(bench, "_frame_items", lambda d: ([], ""))
    monkeypatch.setattr(bench, "_heldout_items", lambda d, section="heldout":
                        (items(marks[section]), "") if section != "heldout4"
                        else pytest.fail("held-out set 4 read by the pool"))
    pool = bench._pool_items(tmp_path)
    assert [label.source for label, _ in pool] == ["r/dev [dev]", "r/held out [held out]", "r/held out 2 [held out 2]",
                                                   "r/held out 3 [held out 3]"]
    assert [bench._set_of(label) for label, _ in pool] == ["dev photos", "held-out 1", "held-out 2", "held-out 3"]
    assert bench.ON_REQUEST == ("heldout", "heldout2", "heldout3", "heldout4")
    assert [row[4] for row in bench.HELDOUT_SETS] == [True, True, True, False]