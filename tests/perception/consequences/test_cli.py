"""``mirror synth``, ``mirror observe consequences`` and ``mirror evaluate consequences``."""
import json

import pytest

from reasoner.cli import main
from reasoner.observations import Consequence


@pytest.mark.slow
def test_synth_observe_evaluate(tmp_path, capsys):
    video = tmp_path / "t.avi"
    assert main(["synth", "transfer", str(video), "--seed", "2", "--size", "160x120", "--frames", "36"]) == 0
    assert (tmp_path / "t.json").exists()
    capsys.readouterr()
    assert main(["observe", "consequences", str(video)]) == 0
    lines = [l for l in capsys.readouterr().out.splitlines() if l.strip()]
    found = [Consequence.model_validate_json(l) for l in lines]
    assert any(c.kind.value == "TRANSFER" for c in found)
    roc = tmp_path / "roc.png"
    assert main(["evaluate", "consequences", str(video), str(tmp_path / "t.json"), "--roc", str(roc), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["kinds"]["TRANSFER"]["recall"] == 1.0 and roc.stat().st_size > 1000


def test_debug_dir(tmp_path, capsys):
    video = tmp_path / "d.avi"
    assert main(["synth", "divide", str(video), "--size", "96x72", "--frames", "16"]) == 0
    capsys.readouterr()
    out = tmp_path / "dbg"
    assert main(["observe", "consequences", str(video), "--option", f"debug_dir={out}"]) == 0
    assert (out / "timeline.png").exists() and len(list(out.glob("frame_*.png"))) == 16


@pytest.mark.parametrize("argv, message", [
    (["observe", "consequences", "/nonexistent/v.avi"], "no such video"),
    (["evaluate", "consequences", "only_one_arg"], "VIDEO GROUND_TRUTH pairs"),
    (["synth", "juggle", "x.avi"], "unknown scene kind"),
    (["synth", "divide", "x.avi", "--size", "big"], "WIDTHxHEIGHT"),
])
def test_bad_input_exits_2_with_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr()
    assert message in err.err and err.out == ""


def test_unknown_plugin_option(tmp_path, capsys):
    video = tmp_path / "u.avi"
    main(["synth", "divide", str(video), "--size", "96x72", "--frames", "14"])
    capsys.readouterr()
    assert main(["observe", "consequences", str(video), "--option", "frobnicate=1"]) == 2
    assert "unknown option 'frobnicate'" in capsys.readouterr().err


@pytest.mark.parametrize("frames", [1, 5])
def test_an_image_or_a_few_frames_warn_that_nothing_can_be_found(tmp_path, capsys, frames):
    """Regression (issue 23): ``mirror observe consequences IMAGE`` exited 0 in silence where
    ``mirror observe lab`` warns; now the same kind of one-line warning, nothing on stdout."""
    import cv2
    import numpy as np
    folder = tmp_path / "frames"
    folder.mkdir()
    img = np.full((48, 64, 3), (120, 125, 130), np.uint8)
    cv2.circle(img, (30, 24), 8, (30, 150, 230), -1)
    for i in range(frames):
        cv2.imwrite(str(folder / f"{i:03d}.png"), img)
    source = folder / "000.png" if frames == 1 else folder
    with pytest.warns(UserWarning, match=rf"^consequences: {frames} frame\(s\) read; .*single image is no video") as got:
        assert main(["observe", "consequences", str(source)]) == 0
    assert capsys.readouterr().out == ""
    assert len([w for w in got if "frame(s) read" in str(w.message)]) == 1


def test_a_video_long_enough_gets_no_short_warning(tmp_path, capsys):
    video = tmp_path / "l.avi"
    assert main(["synth", "divide", str(video), "--size", "96x72", "--frames", "14"]) == 0
    capsys.readouterr()
    import warnings
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        assert main(["observe", "consequences", str(video), "--option", "min_confidence=0"]) == 0
    assert not [w for w in got if "frame(s) read" in str(w.message)]
