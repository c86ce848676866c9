"""One name per object when the tracker loses an object and finds it again under a new id, and a
tool action's end where its contact ends (issue 23, the kitchen episodes).

Regressions: kitchen seed 1 with consequences on gave ``unknown_o1_red_long Assemble
unknown_o7_white_long`` (0.01) and its FinishedAssemble: o7 was the knife's blade tracked again
after the cut hid it (the old track o3, named Knife by the grasp, lost at frame 59, o7 first seen
at 82, 31 px away), so the ASSEMBLE of the knife's handle with it was not seen as the cut's
contact. Kitchen seed 7: the knife put down beside the cut cucumber touched it for one frame
(92) eight frames after the contact ended (84), and the cut's run went on to 92 (FinishedCut at
92, truth 74)."""
from types import SimpleNamespace

import numpy as np
import pytest

from perception_plugins.grasp.patches import grasp_classes
from perception_plugins.objects.colour_knn import fit_colour_knn
from perception_plugins.pipelines.confidence import ObjectViews
from perception_plugins.pipelines.labstream import LabStream
from perception_plugins.pipelines.training import LabModels
from perception_plugins.tracking.colour import bin_image, mask_histogram, n_bins
from perception_plugins.tracking.tracker import TrackedObject, TrackFrame

SIZE = (120, 160)
COLOURS = {"Knife": (200, 200, 205), "Cup": (30, 30, 220)}


def _image():
    img = np.full(SIZE + (3,), (110, 100, 120), np.uint8)
    img[60:, :] = (90, 140, 90)
    return img


def _models():
    img = _image()
    hists, names = [], []
    for name, colour in COLOURS.items():
        for dy in (0, 10):
            m = np.zeros(SIZE, bool)
            m[10 + dy:50 + dy, 20:26] = True
            im = img.copy()
            im[m] = colour
            hists.append(mask_histogram(bin_image(im), m, n_bins(False)))
            names.append(name)
    return LabModels(None, fit_colour_knn(hists, names), None)


def _object(oid, colour, x, y, img):
    m = np.zeros(SIZE, bool)
    m[y:y + 40, x:x + 6] = True
    img[m] = colour
    h = mask_histogram(bin_image(img), m, n_bins(False))
    ys, xs = np.nonzero(m)
    return TrackedObject(id=oid, mask=m, centroid=(float(xs.mean()), float(ys.mean())), area=float(m.sum()),
                         bbox=(int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1), hist=h,
                         parents=(), born=0, rho=1.0, occluded=0.0, segment_hist=h)


def _views(script):
    """ObjectViews fed frames 0..119 where ``script`` says who is seen: (id, class, first, last, x, y)."""
    views = ObjectViews()
    for t in range(120):
        img = _image()
        objs = tuple(_object(oid, COLOURS[cls], x, y, img) for oid, cls, a, b, x, y in script if a <= t <= b)
        views(TrackFrame(index=t, objects=objs, events=()))
    return views


def test_a_track_first_seen_where_one_of_its_class_was_lost_continues_it():
    models = _models()
    knife_then_again = [("o3", "Knife", 0, 59, 40, 10), ("o7", "Knife", 82, 119, 60, 14)]
    assert _views(knife_then_again).lineage(models) == {"o7": "o3"}
    # and its continuation too, back to the first track
    assert _views(knife_then_again + [("o9", "Knife", 120, 119, 0, 0)]).lineage(models) == {"o7": "o3"}
    chain = [("o3", "Knife", 0, 40, 40, 10), ("o5", "Knife", 50, 70, 44, 10), ("o7", "Knife", 80, 119, 48, 10)]
    assert _views(chain).lineage(models) == {"o5": "o3", "o7": "o3"}
    # not: another colour class there; lost too long before; far from where it was lost;
    # seen beside it (both at once)
    assert _views([("o3", "Knife", 0, 59, 40, 10), ("o7", "Cup", 82, 119, 60, 14)]).lineage(models) == {}
    assert _views([("o3", "Knife", 0, 40, 40, 10), ("o7", "Knife", 82, 119, 40, 10)]).lineage(models) == {}
    assert _views([("o3", "Knife", 0, 59, 10, 10), ("o7", "Knife", 82, 119, 140, 70)]).lineage(models) == {}
    assert _views([("o3", "Knife", 0, 90, 40, 10), ("o7", "Knife", 82, 119, 60, 14)]).lineage(models) == {}
    # two new tracks where one was lost: the first seen continues it, the other is new
    two = [("o3", "Knife", 0, 59, 40, 10), ("o7", "Knife", 70, 119, 60, 14), ("o8", "Knife", 75, 119, 30, 14)]
    assert _views(two).lineage(models) == {"o7": "o3"}


def _stub_models():
    """What a LabStream that is fed no frame reads of its models: the grasp classes and the
    colour kNN (the grasp CNN and the action model are never called here)."""
    return LabModels(SimpleNamespace(classes=grasp_classes("robot6")), _models().objects, None)


def test_a_continued_track_has_the_name_of_the_track_it_continues():
    from perception_plugins.consequences.calibrate import consequence_calibration
    from reasoner.observations import Consequence, ConsequenceKind
    c = Consequence(kind=ConsequenceKind.ASSEMBLE, objects=("o1", "o7"), start=17, end=102, score=1.0)
    names = {"o1": ("unknown_o1_red_long", 0.02), "o3": ("unknown_o3_white_long", 0.33),
             "o7": ("unknown_o7_white_long", 0.45)}
    got = []
    for grasped, lineage, own in (({"o3": ("Knife", 0.62)}, {"o7": "o3"}, None),   # the grasp named o3
                                  ({}, {"o7": "o3"}, None),                         # nobody named o3
                                  ({"o3": ("Knife", 0.62)}, {}, None),              # no lineage
                                  ({"o3": ("Knife", 0.62)}, {"o7": "o3"}, ("Plate", 0.9))):   # o7 named itself
        lab = LabStream(_stub_models())
        lab.consequence_cal = consequence_calibration()
        lab.track_names.update(grasped)
        lab._consequences([c], {**names, **({"o7": own} if own else {})}, [None], [False], [None], lineage)
        got.append(lab._named[0].objects)
    assert got == [("unknown_o1_red_long", "Knife"), ("unknown_o1_red_long", "unknown_o3_white_long"),
                   ("unknown_o1_red_long", "unknown_o7_white_long"), ("unknown_o1_red_long", "Plate")]


@pytest.mark.parametrize(("frames", "span"), [
    (list(range(32, 85)) + [92], (32, 84)),                 # a one-frame touch after the gap: not the run's end
    ([30, 31] + list(range(40, 60)), (40, 59)),             # nor its start
    (list(range(40, 50)) + [51, 52, 54, 55, 56], (40, 56)),  # a frame missed now and then: one stretch
    (list(range(40, 50)) + list(range(55, 60)), (40, 59)),   # a stretch that lasts after the gap goes on
    ([40, 41, 44, 45, 48, 49], None),                       # touches that never last: no action
])
def test_a_tool_action_spans_the_contact_that_lasted(frames, span):
    lab = LabStream(_stub_models())
    got = []
    lab._tool_action = lambda a, b, rs, re_: got.append((rs, re_))
    a, b = object(), object()
    for t in frames:
        lab._touch(a, b, t)
    lab._close(a, b, lab._runs[(a, b)])
    assert got == ([span] if span else []) and lab._runs == {}
