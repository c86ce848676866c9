"""Bad video files get one clear error: an MP4 cut before its index, an empty file (issue 23)."""
import cv2
import numpy as np
import pytest

from perception_plugins import video as video_mod
from perception_plugins.video import open_video
from reasoner.cli import main
from reasoner.errors import PerceptionError

NO_INDEX = "no index (no 'moov' box): it is truncated"


def _mp4(path, frames=12):
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 10.0, (64, 48))
    if not writer.isOpened():
        pytest.skip("this OpenCV build cannot write mp4v")
    for i in range(frames):
        img = np.full((48, 64, 3), (i * 20) % 256, np.uint8)
        cv2.rectangle(img, (i * 3, 10), (i * 3 + 12, 30), (0, 0, 255), -1)
        writer.write(img)
    writer.release()
    return path


@pytest.fixture
def cut_mp4(tmp_path):
    data = _mp4(tmp_path / "whole.mp4").read_bytes()
    moov = data.find(b"moov")
    assert data[4:8] == b"ftyp" and moov > 8, "OpenCV's mp4v writer puts the index after the frames"
    cut = tmp_path / "cut.mp4"
    cut.write_bytes(data[:moov - 4])        # everything before the 'moov' box's size field
    return cut


def test_whole_mp4_opens(tmp_path):
    video = open_video(_mp4(tmp_path / "ok.mp4"))
    assert len(list(video)) == 12


def test_mp4_cut_before_its_index_says_so(cut_mp4):
    with pytest.raises(PerceptionError, match="no index") as err:
        open_video(cut_mp4)
    assert err.value.source == str(cut_mp4)
    assert NO_INDEX in str(err.value) and "\n" not in str(err.value)


def test_empty_file_says_it_is_empty(tmp_path):
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    with pytest.raises(PerceptionError, match="empty") as err:
        open_video(empty)
    assert err.value.source == str(empty)


def test_not_an_mp4_keeps_the_general_message(tmp_path):
    bad = tmp_path / "notes.mp4"
    bad.write_bytes(b"this is not a video at all\n" * 10)
    with pytest.raises(PerceptionError, match="OpenCV cannot read this file as a video"):
        open_video(bad)


def test_moov_across_a_chunk_boundary_is_found(tmp_path, monkeypatch):
    monkeypatch.setattr(video_mod, "_SCAN_CHUNK", 8)
    f = tmp_path / "x.mp4"
    f.write_bytes(b"\0\0\0\x10ftypisom" + b"\0" * 7 + b"mo" + b"ov" + b"\0" * 20)
    assert not video_mod._mp4_without_index(f)
    g = tmp_path / "y.mp4"
    g.write_bytes(b"\0\0\0\x10ftypisom" + b"\0" * 40)
    assert video_mod._mp4_without_index(g)
    h = tmp_path / "z.avi"
    h.write_bytes(b"RIFF\0\0\0\0AVI " + b"\0" * 40)
    assert not video_mod._mp4_without_index(h)


@pytest.mark.parametrize("command", [["observe", "lab"], ["observe", "consequences"]])
@pytest.mark.parametrize("case, message", [("cut", NO_INDEX), ("empty", "the video file is empty")])
def test_cli_exits_2_with_one_line(command, case, message, cut_mp4, tmp_path, capsys):
    if case == "cut":
        path = cut_mp4
    else:
        path = tmp_path / "empty.mp4"
        path.write_bytes(b"")
    assert main([*command, str(path)]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and str(path) in lines[0], out.err


def test_a_folder_of_webp_frames_is_a_video(tmp_path):
    """WebP frames (what many tools export now) are read like PNG and JPEG ones, in name order."""
    for i in range(3):
        assert cv2.imwrite(str(tmp_path / f"{i:02d}.webp"), np.full((24, 32, 3), 60 * i, np.uint8),
                           [cv2.IMWRITE_WEBP_QUALITY, 101])
    frames = list(open_video(tmp_path))
    assert [int(f.image[0, 0, 0]) for f in frames] == [0, 60, 120] and frames[0].size == (32, 24)


@pytest.mark.parametrize("content", [b"hello world\n", b"\xff\xd8\xff\xe0garbage"])
def test_a_file_named_as_an_image_that_is_none_says_so(tmp_path, content):
    """A .jpg that is text or a cut JPEG header: the message `mirror hands` gives, not one about
    the frames a video header announces (it has none)."""
    path = tmp_path / "text.jpg"
    path.write_bytes(content)
    with pytest.raises(PerceptionError, match="not an image file OpenCV can read") as err:
        open_video(path)
    assert "header announces" not in str(err.value)
