"""Issue 23, what bad input gets: ``mirror hands`` on an empty (0-byte) file says it is empty, as
``mirror observe`` does of an empty video, instead of "not an image file OpenCV can read"."""
from __future__ import annotations

import pytest

pytest.importorskip("numpy")
pytest.importorskip("cv2")

from perception_plugins.realhands.images import check_image_path, read_image, read_photo
from reasoner.cli import main
from reasoner.errors import PerceptionError


@pytest.mark.parametrize("name", ["empty.jpg", "empty.png", "empty"])
def test_an_empty_file_is_said_to_be_empty(tmp_path, name):
    empty = tmp_path / name
    empty.write_bytes(b"")
    for read in (check_image_path, read_image, read_photo):
        with pytest.raises(PerceptionError, match=r"the image file is empty \(0 bytes\)") as info:
            read(empty)
        assert str(empty) in str(info.value)


def test_mirror_hands_on_an_empty_file_exits_2_with_one_line(tmp_path, capsys, monkeypatch):
    from perception_plugins import realhands
    monkeypatch.setattr(realhands, "HandDetector", lambda passes: None, raising=False)
    monkeypatch.setattr(realhands, "read_hands", lambda image, detector, **kw: ())
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    assert main(["hands", str(empty), "--json"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == f"mirror: error: {empty}: the image file is empty (0 bytes)\n"
