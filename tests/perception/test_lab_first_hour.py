"""`mirror observe lab` in a newcomer's first hour (issue 23): a frame limit to try a long clip
(``-o frames=N``)."""
from __future__ import annotations

import warnings

import pytest

from perception_plugins.pipelines.lab import LabPipeline
from perception_plugins.video import TruncatedVideoError, open_video, write_video
from reasoner.errors import PerceptionError
from tests.perception.test_lab_stream import _frames, _models


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    return write_video(tmp_path_factory.mktemp("clip") / "clip.avi", _frames(60))


def test_open_video_reads_at_most_max_frames(clip, tmp_path):
    video = open_video(str(clip), max_frames=12)
    assert video.frame_count == 12 and [f.index for f in video] == list(range(12))
    assert open_video(str(clip), max_frames=500).frame_count == 60      # a limit past the end: the clip
    # a cut file is not reported as cut when the frames asked for were read before its end
    data = clip.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) // 2])
    assert len(list(open_video(str(cut), max_frames=5))) == 5
    with pytest.raises(TruncatedVideoError):
        list(open_video(str(cut), max_frames=59))
    for bad in (0, -3, 2.5, True, "7"):
        with pytest.raises(PerceptionError, match="max_frames must be a whole number >= 1"):
            open_video(str(clip), max_frames=bad)


def test_frames_option_reads_only_the_first_frames(clip, capsys):
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        assert list(LabPipeline().observe(str(clip), models=_models(), consequences="off", frames=20,
                                          progress="1")) == []
    err = capsys.readouterr().err
    assert "frame 20/20" in err and "frame 21" not in err and "/60" not in err


@pytest.mark.parametrize("value,message", [(0, "frames must be >= 1, got 0"), ("abc", "frames must be an integer"),
                                           (2.5, "frames must be an integer, got 2.5"),
                                           (True, "frames must be an integer")])
def test_a_bad_frame_limit_is_a_clear_error(clip, value, message):
    with pytest.raises(PerceptionError, match=message):
        list(LabPipeline().observe(str(clip), models=_models(), frames=value))


def test_the_frame_limit_from_the_command_line(clip, capsys):
    from reasoner.cli import main
    assert main(["observe", "lab", str(clip), "-o", "frames=2.5"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.strip() == "mirror: error: lab: option frames must be an integer, got 2.5"
    assert main(["observe", "lab", str(clip), "-o", "frame=5"]) == 2
    err = capsys.readouterr().err
    assert "unknown options frame (known: " in err and ", frames)" in err
    with pytest.raises(SystemExit):
        main(["observe", "lab", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "frames = N: read only the first N frames, to try a long clip" in text
    assert "models = trained" in text
