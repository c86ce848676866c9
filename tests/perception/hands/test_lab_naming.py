"""The lab's names on the synthetic kitchen episodes.

- An ASSEMBLE of a tool with its patient under an abstained name is the tool action's contact.
- A grasp is named from the whole object region the hand touches over its first frames
  (grasp_name), against colour examples that include objects' hand-covered parts
  (training.covered_examples / lab_colour_knn). Regression (issue 23, 60/60 until e455406): a
  hand-covered knife's object map was a few Knife pixels (the handle's edge beside the palm) and
  a pale blade labelled Book; named from the Knife pixels alone (P 0.02-0.12) the lab abstained
  on 6 of 10 episodes; the whole region alone (f13b34f, reverted) still sat at kNN distance
  0.38-0.45 from the knife's examples (which include its black handle, covered in a grasp) and
  abstained on the 72-frame episode of test_pipelines."""
from types import SimpleNamespace

import numpy as np

from perception_plugins.objects.colour_knn import BACKGROUND, fit_colour_knn
from perception_plugins.pipelines.confidence import GraspCalibration, NamingCalibration, grasp_name
from perception_plugins.pipelines.training import lab_colour_knn
from perception_plugins.tracking.colour import bin_image, mask_histogram, n_bins


def test_a_tool_touching_its_patient_is_the_tool_action_not_an_assemble():
    """Regression (kitchen episodes, consequences on: 22 extra Assemble/FinishedAssemble
    triplets): the tracker's knife blade, its name abstained, touching the cucumber it cuts, and
    the knife's handle tracked apart, were ASSEMBLEs because only {tool, patient} by name matched."""
    from perception_plugins.pipelines.lab import tool_contact
    assert tool_contact({"Knife", "Cucumber"}, "Knife", "Cucumber")
    assert tool_contact({"Cucumber", "unknown_o3_white_long"}, "Knife", "Cucumber")
    assert tool_contact({"unknown_o1_black_long", "Knife"}, "Knife", "Cucumber")
    assert not tool_contact({"Cup", "Cucumber"}, "Knife", "Cucumber")              # a named third object
    assert not tool_contact({"unknown_o1_red_round", "unknown_o2_grey_square"}, "Knife", "Cucumber")
    assert not tool_contact({"Cucumber"}, "Knife", "Cucumber")


CLASSES = ("Book", "Knife")
CAL = NamingCalibration(a=6.0, b=-20.0)            # P = 1/2 at distance 0.3, no share term
# the grasps' own calibration (distance, share, holding, agreement): the same P = 1/2 at distance 0.3
# when the grasp CNN is sure the hand holds, under 1/2 at any distance when it says 0.4
GCAL = GraspCalibration(-14.0, (-20.0, 0.0, 20.0, 0.0))


def _knife(offset=0):
    """A knife on a grey table: a black handle (rows 20-30) and a white blade (rows 30-80)."""
    img = np.full((100, 60, 3), 120, np.uint8)
    img[20 + offset:30 + offset, 25:35] = (20, 20, 20)
    img[30 + offset:80 + offset, 27:33] = (235, 235, 235)
    knife = np.zeros(img.shape[:2], bool)
    knife[20 + offset:30 + offset, 25:35] = True
    knife[30 + offset:80 + offset, 27:33] = True
    return img, knife


def _models():
    img, knife = _knife()
    nb = n_bins(False)
    blade_only = np.zeros_like(knife)
    blade_only[30:80, 27:33] = True
    book = np.full((100, 60, 3), 120, np.uint8)
    book[10:90, 5:55] = (40, 40, 200)
    book_mask = np.zeros(knife.shape, bool)
    book_mask[10:90, 5:55] = True
    hists = [mask_histogram(bin_image(img), knife, nb), mask_histogram(bin_image(book), book_mask, nb)]
    return SimpleNamespace(objects=fit_colour_knn(hists, ["Knife", "Book"], k=1))


def _view(offset=0, frame=21):
    """The map the lab saw: the hand covers the handle but for 4 px of its edge (Knife), the
    blade is claimed by Book."""
    img, knife = _knife(offset)
    omap = np.full(knife.shape, BACKGROUND, np.int32)
    omap[30 + offset:80 + offset, 27:33] = CLASSES.index("Book")
    omap[28 + offset:30 + offset, 29:31] = CLASSES.index("Knife")
    omap[20 + offset:28 + offset, 25:35] = BACKGROUND           # under the hand (skin)
    return img, omap, SimpleNamespace(frame=frame, centre=(30.0, 22.0 + offset))


def test_a_grasped_object_split_by_the_map_is_named_from_all_its_pixels():
    models = _models()
    assert tuple(models.objects.classes) == CLASSES
    views = [_view(k, 21 + k) for k in range(3)]
    name, p, _ = grasp_name(views, "Knife", models, calibration=GCAL)
    assert name == "Knife" and p > 0.5
    # the Knife-class pixels alone are far from the knife's example: the old reading abstained
    img, omap, _ = views[0]
    (_, d), = models.objects.recognise(mask_histogram(bin_image(img), omap == CLASSES.index("Knife"), n_bins(False))[None])
    assert float(CAL(d)) < 0.5


def test_holding_and_a_majority_of_another_name_lower_the_belief():
    models = _models()
    views = [_view(k, 21 + k) for k in range(3)]
    name, p, _ = grasp_name(views, "Knife", models, holding=0.4, calibration=GCAL)
    assert name == "unknown_g21_white_long" and p < 0.5       # the description of the first view
    name, p, _ = grasp_name(views, "Book", models, calibration=GCAL)   # the pixels say Knife
    assert name.startswith("unknown_g21_") and p == 0.0


def test_no_component_of_the_class_is_unseen():
    models = _models()
    img, omap, obs = _view()
    omap[omap == CLASSES.index("Knife")] = BACKGROUND
    assert grasp_name([(img, omap, obs)], "Knife", models, calibration=GCAL)[:2] == ("unknown_g21_unseen", 0.0)
    assert grasp_name([], "Knife", models, calibration=GCAL, frame=7)[:2] == ("unknown_g7_unseen", 0.0)


def test_hand_covered_parts_are_neighbours_not_class_models():
    """A blade-only view (the handle under the hand) is far from the whole knife's example and
    at distance 0 from a covered example; the class models (the object maps) stay the whole
    objects' means."""
    img, knife = _knife()
    nb = n_bins(False)
    blade = np.zeros_like(knife)
    blade[30:80, 27:33] = True
    whole = _models().objects
    hists = [mask_histogram(bin_image(img), knife, nb)]
    covered = lab_colour_knn(hists, ["Knife"], [mask_histogram(bin_image(img), blade, nb)], ["Knife"])
    q = mask_histogram(bin_image(img), blade, nb)[None]
    (_, d_whole), = whole.recognise(q)
    (name, d_cov), = covered.recognise(q)
    assert name == "Knife" and d_cov < 1e-6 < d_whole
    assert np.allclose(covered.models[0].hist, fit_colour_knn(hists, ["Knife"]).models[0].hist)
    assert lab_colour_knn(hists, ["Knife"]).knn.n_samples_fit_ == 1


def _tracked(oid, mask, image):
    from perception_plugins.tracking.tracker import TrackedObject
    h = mask_histogram(bin_image(image), mask, n_bins(False))
    ys, xs = np.nonzero(mask)
    return TrackedObject(id=oid, mask=mask, centroid=(float(xs.mean()), float(ys.mean())), area=float(mask.sum()),
                         bbox=(int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1), hist=h,
                         parents=(), born=0, rho=1.0, occluded=0.0, segment_hist=h)


def _tracked_views(frames=range(20, 26)):
    """The tracker's views of a knife (o4) and a book (o7) in the frames of a grasp."""
    from perception_plugins.pipelines.confidence import ObjectViews
    from perception_plugins.tracking.tracker import TrackFrame
    img, knife = _knife()
    book = np.zeros_like(knife)
    book[85:98, 5:55] = True
    img[book] = (40, 40, 200)
    views = ObjectViews()
    for t in frames:
        views(TrackFrame(index=t, objects=(_tracked("o4", knife, img), _tracked("o7", book, img)), events=()))
    return views, img, knife


def test_an_unnamed_grasped_object_has_the_name_its_track_has():
    """Regression (issue 23): a grasp the lab abstained on was named by the grasp's frame
    (``unknown_g21_...``), the consequences of the same object by its track
    (``unknown_o4_...``): one object, two names. The grasp now takes the tracked object under
    its region and the track's description, fixed when first given."""
    from perception_plugins.pipelines.confidence import grasp_regions, object_names
    views, _, _ = _tracked_views()
    models = _models()
    grasp = [_view(0, 21), _view(0, 22)]
    regions = grasp_regions(grasp, "Knife", models.objects.classes)
    assert [f for _, _, f in regions] == [21, 22]
    track = views.track_of([(f, r) for _, r, f in regions])
    assert track is not None and track[0] == "o4"
    name, p, _ = grasp_name(grasp, "Knife", models, holding=0.4, calibration=GCAL, track=track)
    assert p < 0.5 and name == f"unknown_o4_{track[1]}"
    far = NamingCalibration(a=-50.0, b=0.0)                # the consequences abstain on o4 too
    assert object_names(views, models, far, ids={"o4"})["o4"][0] == name
    # the description stays what it was first given, whatever the views add later
    first = views.description("o4")
    views.hists["o4"].append(views.hists["o7"][0])
    assert views.description("o4") == first and object_names(views, models, far, ids={"o4"})["o4"][0] == name
    # a grasp the lab names keeps its name; with no tracker the grasp's frame is the id
    assert grasp_name(grasp, "Knife", models, calibration=GCAL, track=track)[0] == "Knife"
    assert grasp_name(grasp, "Knife", models, holding=0.4, calibration=GCAL)[0].startswith("unknown_g21_")


def test_a_region_no_track_covers_has_no_track():
    views, _, knife = _tracked_views()
    empty = np.zeros_like(knife)
    empty[2:10, 2:10] = True                               # table only
    assert views.track_of([(21, empty)]) is None
    assert views.track_of([(99, knife)]) is None           # a frame the views never saw
    assert views.track_of([(21, knife[::2])]) is None      # another size: not this tracker's frame
    part = np.zeros_like(knife)
    part[30:80, 27:33] = True                              # the blade: o4 covers all of it
    assert views.track_of([(21, part)])[0] == "o4"


def test_object_views_keep_a_bounded_window_of_track_maps():
    views, _, _ = _tracked_views(range(300))
    assert len(views.maps) <= views.keep and min(views.maps) == 300 - views.keep
    lab, ids = views.maps[299]
    assert ids == ("o4", "o7") and lab.size * views.stride ** 2 >= 100 * 60 // 4


def test_colour_examples_of_more_seeds_are_the_training_functions_examples():
    """The colour kNN's examples of the seeds beyond the grasp CNN's (``colour_examples``, each
    scene rendered once) are what ``scene_training_data`` and ``covered_examples`` give for those
    seeds: the same frames, JPEG round trips and hand-covered parts."""
    from perception_plugins.pipelines.training import (
        colour_examples,
        covered_examples,
        scene_training_data,
    )
    _, _, hists, names = scene_training_data([1003], kinds=("kitchen",), frames=24)
    chists, cnames = covered_examples([1003], kinds=("kitchen",), frames=24)
    eh, en, ech, ecn = colour_examples([1003], kinds=("kitchen",), frames=24)
    assert en == names and np.array_equal(eh, hists) and len(en) >= 4
    assert ecn == cnames and np.array_equal(ech, chists) and "Knife" in ecn
