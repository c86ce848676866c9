"""The lab's consequence worker (issue 23, speed): the child runs the stream alone and sends what
the views keep of each tracked object (``worker.sightings``); the views and the naming stay in
the lab's process. The views fed those sightings hold what views fed the tracker's frames hold;
the lab leaves the tracker's hand regions to the tracker; the grasp CNN kept for inference
answers what a freshly built one answers."""
import pickle

import numpy as np
import pytest

from perception_plugins.consequences.pipeline import ConsequenceStream
from perception_plugins.pipelines.confidence import ObjectViews
from perception_plugins.pipelines.worker import (
    sightings,
    unpack_sightings,
)
from perception_plugins.synth import render_scene
from perception_plugins.video import Frame


@pytest.fixture(scope="module")
def scene():
    r = render_scene("assemble", seed=1, frames=30)
    return list(r.frames), tuple(r.frames[0].shape[1::-1])


def _views_state(v: ObjectViews):
    return (sorted(v.first.items()), sorted(v.last.items()), v.stride,
            {k: [h.tobytes() for h in hs] for k, hs in v.hists.items()},
            {k: (a, m.tobytes(), m.shape, m.dtype) for k, (a, m) in v.masks.items()},
            {t: (lab.tobytes(), lab.shape, ids) for t, (lab, ids) in v.maps.items()})


def test_views_fed_sightings_hold_what_views_fed_track_frames_hold(scene):
    frames, work = scene
    direct, remote = ObjectViews(), ObjectViews()

    def both(tf, image=None):
        direct(tf, image)
        remote(unpack_sightings(pickle.loads(pickle.dumps(sightings(tf)))))
    stream = ConsequenceStream(work, on_frame=both)
    for t, image in enumerate(frames):
        stream.step(Frame(t, image))
    assert direct.hists and direct.maps                    # objects were tracked (a real comparison)
    assert _views_state(direct) == _views_state(remote)
    for oid in direct.hists:
        assert direct.description(oid) == remote.description(oid)
    queries = [(t, stream.tracker.objects[o].mask) for o in list(stream.tracker.objects)[:1] for t in (27, 28, 29)]
    assert direct.track_of(queries) == remote.track_of(queries)


def test_the_lab_leaves_the_hand_regions_to_the_tracker(scene, monkeypatch):
    """Regression: the lab gave the tracker its plain skin mask as the hand regions (to spare it
    computing the mask again); since the tracker keeps a skin-coloured table out of its hand
    regions (``tracking.skin.skin_hands``) that is no longer the same mask, so the lab's
    consequence stream, in process or in the worker's child, lets the tracker find them."""
    from perception_plugins.consequences import pipeline
    from perception_plugins.pipelines.labstream import LabStream

    from .test_lab_stream import _models
    frames, work = scene
    given = []
    real = pipeline.make_context

    def spy(frame, cfg, previous=None, hands=None):
        given.append(hands)
        return real(frame, cfg, previous, hands)
    monkeypatch.setattr(pipeline, "make_context", spy)
    lab = LabStream(_models(), consequences=ConsequenceStream(work))
    for image in frames[:3]:
        lab.step(image)
    assert len(given) == 3 and all(h is None for h in given)


def test_the_kept_grasp_network_answers_as_a_fresh_one():
    import torch

    from perception_plugins.grasp.cnn import TrainedCNN, build_network
    rng = np.random.default_rng(0)
    torch.manual_seed(0)
    state = build_network("grasp6", 2).state_dict()
    cnn = TrainedCNN("grasp6", ("Rest", "Power"), rng.random((1, 32, 32)).astype(np.float32), 0.3, state)
    patches = rng.integers(0, 255, (16, 32, 32), dtype=np.uint8)
    first, again = cnn.predict_proba(patches), cnn.predict_proba(patches)
    net = build_network(cnn.arch, len(cnn.classes))
    net.load_state_dict(cnn.state)
    net.eval()
    x = (patches.astype(np.float32)[:, None] / 255.0 - cnn.mean[None]) / cnn.scale
    with torch.no_grad():
        fresh = torch.softmax(net(torch.from_numpy(x)), dim=1).numpy()
    assert np.array_equal(first, fresh) and np.array_equal(again, first)
    assert "_net" in cnn.__dict__                                       # kept after the first call
    assert "_net" not in pickle.loads(pickle.dumps(cnn)).__dict__      # and not pickled
