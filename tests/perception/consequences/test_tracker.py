"""Active segmentation and tracking: stable ids, split and merge lineage, lost objects."""
import cv2
import numpy as np
import pytest

from perception_plugins.synth import render_scene
from perception_plugins.tracking import MultiTracker, TrackerConfig, make_context, track_video
from perception_plugins.video import Frame
from reasoner.errors import PerceptionError


def _table(w=160, h=120):
    rng = np.random.default_rng(0)
    base = np.full((h, w, 3), (120, 125, 130), np.float32)
    return base + rng.normal(0, 3, (h, w, 3))


def _draw(scene, shapes):
    img = scene.copy()
    for kind, colour, args in shapes:
        if kind == "circle":
            cv2.circle(img, args[0], args[1], colour, -1)
        else:
            cv2.rectangle(img, args[0], args[1], colour, -1)
    return np.clip(img, 0, 255).astype(np.uint8)


def test_moving_disc_keeps_its_id_and_follows():
    bg = _table()
    frames = [_draw(bg, [("circle", (30, 150, 230), ((30 + 3 * t, 60), 12)),
                         ("rect", (200, 80, 40), ((110, 20), (140, 45)))]) for t in range(20)]
    out = list(track_video(frames))
    ids = {o.id for o in out[0].objects}
    assert len(ids) == 2
    assert {o.id for o in out[-1].objects} == ids            # stable ids, nothing new or lost
    disc = min(out[-1].objects, key=lambda o: abs(o.centroid[1] - 60))
    assert abs(disc.centroid[0] - 87) < 3 and abs(disc.centroid[1] - 60) < 3
    assert not any(tf.events for tf in out[1:])


def test_division_gives_two_children_of_one_parent():
    bg = _table()
    frames = []
    for t in range(16):
        gap = min(12, 2 * (t - 5))
        if t < 6:
            frames.append(_draw(bg, [("rect", (40, 160, 50), ((50, 50), (110, 70)))]))
        else:
            frames.append(_draw(bg, [("rect", (40, 160, 50), ((50, 50), (79, 70))),
                                     ("rect", (40, 160, 50), ((80 + gap, 50), (110 + gap, 70)))]))
    out = list(track_video(frames))
    assert len(out[0].objects) == 1
    splits = [e for tf in out for e in tf.events if e.kind == "split"]
    assert len(splits) == 1 and splits[0].objects == (out[0].objects[0].id,) and len(splits[0].result) == 2
    last = out[-1].objects
    assert {o.id for o in last} == set(splits[0].result)
    assert all(o.parents == splits[0].objects for o in last)


def test_merge_gives_one_segment_with_two_parents():
    bg = _table()
    frames = []
    for t in range(16):
        x = max(70, 110 - 5 * t)
        frames.append(_draw(bg, [("rect", (40, 160, 230), ((30, 50), (70, 75))),
                                 ("rect", (40, 160, 230), ((x, 50), (x + 30, 75)))]))
    out = list(track_video(frames))
    assert len(out[0].objects) == 2
    merges = [e for tf in out for e in tf.events if e.kind == "merge"]
    assert len(merges) == 1 and len(merges[0].objects) == 2
    (merged,) = out[-1].objects
    assert merged.parents == merges[0].objects and merged.id == merges[0].result[0]


def test_lost_object_is_an_event_and_others_go_on():
    bg = _table()
    frames = [_draw(bg, [("circle", (30, 150, 230), ((40, 60), 12))] +
                    ([("rect", (200, 80, 40), ((100, 40), (130, 70)))] if t < 8 else [])) for t in range(16)]
    out = list(track_video(frames))
    lost = [e for tf in out for e in tf.events if e.kind == "lost"]
    assert len(lost) == 1
    assert len(out[-1].objects) == 1 and abs(out[-1].objects[0].centroid[0] - 40) < 3


def test_model_update_survives_deformation_better_than_a_fixed_model():
    """The thesis's claim: the updated model follows the book as it opens; IoU against the masks."""
    r = render_scene("deform", 3, width=160, height=120, frames=40)
    ious = {}
    for rate in (0.25, 0.0):
        out = list(track_video(r.frames, TrackerConfig(update_rate=rate)))
        vals = []
        for t in range(20, 40):
            truth = r.masks["Book"][t]
            seg = np.zeros_like(truth)
            for o in out[t].objects:
                if (o.mask & truth).sum() > 0.3 * o.area:
                    seg |= o.mask
            vals.append((seg & truth).sum() / max((seg | truth).sum(), 1))
        ious[rate] = float(np.mean(vals))
    assert ious[0.25] > 0.6 and ious[0.25] >= ious[0.0]


def test_bad_input():
    cfg = TrackerConfig()
    ctx = make_context(Frame(0, np.zeros((40, 50, 3), np.uint8)), cfg)
    mt = MultiTracker((50, 40), cfg)
    with pytest.raises(PerceptionError, match="outside"):
        mt.add_at(ctx, 60, 10, 5)
    with pytest.raises(PerceptionError, match="object mask is"):
        mt.add(ctx, np.ones((10, 10), bool))
    other = make_context(Frame(1, np.zeros((30, 50, 3), np.uint8)), cfg)
    with pytest.raises(PerceptionError, match="tracker was started on 50×40"):
        mt.step(other)
    with pytest.raises(PerceptionError, match="hand mask"):
        make_context(Frame(0, np.zeros((40, 50, 3), np.uint8)), cfg, hands=np.zeros((4, 4), bool))
