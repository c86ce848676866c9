"""A truncated JPEG (task I, item 1): told by its header walk (``image_header.jpeg_truncated``),
read by ``realhands.images.read_image`` with one warning naming the file and no raw libjpeg line
on stderr ('Premature end of JPEG file'), refused naming it when nothing of it decodes."""
import warnings

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from perception_plugins.image_header import jpeg_truncated
from perception_plugins.realhands.images import read_image


def _jpeg(tmp_path, name="full.jpg") -> bytes:
    rng = np.random.default_rng(3)
    img = cv2.GaussianBlur(rng.integers(0, 256, (240, 320, 3), dtype=np.uint8), (5, 5), 0)
    ok, data = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 90])
    assert ok
    (tmp_path / name).write_bytes(data.tobytes())
    return data.tobytes()


def test_jpeg_truncated_tells_a_cut_file_from_a_whole_one(tmp_path):
    data = _jpeg(tmp_path)
    (tmp_path / "half.jpg").write_bytes(data[: len(data) // 2])            # cut in its compressed data
    (tmp_path / "head.jpg").write_bytes(b"\xff\xd8\xff\xe0garbage")          # cut inside a segment
    (tmp_path / "tail.jpg").write_bytes(data + b"\x00" * 100 + b"junk")     # bytes after the marker
    _ok, png = cv2.imencode(".png", np.zeros((20, 20, 3), np.uint8))
    (tmp_path / "a.png").write_bytes(png.tobytes())
    assert jpeg_truncated(tmp_path / "half.jpg") and jpeg_truncated(tmp_path / "head.jpg")
    assert not jpeg_truncated(tmp_path / "full.jpg") and not jpeg_truncated(tmp_path / "tail.jpg")
    assert not jpeg_truncated(tmp_path / "a.png") and not jpeg_truncated(tmp_path / "missing.jpg")


def test_a_truncated_jpeg_is_read_with_a_warning_and_no_libjpeg_line(tmp_path, capfd):
    data = _jpeg(tmp_path)
    half = tmp_path / "half.jpg"
    half.write_bytes(data[: len(data) // 2])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        img = read_image(half)
    assert img.shape == (240, 320, 3)
    assert [str(w.message) for w in caught] == [
        (f"{half}: truncated JPEG (the file ends before its end-of-image marker): read as far as it "
        "decodes (the rest of the picture is the decoder's filling: hands there are not found)")]
    assert capfd.readouterr().err == ""                 # was: 'Premature end of JPEG file'
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        read_image(tmp_path / "full.jpg")
    assert caught == []


def test_a_truncated_jpeg_nothing_of_which_decodes_is_refused_naming_it(tmp_path, capfd):
    from reasoner.errors import PerceptionError
    bad = tmp_path / "trunc.jpg"
    bad.write_bytes(b"\xff\xd8\xff\xe0garbage")
    with pytest.raises(PerceptionError, match=r"trunc\.jpg: truncated JPEG .*: nothing of it decodes"):
        read_image(bad)
    assert capfd.readouterr().err == ""
