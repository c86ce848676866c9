import numpy as np
import pytest

from reasoner.errors import PerceptionError
from reasoner.observations import Hand
from perception_plugins.hands.video_hands import hand_patch, locate_hands, track_hands
from perception_plugins.objects.colour_knn import BACKGROUND, fit_colour_knn, nearest_object, object_map
from perception_plugins.objects.regions import region_patch, salient_regions
from perception_plugins.synth import render_scene
from perception_plugins.tracking.colour import bin_image, mask_histogram, n_bins


@pytest.fixture(scope="module")
def kitchen():
    return render_scene("kitchen", seed=4, frames=60)


def _centre(box):
    return ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)


def test_locate_both_hands_by_skin(kitchen):
    t = 30
    found = locate_hands(kitchen.frames[t], index=t)
    assert set(found) == {Hand.LEFT, Hand.RIGHT}
    for hand, obs in found.items():
        cx, cy = _centre(kitchen.truth.hands[hand.value].boxes[t])
        assert np.hypot(obs.centre[0] - cx, obs.centre[1] - cy) < 25
        assert obs.source == "skin" and obs.radius > 2


def test_track_and_patch(kitchen):
    tracks = track_hands(kitchen.frames)
    for hand in Hand:
        seen = [o for o in tracks[hand] if o is not None]
        truth = [b for b in kitchen.truth.hands[hand.value].boxes if b is not None]
        assert len(seen) >= 0.8 * len(truth)
    obs = next(o for o in tracks[Hand.RIGHT] if o is not None)
    patch = hand_patch(kitchen.frames[obs.frame], obs, 32, skin_only=True)
    assert patch.shape == (32, 32) and patch.dtype == np.uint8 and (patch == 128).any()
    with pytest.raises(PerceptionError):
        locate_hands(np.zeros((10, 10)))
    with pytest.raises(PerceptionError, match="no frames"):
        track_hands([])


def _examples(rendered, every=6):
    hists, names = [], []
    for name, masks in sorted(rendered.masks.items()):
        if name.endswith("Hand"):
            continue
        for t in range(0, len(masks), every):
            if masks[t].sum() >= 30:
                hists.append(mask_histogram(bin_image(rendered.frames[t]), masks[t], n_bins(False)))
                names.append(name)
    return np.stack(hists), names


def test_colour_knn_recognises_and_maps_objects(kitchen):
    train = render_scene("kitchen", seed=11, frames=30)
    knn = fit_colour_knn(*_examples(train))
    assert knn.classes == ("Cucumber", "Knife")
    for name in ("Cucumber", "Knife"):
        mask = kitchen.masks[name][5]
        assert knn.recognise_mask(kitchen.frames[5], mask)[0] == name
    omap = object_map(kitchen.frames[5], knn)
    for c, name in enumerate(knn.classes):
        truth = kitchen.masks[name][5]
        assert (omap[truth] == c).mean() > 0.5            # most of the object is labelled as it
    assert (omap[~(kitchen.masks["Knife"][5] | kitchen.masks["Cucumber"][5])] == BACKGROUND).mean() > 0.98
    cx, cy = _centre(kitchen.truth.objects["Knife"][5])
    assert nearest_object((cx, cy), omap, knn.classes, reach=10)[0] == "Knife"
    assert nearest_object((-500, -500), omap, knn.classes, reach=10)[0] is None
    with pytest.raises(PerceptionError):
        knn.recognise(np.ones((1, 7)))


def test_salient_regions_find_the_objects(kitchen):
    regions = salient_regions(kitchen.frames[2])
    boxes = [kitchen.truth.objects[n][2] for n in ("Knife", "Cucumber")]
    for b in boxes:
        cx, cy = _centre(b)
        assert any(r.box[0] - 3 <= cx <= r.box[2] + 3 and r.box[1] - 3 <= cy <= r.box[3] + 3 for r in regions)
    assert region_patch(kitchen.frames[2], regions[0]).shape == (32, 32, 3)
