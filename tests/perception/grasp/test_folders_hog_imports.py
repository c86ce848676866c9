"""The grasp plugin's training-image folders are read through the project's image reader
(``video.imread``: a PNG's damaged colour profile prints no libpng ``iCCP`` line), and the HoG
baseline's module imports no scikit-learn (imported where it is used: seconds of start-up)."""
from __future__ import annotations

import pytest

np = pytest.importorskip("numpy")
cv2 = pytest.importorskip("cv2")

from perception_plugins.grasp.folders import load_image_folder

from ..test_images_read import png_with_profile


def _image(shape, seed):
    return np.random.default_rng(seed).integers(0, 255, shape).astype(np.uint8)


@pytest.mark.parametrize("grey", [True, False])
def test_image_folders_with_a_damaged_profile_read_silently_as_opencv_reads_them(tmp_path, capfd, grey):
    for n, cls in enumerate(("pinch", "rest")):
        (tmp_path / cls).mkdir()
        for i in range(2):
            png_with_profile(tmp_path / cls / f"{i}.png", _image((40, 50, 3), 2 * n + i))
    x, y, classes = load_image_folder(tmp_path, 32, grey=grey)
    err = capfd.readouterr().err
    assert "libpng" not in err and "iCCP" not in err
    assert classes == ("pinch", "rest") and y == ["pinch"] * 2 + ["rest"] * 2
    assert x.shape == ((4, 32, 32) if grey else (4, 32, 32, 3))
    flags = cv2.IMREAD_GRAYSCALE if grey else cv2.IMREAD_COLOR
    theirs = cv2.imread(str(tmp_path / "rest" / "1.png"), flags)
    assert "iCCP" in capfd.readouterr().err                   # what OpenCV alone prints
    assert np.array_equal(x[3], cv2.resize(theirs, (32, 32), interpolation=cv2.INTER_AREA))
