"""The grasp plugin's training-image folders are read through the project's image reader
(``video.imread``: a PNG's damaged colour profile prints no libpng ``iCCP`` line), and the HoG
baseline's module imports no scikit-learn (imported where it is used: seconds of start-up)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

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


def test_importing_the_hog_baseline_imports_no_scikit_learn():
    code = ("import sys\n"
            "import perception_plugins.grasp.hog_baseline as h\n"
            "assert callable(h.train_hog_bow_svm) and callable(h.new_svm)\n"
            "print(sorted(m for m in sys.modules if m == 'sklearn' or m.startswith('sklearn.')))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          check=False, cwd=Path(__file__).resolve().parents[3])
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_the_baseline_still_trains_and_its_svm_is_sklearns():
    pytest.importorskip("sklearn")
    from sklearn.svm import SVC

    from perception_plugins.grasp.hog_baseline import new_svm, train_hog_bow_svm
    rng = np.random.default_rng(3)
    images = [rng.integers(0, 255, (32, 32)).astype(np.uint8) for _ in range(12)]
    labels = ["a", "b", "c"] * 4
    model = train_hog_bow_svm(images, labels, words=8)
    assert model.classes == ("a", "b", "c") and len(model.predict(images[:3])) == 3
    assert isinstance(new_svm(), SVC) and new_svm().get_params()["C"] == 10.0
