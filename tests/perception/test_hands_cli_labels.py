"""Every source a hand reading's holding can come from has its words in `mirror hands`' text and its
mark in --draw's label (a source without them was a KeyError in the CLI)."""
import json

import numpy as np
import pytest

from perception_plugins.realhands import CLI_GRASP_FROM, HOLDING_FROM
from perception_plugins.realhands.cli import _FROM_MARK, _FROM_TEXT


def test_every_holding_source_has_text_and_mark():
    assert set(HOLDING_FROM) == set(_FROM_TEXT) == set(_FROM_MARK)
    assert len(set(_FROM_MARK.values())) == len(_FROM_MARK)


@pytest.mark.parametrize("argv, expected", [([], CLI_GRASP_FROM), (["--grasp-from", "keypoints"], "keypoints"),
                                            (["--grasp-from", "appearance+person"], "appearance+person"),
                                            (["--grasp-from", "appearance"], "appearance")])
def test_mirror_hands_reads_grasps_as_asked(tmp_path, monkeypatch, capsys, argv, expected):
    import cv2

    from perception_plugins import realhands
    from reasoner.cli import main
    image = tmp_path / "grey.png"
    cv2.imwrite(str(image), np.full((64, 64, 3), 128, np.uint8))
    seen = []
    monkeypatch.setattr(realhands, "HandDetector", lambda passes: None, raising=False)
    monkeypatch.setattr(realhands, "read_hands", lambda image, detector, grasp_from: seen.append(grasp_from) or ())
    assert main(["hands", str(image), "--json", *argv]) == 0
    assert seen == [expected] and CLI_GRASP_FROM == "learnt"      # registered before held-out set 3 was scored
    assert json.loads(capsys.readouterr().out)["hands"] == []


def test_mirror_hands_refuses_an_unknown_grasp_source(tmp_path, capsys):
    from reasoner.cli import main
    with pytest.raises(SystemExit) as exc:
        main(["hands", str(tmp_path / "x.png"), "--grasp-from", "colour"])
    assert exc.value.code == 2 and "--grasp-from" in capsys.readouterr().err
