"""Real video end to end (issue 23, items 5–6): streaming, working resolution, progress, bounded
memory, abstention. The real clips live in ../shared/realdata (never committed): tests that need
them skip when it is absent."""
import io
from itertools import islice
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception_plugins.consequences import stream_consequences
from perception_plugins.consequences.pipeline import Progress, working_scale
from perception_plugins.pipelines.confidence import (
    NamingCalibration,
    ObjectViews,
    describe,
    object_names,
)
from perception_plugins.video import open_video

REAL = Path(__file__).resolve().parents[3] / "shared" / "realdata" / "videos"
CUPS = REAL / "sam2_02_cups_shuffle.mp4"
needs_cups = pytest.mark.skipif(not CUPS.exists(), reason=f"{CUPS} absent (real clips are not in the repository)")


def test_working_scale():
    assert working_scale((960, 540), 320 * 240) == pytest.approx(np.sqrt(76800 / (960 * 540)))
    assert working_scale((320, 240), 320 * 240) == 1.0
    assert working_scale((1920, 1080), None) == 1.0 and working_scale((1920, 1080), 0) == 1.0


def test_progress_only_on_a_terminal_unless_forced():
    quiet, loud = io.StringIO(), io.StringIO()
    Progress(10, "x", stream=quiet).update(5)
    bar = Progress(10, "x", force=True, stream=loud, every=0.0)
    bar.update(5, 1)
    bar.done(1)
    assert quiet.getvalue() == ""
    assert "frame 5/10" in loud.getvalue() and "per CPU second" in loud.getvalue()


def test_describe_colour_and_shape():
    img = np.full((100, 100, 3), 200, np.uint8)
    disc = np.zeros((100, 100), bool)
    cv2.circle(img, (50, 50), 20, (30, 30, 220), -1)
    cv2.circle(disc.view(np.uint8), (50, 50), 20, 1, -1)
    assert describe(img, disc) == "red_round"
    bar = np.zeros((100, 100), bool)
    bar[45:55, 10:90] = True
    img[bar] = (200, 60, 20)
    assert describe(img, bar) == "blue_long"


class _KNN:
    classes = ("Cup", "Knife")

    def __init__(self, dist):
        self.dist = dist

    def recognise(self, hists):
        return [("Knife", self.dist)] * len(hists)


class _Models:
    def __init__(self, dist):
        self.objects = _KNN(dist)


def test_a_far_colour_match_is_not_named():
    views = ObjectViews()
    mask = np.zeros((40, 40), bool)
    mask[10:30, 10:30] = True
    h = np.zeros(256)
    h[0] = 1.0
    views.hists["o3"] = [h] * 4
    views.masks["o3"] = (400.0, mask)
    cal = NamingCalibration(a=6.0, b=-20.0)          # P = ½ at distance 0.3
    name, p = object_names(views, _Models(0.6), cal)["o3"]
    assert name.startswith("unknown_o3_") and p < 0.5          # an abstention keeps a low confidence
    name, p = object_names(views, _Models(0.1), cal)["o3"]
    assert name == "Knife" and p > 0.5


@needs_cups
def test_real_clip_streams_at_working_resolution():
    v = open_video(CUPS)
    frames = [f.image for f in islice(v, 60)]
    seen = []
    stats = {}
    out = stream_consequences(frames, on_frame=lambda tf, img: seen.append(img.shape), stats=stats)
    first = next(out, None)
    if first is not None:        # a consequence came out before the clip was read to its end
        assert len(seen) < 60
    rest = list(out)
    assert stats["frames"] == 60 and stats["scale"] < 1.0 and seen[0][:2] == (stats["work_size"][1],
                                                                              stats["work_size"][0])
    for c in ([first] if first else []) + rest:
        assert 0 <= c.start <= c.end < 60


@needs_cups
@pytest.mark.slow
def test_lab_names_no_knife_in_the_cups_clip():
    from perception_plugins.pipelines.lab import LabPipeline
    frames = [f.image for f in islice(open_video(CUPS), 120)]
    triplets = list(LabPipeline().observe(frames))
    sure = [t for t in triplets if t.confidence >= 0.5]
    assert not [t for t in sure if "Knife" in (t.subject, t.patient)], sure


def test_naming_calibration_was_fitted_on_seeds_the_benchmark_holds_out():
    """Honest calibration (issue 23 item 6): the stored fit names its seeds, and none of them is a
    seed the benchmark's ECE is measured on (renderer 3000.., synth2 test split 5000..)."""
    from perception_plugins.pipelines.confidence import naming_calibration
    from perception_plugins.synth2 import split_seeds
    prov = naming_calibration().provenance
    synth, synth2 = set(prov["synth_seeds"]), set(prov["synth2_dev_seeds"])
    assert synth and synth2 and prov["examples"] > prov["right"] > 0
    assert not synth & set(range(3000, 3100)) and not synth & set(range(1000, 1003))   # test seeds, training seeds
    assert not synth2 & set(split_seeds("test", 100))
