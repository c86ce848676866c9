"""Video input: files, folders, iterators, depth, and the errors bad input gets."""
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception_plugins.video import open_video, read_frames, write_video
from reasoner.errors import PerceptionError


def _frames(n=5, w=32, h=24):
    return [np.full((h, w, 3), 10 * i, np.uint8) for i in range(n)]


def test_iterator_and_array_sources():
    frames = read_frames(iter(_frames()))
    assert [f.index for f in frames] == [0, 1, 2, 3, 4]
    assert frames[0].size == (32, 24) and frames[2].image[0, 0, 0] == 20
    v = open_video(np.stack(_frames()), fps=10)
    assert v.fps == 10 and v.frame_count == 5 and v.size == (32, 24)
    assert [round(f.time, 2) for f in v] == [0.0, 0.1, 0.2, 0.3, 0.4]


def test_video_file_and_folder_round_trip(tmp_path):
    write_video(tmp_path / "a.avi", _frames(6), fps=12)
    v = open_video(tmp_path / "a.avi")
    assert v.size == (32, 24) and abs(v.fps - 12) < 1e-6
    got = list(v)
    assert len(got) == 6 and abs(int(got[3].image.mean()) - 30) <= 3
    write_video(tmp_path / "seq", _frames(4))
    assert len(read_frames(tmp_path / "seq")) == 4


def test_depth_stream(tmp_path):
    depth = np.random.default_rng(0).uniform(0.5, 2, (5, 24, 32)).astype(np.float32)
    np.save(tmp_path / "d.npy", depth)
    frames = read_frames(_frames(), depth=tmp_path / "d.npy")
    assert np.allclose(frames[4].depth, depth[4])
    folder = tmp_path / "dpng"
    folder.mkdir()
    for i in range(5):
        cv2.imwrite(str(folder / f"{i:03d}.png"), (depth[i] * 1000).astype(np.uint16))
    frames = read_frames(_frames(), depth=folder)
    assert frames[1].depth.dtype == np.float32 and abs(frames[1].depth[0, 0] - int(depth[1, 0, 0] * 1000)) < 1


@pytest.mark.parametrize("make, message", [
    (lambda p: p / "missing.avi", "no such video"),
    (lambda p: (p / "bad.avi").write_bytes(b"not a video at all") and p / "bad.avi", "cannot read"),
    (lambda p: (p / "empty").mkdir() or p / "empty", "holds no images"),
])
def test_unreadable_sources(tmp_path, make, message):
    with pytest.raises(PerceptionError, match=message):
        list(open_video(make(tmp_path)))


def test_zero_frames_and_changing_size():
    with pytest.raises(PerceptionError, match="no frames"):
        open_video(iter([]))
    frames = _frames(3) + [np.zeros((10, 10, 3), np.uint8)]
    with pytest.raises(PerceptionError, match="frame 3 is 10×10"):
        read_frames(frames)


def test_depth_of_wrong_length_or_size():
    with pytest.raises(PerceptionError, match="depth stream has 3 frames, video has 5"):
        read_frames(_frames(5), depth=np.zeros((3, 24, 32)))
    with pytest.raises(PerceptionError, match="ends at frame 3"):
        read_frames(_frames(5), depth=iter([np.zeros((24, 32))] * 3))
    with pytest.raises(PerceptionError, match="depth frame 0 is 8×8"):
        read_frames(_frames(2), depth=np.zeros((2, 8, 8)))


def test_a_video_reads_once():
    v = open_video(_frames(2))
    list(v)
    with pytest.raises(PerceptionError, match="already read"):
        list(v)


# ---------------------------------------------------------------- truncated and damaged files (issue 21)

OPENCV_SAMPLE = Path("/usr/share/doc/opencv-doc/examples/data/Megamind.avi")


def _truncated(tmp_path, source: Path, keep: float) -> Path:
    """A copy of ``source`` cut to ``keep`` of its bytes (a download or a copy that stopped)."""
    data = source.read_bytes()
    out = tmp_path / f"cut_{source.name}"
    out.write_bytes(data[:int(len(data) * keep)])
    return out


def test_truncated_video_file_says_how_many_frames_were_read(tmp_path):
    whole = write_video(tmp_path / "whole.avi", [np.random.default_rng(i).integers(0, 255, (48, 64, 3), np.uint8)
                                                 for i in range(24)], fps=12)
    assert len(read_frames(whole)) == 24          # the whole file reads without complaint
    cut = _truncated(tmp_path, whole, 0.5)
    v = open_video(cut)
    assert v.frame_count == 24                    # the header still announces every frame
    with pytest.raises(PerceptionError, match=r"ended early: (\d+) of the 24 frames") as info:
        list(v)
    assert info.value.source == str(cut)
    read = int(info.value.message.split(": ", 1)[1].split()[0])
    assert 0 < read < 24


def test_video_damaged_mid_file_is_reported(tmp_path):
    whole = write_video(tmp_path / "whole.avi", [np.random.default_rng(i).integers(0, 255, (48, 64, 3), np.uint8)
                                                 for i in range(24)], fps=12)
    data = bytearray(whole.read_bytes())
    middle = len(data) // 2
    data[middle:middle + 4000] = bytes(4000)      # zeroed blocks in the middle, the end intact
    damaged = tmp_path / "damaged.avi"
    damaged.write_bytes(bytes(data))
    with pytest.raises(PerceptionError, match="ended early: .* of the 24 frames"):
        read_frames(damaged)


@pytest.mark.skipif(not OPENCV_SAMPLE.is_file(), reason="opencv-doc's sample videos are not installed "
                                                          "(scripts/setup-system.sh installs them)")
def test_truncated_opencv_sample_video(tmp_path):
    cut = _truncated(tmp_path, OPENCV_SAMPLE, 0.3)
    with pytest.raises(PerceptionError, match="ended early: .* of the 270 frames its header announces"):
        read_frames(cut)


def test_ffmpeg_decoder_lines_are_silenced(tmp_path):
    """The raw ``[mjpeg @ 0x…] overread 8`` lines do not reach stderr; the error says it all."""
    # 160×120 noise: each JPEG frame is ~15 kB, so the cut falls inside a frame and the decoder complains
    whole = write_video(tmp_path / "whole.avi", [np.random.default_rng(i).integers(0, 255, (120, 160, 3), np.uint8)
                                                 for i in range(12)], fps=12)
    cut = _truncated(tmp_path, whole, 0.5)
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENCV_FFMPEG")}
    code = ("import sys\nfrom perception_plugins.video import read_frames\nfrom reasoner.errors import MirrorError\n"
            "try:\n    read_frames(sys.argv[1])\nexcept MirrorError as exc:\n    print(exc.message)\n")
    done = subprocess.run([sys.executable, "-c", code, str(cut)], check=False, capture_output=True, text=True, env=env,
                          cwd=Path(__file__).resolve().parents[3], timeout=120)
    assert done.stdout.startswith("the video file ended early") and done.stdout.count("\n") == 1, done.stdout
    assert done.stderr == "", done.stderr
    env["OPENCV_FFMPEG_LOGLEVEL"] = "16"    # the user's own setting wins: the decoder speaks (OpenCV prints to stdout)
    done = subprocess.run([sys.executable, "-c", code, str(cut)], check=False, capture_output=True, text=True, env=env,
                          cwd=Path(__file__).resolve().parents[3], timeout=120)
    assert "ended early" in done.stdout and "FFMPEG" in done.stdout + done.stderr
