"""`mirror observe consequences` in a newcomer's first hour (issue 23): a frame limit to try a
long clip (``-o frames=N``), a stop that says how far it got, and ``debug_dir`` that only adds
overlays (the demo reported 0 events: its debug path calibrated with the whole run's load)."""
from __future__ import annotations

import signal

import pytest

from perception_plugins.consequences import pipeline
from perception_plugins.consequences.plugin import ConsequencesPlugin
from perception_plugins.video import write_video
from reasoner.errors import PerceptionError
from tests.perception.test_lab_stream import _frames


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    return write_video(tmp_path_factory.mktemp("clip") / "clip.avi", _frames(60))


def test_frames_option_reads_only_the_first_frames(clip, capsys):
    list(ConsequencesPlugin().observe(str(clip), frames=20, progress="1"))
    err = capsys.readouterr().err
    assert "frame 20/20" in err and "frame 21" not in err and "/60" not in err
    assert err.rsplit("\r", 1)[-1].startswith("consequences: done, frame 20/20")


@pytest.mark.parametrize("value", [0, -1, 2.5, "abc", "2.5", True])
def test_a_bad_frame_limit_is_a_clear_error(clip, value):
    with pytest.raises(PerceptionError, match=r"consequences: option frames=.* must be a whole number >= 1"):
        list(ConsequencesPlugin().observe(str(clip), frames=value))


def test_the_frame_limit_from_the_command_line(clip, capsys):
    from reasoner.cli import main
    assert main(["observe", "consequences", str(clip), "-o", "frames=0"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.strip() == "mirror: error: consequences: option frames=0 must be a whole number >= 1"
    assert main(["observe", "consequences", str(clip), "-o", "frame=5"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mirror: error: consequences: unknown option 'frame' (known: ") and " frames," in err
    with pytest.raises(SystemExit) as done:
        main(["observe", "consequences", "--help"])
    assert done.value.code == 0
    assert "frames (read only the first N frames, to try a long clip)" in " ".join(capsys.readouterr().out.split())


def test_a_stop_notes_the_frame_and_ends_the_progress_line(clip, capsys, monkeypatch):
    """A stop (Ctrl-C, SIGTERM: a KeyboardInterrupt) notes how far it got; the progress line ends
    with the stage 'stopped' and a newline (the CLI's last line comes after it)."""
    from reasoner.cli import Stopped
    scaled_frame = pipeline.scaled_frame

    def scaled(frame, scale):
        if frame.index == 10:
            raise Stopped(signal.SIGTERM)
        return scaled_frame(frame, scale)
    monkeypatch.setattr(pipeline, "scaled_frame", scaled)
    with pytest.raises(Stopped) as stop:
        list(ConsequencesPlugin().observe(str(clip), progress="1"))
    assert stop.value.__notes__ == ["consequences: at frame 10 of 60"]
    err = capsys.readouterr().err
    assert err.endswith("\n") and err.rsplit("\r", 1)[-1].startswith("consequences: stopped, frame 10/60, 0 found")


def test_progress_done_takes_the_stage():
    import io
    stream = io.StringIO()
    bar = pipeline.Progress(5, "x", force=True, stream=stream)
    bar.update(3, 1)
    bar.done(1, stage="stopped")
    assert stream.getvalue().endswith("\n") and stream.getvalue().rsplit("\r", 1)[-1].startswith("x: stopped, frame 3/5, 1 found")


def test_the_lab_stop_line_uses_the_same_done():
    import io

    from perception_plugins.pipelines.labstream import _end_stopped
    stream = io.StringIO()
    bar = pipeline.Progress(60, "lab", force=True, stream=stream)
    _end_stopped(bar, 10, 2)
    assert stream.getvalue().startswith("\rlab: stopped, frame 10/60, 2 found") and stream.getvalue().endswith("\n")


def test_debug_dir_only_adds_overlays(tmp_path):
    """The demo's own video (kitchen, seed 3): with debug_dir the three detections were abstained
    on at p 0.48 (calibrated with the whole run's churn), without it reported at 0.91-0.98."""
    from reasoner.demo import generator
    video = tmp_path / "kitchen.avi"
    generator("kitchen")(video, seed=3)
    plain = list(ConsequencesPlugin().observe(str(video)))
    debug = list(ConsequencesPlugin().observe(str(video), debug_dir=str(tmp_path / "dbg")))
    assert plain and debug == plain
    assert (tmp_path / "dbg" / "timeline.png").exists() and len(list((tmp_path / "dbg").glob("frame_*.png"))) == 120
