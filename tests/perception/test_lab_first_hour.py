"""`mirror observe lab` in a newcomer's first hour (issue 23): a frame limit to try a long clip
(``-o frames=N``), and one line when nothing was found."""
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
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert list(LabPipeline().observe(str(clip), models=_models(), consequences="off", frames=20,
                                          progress="1")) == []
    err = capsys.readouterr().err
    assert "frame 20/20" in err and "frame 21" not in err and "/60" not in err
    assert any(str(w.message).startswith("lab: nothing found in 20 frames") for w in caught)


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


def test_a_colour_clip_with_nothing_found_says_so_in_one_line(clip):
    """vtest.avi's first 150 frames (people walking) ran to no triplet in silence, exit 0; now one
    line says nothing was found in how many frames, and what was seen."""
    from perception_plugins.pipelines.labstream import LabStream, _warn_input
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert list(LabPipeline().observe(str(clip), models=_models(), consequences="off")) == []
    said = [str(w.message) for w in caught if str(w.message).startswith("lab:")]
    assert len(said) == 1 and said[0].startswith("lab: nothing found in 60 frames: a hand was seen in ")
    assert "never grasping for 8 frames in a row (option min_run)" in said[0]
    lab = LabStream(_models())
    for grasps, hands, words in ((0, 0, "no hand was seen"), (2, 40, "grasped 2 time(s), with no object")):
        lab.grasps, lab.hand_frames = grasps, hands
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            _warn_input(50, True, lab)
        assert len(caught) == 1 and words in str(caught[0].message)
    lab.found = 1
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _warn_input(50, True, lab)
    assert caught == []                         # something found: nothing to say


def test_a_stop_notes_the_frame_and_ends_the_progress_line(clip, capsys, monkeypatch):
    """A stop (Ctrl-C, SIGTERM: a KeyboardInterrupt) inside the lab notes how far it got and ends
    the progress line with a newline; the worker child is stopped."""
    import signal

    from perception_plugins.pipelines import labstream
    from reasoner.cli import Stopped
    scaled_frame, workers = labstream.scaled_frame, []

    def scaled(frame, scale):
        if frame.index == 10:
            raise Stopped(signal.SIGTERM)
        return scaled_frame(frame, scale)
    monkeypatch.setattr(labstream, "scaled_frame", scaled)
    started = labstream.ConsequenceWorker

    def worker(work):
        workers.append(started(work))
        return workers[-1]
    monkeypatch.setattr(labstream, "ConsequenceWorker", worker)
    with pytest.raises(Stopped) as stop:
        list(LabPipeline().observe(str(clip), models=_models(), consequences="on", workers="1", progress="1"))
    assert stop.value.__notes__ == ["lab: at frame 10 of 60"]
    err = capsys.readouterr().err
    assert err.endswith("\n") and err.rsplit("\r", 1)[-1].startswith("lab: stopped, frame 10/60, 0 found")
    assert len(workers) == 1 and workers[0].proc.poll() is not None


def test_a_folder_frame_of_another_size_is_named_by_its_file(tmp_path):
    """`mirror observe consequences frames/` said 'frames: frame 1 is 600×400, earlier frames are
    512×512': neither the file nor which one the earlier frames are."""
    import cv2
    import numpy as np
    for name, (w, h) in (("a.png", (512, 512)), ("b.png", (600, 400)), ("c.png", (512, 512))):
        cv2.imwrite(str(tmp_path / name), np.full((h, w, 3), 120, np.uint8))
    with pytest.raises(PerceptionError) as err:
        list(open_video(str(tmp_path)))
    assert str(err.value) == (f"{tmp_path / 'b.png'}: frame 1 is 600×400, earlier frames are 512×512 "
                              "(as a.png, the folder's first image)")
