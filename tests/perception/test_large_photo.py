"""A JPEG photograph over the pixel limit (a phone's 24-megapixel photo) is decoded 2, 4 or 8 times
smaller a side with a warning instead of refused; `mirror hands` gives its hands in the original's
pixels. Other formats over the limit, and JPEGs that even 1/8 a side would not bring under it, are
still refused before decoding."""
from __future__ import annotations

import json
import struct
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception_plugins.realhands.images import read_photo
from perception_plugins.video import MAX_PIXELS, check_image_file, jpeg_reduction
from reasoner.errors import ResourceLimitError

MESSI = Path("/usr/share/doc/opencv-doc/examples/data/messi5.jpg")


def _jpeg_header(path: Path, w: int, h: int) -> Path:
    """SOI and a baseline frame header claiming ``w``×``h`` (nothing to decode)."""
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 17, 8, h, w, 3) + bytes([1, 0x11, 0, 2, 0x11, 1, 3, 0x11, 1])
    path.write_bytes(b"\xff\xd8" + sof + b"\xff\xd9")
    return path


def test_the_reduction_is_the_least_that_fits(tmp_path):
    assert jpeg_reduction(_jpeg_header(tmp_path / "a.jpg", 4000, 3000), (4000, 3000)) == 1
    assert jpeg_reduction(_jpeg_header(tmp_path / "b.jpg", 6016, 4016), (6016, 4016)) == 2
    assert jpeg_reduction(_jpeg_header(tmp_path / "c.jpg", 16000, 9000), (16000, 9000)) == 4
    assert jpeg_reduction(_jpeg_header(tmp_path / "d.jpg", 60000, 60000), (60000, 60000)) == 0


def test_only_a_reducible_jpeg_passes_the_header_check(tmp_path):
    big = _jpeg_header(tmp_path / "big.jpg", 6016, 4016)
    with pytest.raises(ResourceLimitError, match="6016×4016"):
        check_image_file(big)
    assert check_image_file(big, reducible=True) == (6016, 4016)
    with pytest.raises(ResourceLimitError, match="60000×60000"):
        check_image_file(_jpeg_header(tmp_path / "huge.jpg", 60000, 60000), reducible=True)
    png = tmp_path / "big.png"   # a PNG header claiming 6016×4016: no way to decode it smaller
    ihdr = struct.pack(">IIBBBBB", 6016, 4016, 8, 2, 0, 0, 0)
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr + b"\0\0\0\0")
    with pytest.raises(ResourceLimitError, match="6016×4016"):
        check_image_file(png, reducible=True)


def test_a_large_jpeg_is_decoded_smaller_with_its_scale(tmp_path):
    img = np.zeros((4100, 4200, 3), np.uint8)
    cv2.rectangle(img, (1000, 800), (3000, 3000), (40, 200, 90), -1)
    path = tmp_path / "large.jpg"
    cv2.imwrite(str(path), img, [cv2.IMWRITE_JPEG_QUALITY, 80])
    assert 4100 * 4200 > MAX_PIXELS
    with pytest.warns(UserWarning, match=r"4200×4100 is over the limit .* decoded at 1/2 a side \(2100×2050\)"):
        photo = read_photo(path)
    assert photo.image.shape == (2050, 2100, 3) and photo.scale == (2.0, 2.0)
    ys, xs = np.nonzero(photo.image[:, :, 1] > 150)
    assert abs(xs.min() * 2 - 1000) <= 4 and abs(ys.max() * 2 - 3000) <= 4


@pytest.mark.skipif(not MESSI.is_file(), reason="opencv-doc's messi5.jpg is not installed")
def test_mirror_hands_gives_a_large_photos_hands_in_its_own_pixels(tmp_path):
    small = cv2.imread(str(MESSI))
    big = cv2.resize(small, None, fx=10, fy=10, interpolation=cv2.INTER_CUBIC)   # 5480×3420: over the limit
    path = tmp_path / "messi_x10.jpg"
    cv2.imwrite(str(path), big, [cv2.IMWRITE_JPEG_QUALITY, 92])

    def hands(p):
        out = subprocess.run([sys.executable, "-m", "reasoner.cli", "hands", "--json", str(p)],
                             capture_output=True, text=True, timeout=300, check=False)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)["hands"], out.stderr

    found, err = hands(path)
    assert "decoded at 1/2 a side (2740×1710)" in err and "Traceback" not in err
    ref, _ = hands(MESSI)
    assert found and len(found) == len(ref)
    for a, b in zip(sorted(found, key=lambda h: h["box"][0]), sorted(ref, key=lambda h: h["box"][0])):
        size = 10 * max(b["box"][2] - b["box"][0], b["box"][3] - b["box"][1])
        assert all(abs(x - 10 * y) <= 0.25 * size for x, y in zip(a["box"], b["box"]))
        assert abs(a["keypoints"][0][0] - 10 * b["keypoints"][0][0]) <= 0.25 * size
