"""The synthetic scene generator: deterministic, with consistent ground truth, and its files."""
import json

import numpy as np
import pytest

from perception_plugins.synth import (SCENE_KINDS, load_ground_truth, load_masks, render_kitchen_episode,
                                      render_scene, write_scene)
from perception_plugins.video import read_frames
from reasoner.errors import PerceptionError

KIND_EVENT = {"divide": "DIVIDE", "assemble": "ASSEMBLE", "transfer": "TRANSFER", "deform": "DEFORM",
              "create": "CREATE", "consume": "CONSUME", "kitchen": "DIVIDE"}


@pytest.mark.parametrize("kind", SCENE_KINDS)
def test_each_scene_has_its_event_and_masks(kind):
    r = render_scene(kind, 4, width=160, height=120, frames=30)
    assert r.frames.shape == (30, 120, 160, 3) and r.frames.dtype == np.uint8
    assert KIND_EVENT[kind] in {e.kind for e in r.truth.events}
    for e in r.truth.events:
        assert 0 <= e.start <= e.end < 30
        for name in e.objects:
            assert r.masks[name].any()
    assert r.masks["RightHand"].any()


def test_deterministic_and_seed_dependent():
    a = render_scene("transfer", 7, width=96, height=72, frames=14)
    b = render_scene("transfer", 7, width=96, height=72, frames=14)
    c = render_scene("transfer", 8, width=96, height=72, frames=14)
    assert np.array_equal(a.frames, b.frames) and not np.array_equal(a.frames, c.frames)


def test_divide_masks_follow_the_story():
    r = render_scene("divide", 1, width=160, height=120, frames=30)
    from scipy import ndimage
    (ev,) = r.truth.events
    before = ndimage.label(r.masks["Cucumber"][0])[1]
    after = ndimage.label(r.masks["Cucumber"][-1])[1]
    assert before == 1 and after == 2


def test_write_scene_files_round_trip(tmp_path):
    truth = write_scene(tmp_path / "v.avi", "consume", 2, write_masks=True, width=96, height=72, frames=16)
    assert (tmp_path / "v.avi").exists() and truth.video == "v.avi"
    loaded = load_ground_truth(tmp_path / "v.json")
    assert loaded == truth or loaded.to_dict() == truth.to_dict()
    masks = load_masks(tmp_path / truth.masks)
    assert masks["Box"].shape == (16, 72, 96)
    assert len(read_frames(tmp_path / "v.avi")) == 16


def test_kitchen_episode_truth(tmp_path):
    truth = render_kitchen_episode(tmp_path / "k.avi", seed=5, width=160, height=120, frames=60)
    text = [str(t) for t in truth.triplets]
    assert text == ["LeftHand Grasp Knife", "RightHand Grasp Cucumber", "Knife Cut Cucumber",
                    "LeftHand Ungrasp Knife", "RightHand Ungrasp Cucumber"]
    starts = [t.start for t in truth.triplets]
    assert starts == sorted(starts)
    left = truth.hands["LeftHand"]
    g = truth.triplets[0].start
    assert left.holding[g] == "Knife" and left.grasps[g] == "power_cylindrical" and left.holding[g - 1] is None
    assert truth.hands["RightHand"].grasps[truth.triplets[1].start] == "precision_pinch"
    assert {"DIVIDE", "TRANSFER"} <= {e.kind for e in truth.events}
    data = json.loads((tmp_path / "k.json").read_text())
    assert data["triplets"][2]["action"] == "Cut"


def test_bad_requests(tmp_path):
    with pytest.raises(PerceptionError, match="unknown scene kind"):
        render_scene("juggle")
    with pytest.raises(PerceptionError, match="at least 12 frames"):
        render_scene("divide", frames=3)
    with pytest.raises(PerceptionError, match="out of range"):
        render_scene("divide", width=10, height=10)
    (tmp_path / "bad.json").write_text('{"kind": "x"}')
    with pytest.raises(PerceptionError, match="malformed ground truth"):
        load_ground_truth(tmp_path / "bad.json")


@pytest.mark.parametrize("text, why", [('{"fps": 1' + "5" * 5000 + "}", "a number has more than 4300 digits"),
                                       ("[" * 100000 + "]" * 100000, "nested too deeply")])
def test_ground_truth_json_past_the_parser_limits(tmp_path, text, why):
    """A 5000-digit number or deep nesting was a ValueError/RecursionError traceback (issue 21)."""
    (tmp_path / "gt.json").write_text(text)
    with pytest.raises(PerceptionError, match=f"not JSON: {why}"):
        load_ground_truth(tmp_path / "gt.json")


@pytest.mark.parametrize("options, says", [({"frames": 0}, "at least 12 frames, got 0"),
                                           ({"fps": float("nan")}, "fps must be a positive number, got nan"),
                                           ({"fps": float("inf")}, "fps must be a positive number"),
                                           ({"noise": -1.0}, "noise must be a non-negative number"),
                                           ({"drift": float("nan")}, "drift must be a non-negative number"),
                                           ({"noise": 1e308}, "noise must be at most 255"),
                                           ({"drift": 1e308}, "drift must be at most 1"),
                                           ({"fps": 1e308}, "fps must be in 1..1000"),
                                           ({"fps": 1e-300}, "fps must be in 1..1000")])
def test_scene_options_refuse_bad_numbers(options, says):
    """issue 21: synth --frames 0 was read as the default; --fps nan reached the video writer."""
    from perception_plugins.synth.scenes import SceneOptions
    with pytest.raises(PerceptionError, match=says):
        SceneOptions(**options)


def test_synth_extreme_options_print_no_numpy_or_opencv_lines(tmp_path, capfd):
    """--noise 1e308 printed numpy's 'overflow encountered in cast', --fps 1e308 OpenCV's raw
    writer errors; both are refused first now, with one line and nothing from the libraries."""
    from reasoner.cli import main
    for option in (["--noise", "1e308"], ["--drift", "1e308"], ["--fps", "1e308"], ["--fps", "0.5"]):
        code = main(["synth", "divide", str(tmp_path / "v.avi"), *option])
        out, err = capfd.readouterr()
        assert code == 2 and out == "" and len(err.splitlines()) == 1 and err.startswith("mirror: error:"), err
    assert not list(tmp_path.iterdir())


def test_synth_cli_frames_zero_writes_nothing(tmp_path, capsys):
    from reasoner.cli import main
    code = main(["synth", "all", str(tmp_path / "out"), "--frames", "0"])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and "at least 12 frames, got 0" in err
    assert not (tmp_path / "out").exists()
