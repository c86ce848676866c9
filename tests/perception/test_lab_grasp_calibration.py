"""The grasp triplets' own calibration (issue 23 item 6): P of a grasp's object from all the
evidence the lab has at the grasp (the kNN distance and vote share of the grasped region's
views, the grasp CNN's belief that the hand holds, the views' agreement on the class in reach),
fitted on lab runs over generated episodes that nothing else uses.

Regression: the naming calibration (distance and share alone, fitted on whole objects) gave
grasps right 95-100 % of the time 0.5-0.8, and a hand passing by an object (holding 0.6-0.7, a
grasp that never happened) 0.5-0.6: ECE 0.28 on the fitting episodes' 99 grasps."""
import json
from types import SimpleNamespace

import numpy as np
import pytest

from perception_plugins.objects.colour_knn import BACKGROUND, fit_colour_knn
from perception_plugins.pipelines import calibrate
from perception_plugins.pipelines.confidence import (
    GRASP_FEATURES,
    GraspCalibration,
    grasp_calibration,
    grasp_name,
)
from perception_plugins.pipelines.training import LabModels
from perception_plugins.tracking.colour import bin_image, mask_histogram, n_bins
from reasoner.errors import PerceptionError

SIZE = (60, 80)
COLOURS = {"Knife": (200, 200, 205), "Cup": (30, 30, 220)}


def _image(colour=None):
    img = np.full(SIZE + (3,), (110, 100, 120), np.uint8)
    if colour is not None:
        img[20:40, 30:36] = colour
    return img


def _mask():
    m = np.zeros(SIZE, bool)
    m[20:40, 30:36] = True
    return m


def _models():
    hists, names = [], []
    for name, colour in COLOURS.items():
        for _ in range(2):
            hists.append(mask_histogram(bin_image(_image(colour)), _mask(), n_bins(False)))
            names.append(name)
    return LabModels(None, fit_colour_knn(hists, names), None)


def _views(colour, cls, n=3):
    models = _models()
    omap = np.full(SIZE, BACKGROUND, np.int32)
    omap[_mask()] = list(models.objects.classes).index(cls)
    return models, [(_image(colour), omap, SimpleNamespace(centre=(33.0, 30.0), frame=10 + t)) for t in range(n)]


def test_grasp_calibration_round_trips_and_uses_every_feature(tmp_path):
    cal = GraspCalibration(-1.0, [-2.0, 0.5, 3.0, 1.5], {"seeds": [4000, 4039]})
    path = tmp_path / "g.json"
    path.write_text(cal.to_json())
    back = GraspCalibration.load(path)
    assert (back.a, back.weights, back.provenance) == (cal.a, cal.weights, cal.provenance)
    assert set(json.loads(cal.to_json())["weights"]) == set(GRASP_FEATURES)
    base = float(cal(0.3, 1.0, 1.0, 1.0))
    # each feature moves P the way its weight says
    assert float(cal(0.5, 1.0, 1.0, 1.0)) < base
    assert float(cal(0.3, 1.0, 0.6, 1.0)) < base
    assert float(cal(0.3, 1.0, 1.0, 0.5)) < base
    assert float(cal(0.3, 0.5, 1.0, 1.0)) < base


@pytest.mark.parametrize("text", ['{"a": 1}', '{"a": 1, "weights": {"distance": 1}}', "[]", "not json",
                                  '{"a": 1, "weights": {"distance": NaN, "share": 0, "holding": 0, "agreement": 0}}'])
def test_a_malformed_grasp_calibration_is_one_clear_error_naming_the_file(tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(PerceptionError) as e:
        GraspCalibration.load(path)
    assert "grasp calibration" in str(e.value) and str(path) in str(e.value)


def test_grasp_name_takes_p_from_the_grasp_calibration_with_holding_and_agreement():
    models, views = _views(COLOURS["Knife"], "Knife")
    cal = GraspCalibration(-4.0, [0.0, 0.0, 4.0, 4.0])      # P = ½ at holding = agreement = ½
    name, p, ev = grasp_name(views, "Knife", models, holding=1.0, calibration=cal, agreement=1.0)
    assert (name, ev.knn, ev.views) == ("Knife", "Knife", 3) and p == pytest.approx(float(cal(*ev.features())))
    assert ev.holding == 1.0 and ev.agreement == 1.0 and p > 0.9
    # a hand that hardly holds, with views that hardly agree: an abstention (same evidence else)
    name, p, ev = grasp_name(views, "Knife", models, holding=0.3, calibration=cal, agreement=0.4)
    assert name.startswith("unknown_g10_") and p < 0.5 and ev.knn == "Knife"


def test_grasp_name_gives_p_zero_when_the_knn_names_another_class():
    # the map says Knife is in reach, the region's colour is the cup's: P 0, an abstention
    models, views = _views(COLOURS["Cup"], "Knife")
    name, p, ev = grasp_name(views, "Knife", models, calibration=GraspCalibration(5.0, [0, 0, 0, 0]))
    assert (ev.knn, p) == ("Cup", 0.0) and name.startswith("unknown_")


def test_stored_grasp_calibration_names_its_episodes_and_none_is_held_out_or_evaluated():
    """Honest calibration: the fit's seeds are none of the benchmark's held-out grasp seeds, the
    kitchen evaluation seeds (0-9, 20-29), the naming calibration's (2000..) or its test seeds
    (3000..), nor the models' training seeds (1000-1005); synth2 from its dev split."""
    cal = grasp_calibration()
    prov = cal.provenance
    lo, hi = prov["renderer_kitchen_seeds"]
    fitted = set(range(lo, hi + 1)) | set(range(prov["renderer_other_seeds"][0], prov["renderer_other_seeds"][1] + 1))
    kitchen, other, split = calibrate.GRASP_HELD_OUT
    assert not fitted & (set(kitchen) | set(other))
    assert not fitted & (set(range(30)) | set(range(1000, 1006)) | set(range(2000, 2010)) | set(range(3000, 3010)))
    assert prov["synth2_split"] == "dev" and split == "test"
    assert prov["examples"] >= 100 and 0 < prov["right"] < prov["examples"]
    assert len(cal.weights) == len(GRASP_FEATURES)


def test_tinted_scenes_change_every_object_and_leave_the_hands():
    from perception_plugins.synth import render_scene
    r = render_scene("transfer", seed=4000, frames=12)
    out = calibrate.tinted(r, 4000)
    hands = np.zeros(r.frames.shape[:3], bool)
    objects = np.zeros_like(hands)
    for name, m in r.masks.items():
        if name.endswith("Hand"):
            hands |= m
        else:
            objects |= m
    assert objects.any() and hands.any()
    assert np.array_equal(out[hands & ~objects], r.frames[hands & ~objects])
    assert np.array_equal(out[~objects], r.frames[~objects])
    changed = np.abs(out.astype(int) - r.frames.astype(int)).sum(axis=-1) > 0
    assert changed[objects].mean() > 0.9
    assert np.array_equal(calibrate.tinted(r, 4000), out)          # seeded


def test_truth_grasps_are_where_a_hand_starts_holding():
    truth = SimpleNamespace(hands={"LeftHand": SimpleNamespace(holding=(None, None, "Knife", "Knife", None, "Cup")),
                                   "RightHand": SimpleNamespace(holding=("Cucumber", "Cucumber"))})
    assert calibrate._truth_grasps(truth) == [("LeftHand", "Knife", 2), ("LeftHand", "Cup", 5),
                                              ("RightHand", "Cucumber", 0)]


def test_fit_grasp_fits_only_grasps_whose_knn_agrees():
    rng = np.random.default_rng(0)
    n = 60
    holding = rng.uniform(0.5, 1.0, n)
    x = np.c_[rng.uniform(0.1, 0.6, n), np.ones(n), holding, np.ones(n)]
    y = holding > 0.8
    agrees = np.ones(n, bool)
    agrees[:5] = False
    y[:5] = True                     # the disagreeing ones, had they been fitted, would pull P up
    cal = calibrate.fit_grasp(x, y, agrees, {"what": "test"})
    assert cal.provenance["examples"] == 55 and cal.weights[GRASP_FEATURES.index("holding")] > 0
    with pytest.raises(SystemExit):
        calibrate.fit_grasp(x, np.ones(n, bool), agrees, {})
