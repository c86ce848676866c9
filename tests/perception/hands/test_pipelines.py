import pytest

from reasoner.errors import PerceptionError
from reasoner.observations import Triplet, VisualSentence
from reasoner.plugins import get_perception
from perception_plugins.grasp.cnn import train_cnn
from perception_plugins.grasp.patches import grasp_classes, object_classes, render_object_patches
from perception_plugins.hands.trajectory import fit_action_classifier, generated_action_set
from perception_plugins.objects.colour_knn import fit_colour_knn
from perception_plugins.pipelines.lab import LabPipeline
from perception_plugins.pipelines.training import (LAB_ACTIONS, LabModels, covered_examples, lab_colour_knn,
                                                   scene_training_data)
from perception_plugins.pipelines.web import WebPipeline, sentence_of_frames
from perception_plugins.synth import render_kitchen_episode


@pytest.fixture(scope="module")
def models():
    """Small models: grasp CNN on one training scene, colour kNN (with hand-covered parts), action SVM."""
    patches, labels, hists, names = scene_training_data([1000], kinds=("kitchen",), frames=60)
    chists, cnames = covered_examples([1000], kinds=("kitchen",), frames=60)
    grasp = train_cnn("grasp6", patches, labels, classes=grasp_classes("robot6"), epochs=10, batch_size=32,
                      lr=0.03, balance=True)
    x, y = generated_action_set(LAB_ACTIONS, 15, seed=0, plane="xz", frames=(20, 91))
    return LabModels(grasp, lab_colour_knn(hists, names, chists, cnames), fit_action_classifier(x, y))


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    path = tmp_path_factory.mktemp("lab") / "kitchen.avi"
    truth = render_kitchen_episode(path, seed=0, frames=72)
    return path, truth


def test_plugins_are_registered():
    assert isinstance(get_perception("lab"), LabPipeline) or get_perception("lab").name == "lab"
    assert get_perception("web").name == "web"


@pytest.mark.slow
def test_lab_pipeline_yields_an_ordered_triplet_stream(models, video):
    path, truth = video
    out = list(LabPipeline().observe(str(path), models=models, consequences="off"))
    assert out and all(isinstance(t, Triplet) for t in out)
    starts = [t.start for t in out]
    assert starts == sorted(starts)
    grasps = [t for t in out if t.action == "Grasp"]
    assert grasps and all(t.patient in ("Knife", "Cucumber") and t.subject_is_hand for t in grasps)
    for i, t in enumerate(out):   # every tool action is followed by its destructive partner
        if not t.subject_is_hand and not t.action.startswith("Finished"):
            assert any(u.action == f"Finished{t.action}" and u.start == t.end for u in out[i:])


def test_lab_options_are_checked(video):
    # options are checked, and the video opened, before any model is trained or loaded
    with pytest.raises(PerceptionError, match="unknown options"):
        list(LabPipeline().observe(str(video[0]), colour="red"))
    with pytest.raises(PerceptionError, match="integer"):
        list(LabPipeline().observe(str(video[0]), window="wide"))
    with pytest.raises(PerceptionError, match="auto, on or off"):
        list(LabPipeline().observe(str(video[0]), consequences="maybe"))
    with pytest.raises(PerceptionError):
        list(LabPipeline().observe("/nonexistent/video.avi"))


@pytest.mark.slow
def test_web_pipeline_one_visual_sentence(models, video):
    from perception_plugins.video import open_video
    x, y = render_object_patches(4, seed=0)
    objects = train_cnn("object48", x, y, classes=object_classes(), epochs=1, batch_size=32)
    frames = [f.image for f in open_video(str(video[0]))][::3]
    vs = sentence_of_frames(frames, models.grasp, objects)
    assert isinstance(vs, VisualSentence)
    assert len(vs.left_grasp.p) == 6 and len(vs.left_object.p) == 48 and len(vs.action.p) == 10
    assert vs.id in ("language-prior", "uniform-action-prior")
    assert abs(sum(vs.right_object.p.values()) - 1) < 1e-9
    with pytest.raises(PerceptionError, match="unknown options"):
        list(WebPipeline().observe(str(video[0]), bogus=1))


def test_evaluate_lab_checks_its_arguments(tmp_path):
    from perception_plugins.pipelines.evaluate import evaluate
    with pytest.raises(PerceptionError, match="pairs"):
        evaluate(["video.avi"])
    bad = tmp_path / "truth.json"
    bad.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(PerceptionError, match="JSON object"):
        evaluate(["video.avi", str(bad)])


def test_object_map_restricted_to_named_classes(video):
    from perception_plugins.objects.colour_knn import BACKGROUND, object_map
    from perception_plugins.synth import render_scene
    from tests.perception.hands.test_video_objects import _examples
    r = render_scene("divide", seed=3, frames=20)
    knn = fit_colour_knn(*_examples(r))
    frame = r.frames[2]
    om = object_map(frame, knn, only={"Cucumber"})
    knife = knn.classes.index("Knife")
    assert not (om == knife).any() and (om != BACKGROUND).any()


@pytest.mark.slow
def test_lab_pipeline_streams_triplets_while_reading(models, video):
    """The first triplet comes out before the last frame is read (a frame window, not the video)."""
    from perception_plugins.video import open_video
    frames = [f.image for f in open_video(str(video[0]))]
    read = []

    def source():
        for image in frames:
            read.append(1)
            yield image
    stream = LabPipeline().observe(source(), models=models, consequences="off")
    first = next(stream)
    assert isinstance(first, Triplet) and len(read) < len(frames)
    rest = list(stream)
    assert [t.start for t in [first] + rest] == sorted(t.start for t in [first] + rest)
