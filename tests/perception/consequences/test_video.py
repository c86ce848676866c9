"""Video input: files, folders, iterators, depth, and the errors bad input gets."""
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
