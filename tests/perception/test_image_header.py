"""Issue 21 §2: an image's size is read from its header and an oversized image refused before it
is decoded (a 2.6 MB PNG of 30000×30000 cost 5.6 GB and 42 s before the frame-size check)."""
from __future__ import annotations

import struct
import zlib

import pytest

np = pytest.importorskip("numpy")
cv2 = pytest.importorskip("cv2")

from perception_plugins.image_header import image_size  # noqa: E402
from perception_plugins.video import MAX_PIXELS, check_image_file, open_video  # noqa: E402
from reasoner.errors import PerceptionError, ResourceLimitError  # noqa: E402


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def huge_png(path, width=30000, height=30000):
    """A PNG whose header claims ``width``×``height`` (its pixel data cut short: never decoded)."""
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
                     + _chunk(b"IDAT", zlib.compress(b"\0" * 1000)) + _chunk(b"IEND", b""))
    return path


def huge_jpeg(path, width=30000, height=30000):
    """A JPEG header (APP0, then a baseline frame header) claiming ``width``×``height``."""
    app0 = b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0"
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, height, width, 1) + b"\x01\x11\x00"
    path.write_bytes(b"\xff\xd8" + app0 + b"\xff\xff" + sof + b"\xff\xd9")
    return path


@pytest.mark.parametrize("suffix", [".png", ".jpg", ".bmp", ".tif", ".ppm", ".pgm"])
def test_size_matches_the_decoder(tmp_path, suffix):
    img = np.random.default_rng(0).integers(0, 255, (37, 53, 3), np.uint8)
    if suffix == ".pgm":
        img = img[:, :, 0]
    path = tmp_path / f"a{suffix}"
    assert cv2.imwrite(str(path), img)
    decoded = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert image_size(path) == (decoded.shape[1], decoded.shape[0]) == (53, 37)


def test_sixteen_bit_png_and_pam(tmp_path):
    path = tmp_path / "depth.png"
    cv2.imwrite(str(path), np.zeros((20, 30), np.uint16))
    assert image_size(path) == (30, 20)
    pam = tmp_path / "a.pam"
    pam.write_bytes(b"P7\nWIDTH 7\nHEIGHT 5\nDEPTH 1\nMAXVAL 255\nTUPLTYPE GRAYSCALE\nENDHDR\n" + b"\0" * 35)
    assert image_size(pam) == (7, 5)
    pgm = tmp_path / "c.pgm"
    pgm.write_bytes(b"P2\n# a comment 999 999\n4 3\n255\n" + b"0 " * 12)
    assert image_size(pgm) == (4, 3)


@pytest.mark.parametrize("data", [b"", b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"BM\0\0", b"II*\0\xff\xff\xff\x7f",
                                  b"P6\n", b"GIF89a....", b"not an image at all"])
def test_unknown_or_damaged_headers_give_none(tmp_path, data):
    path = tmp_path / "x.png"
    path.write_bytes(data)
    assert image_size(path) is None
    check_image_file(path)              # no verdict: the decoder reports it as before


def test_missing_file_gives_none(tmp_path):
    assert image_size(tmp_path / "missing.png") is None


@pytest.mark.parametrize("make", [huge_png, huge_jpeg])
def test_huge_image_refused_before_decoding(tmp_path, make):
    path = make(tmp_path / ("big.png" if make is huge_png else "big.jpg"))
    assert image_size(path) == (30000, 30000)
    with pytest.raises(ResourceLimitError, match=f"30000×30000 \\(from its header\\), more than the limit of {MAX_PIXELS}"):
        open_video(path)                # a single image as the video
    folder = tmp_path / "frames"
    folder.mkdir()
    cv2.imwrite(str(folder / "00000.png"), np.zeros((8, 8, 3), np.uint8))
    path.rename(folder / ("00001" + path.suffix))
    video = open_video(folder)          # frame 0 is fine; frame 1 is refused from its header
    with pytest.raises(ResourceLimitError, match="frame 1 is 30000×30000"):
        list(video)


def test_limit_edge_is_inclusive(tmp_path):
    ok = huge_png(tmp_path / "ok.png", 4096, 4096)
    check_image_file(ok)
    with pytest.raises(ResourceLimitError):
        check_image_file(huge_png(tmp_path / "over.png", 4097, 4096))


def test_huge_depth_image_refused(tmp_path):
    frames = tmp_path / "rgb"
    depth = tmp_path / "depth"
    frames.mkdir()
    depth.mkdir()
    cv2.imwrite(str(frames / "0.png"), np.zeros((8, 8, 3), np.uint8))
    huge_png(depth / "0.png")
    with pytest.raises(ResourceLimitError, match="depth image is 30000×30000"):
        list(open_video(frames, depth=depth))


def test_huge_training_image_refused(tmp_path):
    from perception_plugins.grasp.folders import load_image_folder
    (tmp_path / "pinch").mkdir()
    huge_png(tmp_path / "pinch" / "a.png")
    with pytest.raises(ResourceLimitError, match="30000×30000"):
        load_image_folder(tmp_path, 32, grey=True)


def test_damaged_image_still_unreadable(tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "0.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(PerceptionError, match="unreadable image"):
        open_video(folder)


def test_huge_video_refused_from_its_container_header(tmp_path):
    from perception_plugins.video import write_video
    frame = np.zeros((4112, 4096, 3), np.uint8)   # MJPG keeps multiples of 16
    path = write_video(tmp_path / "big.avi", [frame, frame])
    with pytest.raises(ResourceLimitError, match="frames are 4096×4112, more than the limit"):
        open_video(path)
