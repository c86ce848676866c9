import numpy as np
import pytest

from reasoner.errors import PerceptionError
from perception_plugins.grasp.cnn import (ARCHS, build_network, evaluate_cnn, evaluate_labels, load_cnn,
                                          plot_confusion, train_cnn)
from perception_plugins.grasp.folders import load_image_folder
from perception_plugins.grasp.hog_baseline import hog_blocks, train_hog_bow_svm
from perception_plugins.grasp.patches import (grasp_classes, object_classes, render_hand_patches,
                                              render_object_patches)

import torch

SIX = ("apple", "carrot", "cucumber", "knife", "plate", "tomato")


@pytest.mark.parametrize("arch,shape,n", [("grasp7", (1, 64, 64), 7), ("grasp6", (1, 32, 32), 6),
                                          ("object48", (3, 32, 32), 48)])
def test_architectures_as_specified(arch, shape, n):
    net = build_network(arch, n)
    convs = [m for m in net if isinstance(m, torch.nn.Conv2d)]
    assert [c.out_channels for c in convs] == [32, 32, 64] and all(c.kernel_size == (5, 5) for c in convs)
    pools = [type(m).__name__ for m in net if "Pool" in type(m).__name__]
    assert pools == ["MaxPool2d", "AvgPool2d", "AvgPool2d"]
    fcs = [m.out_features for m in net if isinstance(m, torch.nn.Linear)]
    assert fcs == ([7] if arch == "grasp7" else [64, n])
    assert net(torch.zeros(2, *shape)).shape == (2, n)


def test_patch_generators_shapes_and_determinism():
    x, y = render_hand_patches("image7", 2, size=64, seed=3)
    assert x.shape == (14, 64, 64) and x.dtype == np.uint8 and y[0] == "power_cylindrical"
    assert set(y) == set(grasp_classes("image7"))
    x2, _ = render_hand_patches("image7", 2, size=64, seed=3)
    assert np.array_equal(x, x2)
    o, names = render_object_patches(1, seed=0)
    assert o.shape == (48, 32, 32, 3) and tuple(names) == object_classes() and len(set(names)) == 48


def test_training_is_seeded_learns_and_round_trips(tmp_path):
    x, y = render_object_patches(30, seed=0, classes=SIX)
    a = train_cnn("object48", x, y, classes=SIX, epochs=3, batch_size=16, seed=7)
    b = train_cnn("object48", x, y, classes=SIX, epochs=3, batch_size=16, seed=7)
    assert all(torch.equal(a.state[k], b.state[k]) for k in a.state)
    assert a.history[-1][0] < a.history[0][0] and a.history[-1][1] < a.history[0][1]  # loss falls, rate decays
    xt, yt = render_object_patches(10, seed=1, classes=SIX)
    ev = evaluate_cnn(a, xt, yt)
    assert ev.accuracy > 0.35 and len(ev.recall) == 6   # chance is 1/6
    path = a.save(tmp_path / "obj.pt")
    c = load_cnn(path)
    np.testing.assert_allclose(c.predict_proba(xt), a.predict_proba(xt), atol=1e-6)
    assert c.classes == SIX
    png = plot_confusion(ev, tmp_path / "cm.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_grasp_network_trains_on_rendered_hands():
    x, y = render_hand_patches("robot6", 20, size=32, seed=0)
    m = train_cnn("grasp6", x, y, classes=grasp_classes("robot6"), epochs=1, batch_size=32)
    p = m.predict_proba(x[:5])
    assert p.shape == (5, 6) and np.allclose(p.sum(axis=1), 1, atol=1e-5)


def test_bad_inputs():
    with pytest.raises(PerceptionError, match="shape"):
        train_cnn("grasp6", np.zeros((4, 64, 64), np.uint8), ["a"] * 4)
    with pytest.raises(PerceptionError, match="labels not among"):
        train_cnn("grasp6", np.zeros((2, 32, 32), np.uint8), ["a", "b"], classes=("a",))
    with pytest.raises(PerceptionError):
        build_network("vgg", 3)


def test_load_rejects_foreign_files(tmp_path):
    bad = tmp_path / "x.pt"
    bad.write_bytes(b"not torch")
    with pytest.raises(PerceptionError, match="not a saved"):
        load_cnn(bad)
    with pytest.raises(PerceptionError, match="no such file"):
        load_cnn(tmp_path / "missing.pt")


def test_evaluate_labels_counts():
    ev = evaluate_labels(["a", "a", "b", "b"], ["a", "b", "b", "b"], ("a", "b", "c"))
    assert ev.accuracy == 0.75 and ev.confusion == ((1, 1, 0), (0, 2, 0), (0, 0, 0))
    assert ev.precision == (1.0, 2 / 3, 0.0) and ev.recall == (0.5, 1.0, 0.0)


def test_folder_layout(tmp_path):
    import cv2
    for cls in ("pinch", "rest"):
        (tmp_path / cls).mkdir()
        for i in range(2):
            cv2.imwrite(str(tmp_path / cls / f"{i}.png"), np.full((40, 50), 100 + i, np.uint8))
    x, y, classes = load_image_folder(tmp_path, 32, grey=True)
    assert x.shape == (4, 32, 32) and classes == ("pinch", "rest") and y == ["pinch"] * 2 + ["rest"] * 2
    (tmp_path / "empty").mkdir()
    with pytest.raises(PerceptionError, match="has no images"):
        load_image_folder(tmp_path, 32, grey=True)
    with pytest.raises(PerceptionError, match="no folder"):
        load_image_folder(tmp_path, 32, grey=True, classes=("pinch", "hook"))


def test_hog_baseline():
    assert hog_blocks(np.zeros((32, 32))).shape == (9, 36)
    x, y = render_object_patches(12, seed=0, classes=SIX)
    model = train_hog_bow_svm(x, y, words=16)
    xt, yt = render_object_patches(6, seed=1, classes=SIX)
    assert np.mean(np.array(model.predict(xt)) == np.array(yt)) > 1 / 6
    with pytest.raises(PerceptionError):
        hog_blocks(np.zeros((8, 8)))
