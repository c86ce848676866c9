"""The second scene generator (synth2), its scoring, object permanence in the detector and the
streaming decider (issue 23, item 7)."""
import math

import numpy as np
import pytest

from perception_plugins.consequences import (
    DetectorConfig,
    decide,
    run_pipeline,
    stream_consequences,
)
from perception_plugins.consequences.detector import FrameMeasures, OnlineDecider
from perception_plugins.synth2 import (
    KINDS,
    GTEvent,
    h264_available,
    load_truth,
    make_scene,
    score_runs,
    score_scene,
    split_seeds,
    write_scene,
)
from perception_plugins.video import read_frames
from reasoner.errors import PerceptionError
from reasoner.observations import Consequence


def test_scenes_are_deterministic_and_splits_disjoint():
    a, b = make_scene("TRANSFER", 3, width=200, height=120, frames=60), make_scene("TRANSFER", 3, width=200,
                                                                                   height=120, frames=60)
    assert all(np.array_equal(x, y) for x, y in zip(a.frames, b.frames))
    c = make_scene("TRANSFER", 4, width=200, height=120, frames=60)
    assert not np.array_equal(a.frames[30], c.frames[30])
    assert not set(split_seeds("dev", 10)) & set(split_seeds("test", 10))
    assert a.frames[0].shape == (120, 200, 3) and a.frames[0].dtype == np.uint8
    assert [e.kind for e in a.events if not e.optional] == ["TRANSFER"]


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_has_its_required_event(kind):
    s = make_scene(kind, 0, width=200, height=120, frames=60)
    required = [e for e in s.events if not e.optional]
    assert [e.kind for e in required] == [kind]
    assert all(0 <= e.start <= e.end for e in s.events)


def test_bad_requests_are_errors():
    with pytest.raises(PerceptionError, match="unknown consequence kind"):
        make_scene("EXPLODE", 0)
    with pytest.raises(PerceptionError, match="at least"):
        make_scene("TRANSFER", 0, width=10, height=10)
    with pytest.raises(PerceptionError, match="split"):
        split_seeds("train", 3)


def test_mjpg_round_trip_keeps_the_truth(tmp_path):
    s = make_scene("CONSUME", 1, width=200, height=120, frames=60)
    path = write_scene(s, tmp_path / "c.avi")
    frames = read_frames(path)
    assert len(frames) == 60 and frames[0].size == (200, 120)
    assert load_truth(path) == s.events
    (tmp_path / "bad.avi.json").write_text('{"events": [{"kind": "CREATE"}]}')
    with pytest.raises(PerceptionError, match="malformed"):
        load_truth(tmp_path / "bad.avi")


@pytest.mark.skipif(not h264_available(), reason="PyAV with libx264 not installed (OpenCV here cannot write H.264)")
def test_h264_round_trip(tmp_path):
    s = make_scene("DEFORM", 2, width=200, height=120, frames=60)
    path = write_scene(s, tmp_path / "d.mp4", codec="h264")
    frames = read_frames(path)
    assert len(frames) == 60
    assert np.abs(frames[30].image.astype(int) - s.frames[30].astype(int)).mean() < 12   # lossy, but close


def test_scoring_ignores_optional_events_and_counts_false_alarms():
    events = (GTEvent("ASSEMBLE", ("A", "B"), 50, 60), GTEvent("TRANSFER", ("A",), 20, 50, optional=True))
    dets = [Consequence(kind="ASSEMBLE", objects=("o1", "o2"), start=55, end=58),
            Consequence(kind="ASSEMBLE", objects=("o1", "o2"), start=57, end=59),   # a second one: false
            Consequence(kind="TRANSFER", objects=("o1",), start=25, end=45),        # optional: ignored
            Consequence(kind="CREATE", objects=("o3",), start=5, end=7)]            # nothing there: false
    sc = score_scene(events, dets)
    assert sc["ASSEMBLE"] == (1, 1, 0) and sc["TRANSFER"] == (0, 0, 0) and sc["CREATE"] == (0, 1, 0)
    assert score_scene(events, [])["ASSEMBLE"] == (0, 0, 1)


def test_score_runs_sums_the_scenes_with_precision_and_recall():
    events = (GTEvent("ASSEMBLE", ("A", "B"), 50, 60),)
    hit = Consequence(kind="ASSEMBLE", objects=("o1", "o2"), start=55, end=58)
    false = Consequence(kind="CREATE", objects=("o3",), start=5, end=7)
    got = score_runs([(events, [hit, false]), (events, [])])
    assert got["ASSEMBLE"] == (1, 0, 1, 1.0, 0.5) and got["CREATE"][:4] == (0, 1, 0, 0.0)
    assert math.isnan(got["CREATE"][4]) and math.isnan(got["DIVIDE"][3])     # nothing to count


def _fm(i, topo=(), desc=None, loc=None):
    return FrameMeasures(i, tuple(topo), location=loc or {}, size={k: 10.0 for k in (loc or {})},
                         descriptors=desc or {})


def _hist(k):
    h = np.zeros(64)
    h[k] = 1.0
    return h


def test_a_lost_object_found_elsewhere_is_a_transfer_not_consume_and_create():
    shape = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    ms = [_fm(i) for i in range(60)]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 8, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, shape)})
    ms[40] = _fm(40, [("CREATE", ("o2",), 38, 0.9)], {"o2": (_hist(3), (80.0, 20.0), 10.0, shape)},
                 {"o2": (80.0, 20.0)})
    found = decide(ms)
    assert [(c.kind.value, c.objects) for c in found] == [("TRANSFER", ("o1",))]
    assert found[0].start == 8 and found[0].end == 40
    # of another colour it is another object: the loss is a CONSUME, the new one a CREATE
    ms[40] = _fm(40, [("CREATE", ("o2",), 38, 0.9)], {"o2": (_hist(9), (80.0, 20.0), 10.0, shape)})
    assert sorted(c.kind.value for c in decide(ms)) == ["CONSUME", "CREATE"]


def test_a_loss_is_no_consume_until_nothing_took_it_up():
    ms = [_fm(i) for i in range(30)]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 8, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, None)})
    cfg = DetectorConfig(reid_frames=90)
    assert decide(ms, cfg, final=False) == []
    assert [c.kind.value for c in decide(ms, cfg, final=True)] == ["CONSUME"]


def test_online_decider_reports_each_consequence_once_and_in_time():
    ms = [_fm(i) for i in range(200)]
    ms[20] = _fm(20, [("CREATE", ("o1",), 18, 1.0)], {"o1": (_hist(1), (5.0, 5.0), 10.0, None)})
    od = OnlineDecider(DetectorConfig(), every=5)
    got = []
    for fm in ms:
        for c in od.add(fm):
            got.append((fm.index, c.kind.value))
    got += [(None, c.kind.value) for c in od.finish()]
    assert [k for _, k in got] == ["CREATE"]
    assert got[0][0] is not None and got[0][0] < 50        # while the video was still being read


@pytest.mark.slow
def test_streaming_equals_the_batch_decision_on_a_scene():
    s = make_scene("TRANSFER", 7, width=320, height=180, frames=72)
    batch = run_pipeline(list(s.frames)).consequences
    streamed = list(stream_consequences(list(s.frames), work_pixels=None))
    key = lambda c: (c.kind.value, c.objects, c.start, c.end)
    assert sorted(map(key, streamed)) == sorted(map(key, batch))


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["TRANSFER", "CONSUME", "CREATE"])
def test_the_detector_finds_the_kind_on_a_held_out_scene(kind):
    s = make_scene(kind, split_seeds("test", 1)[0])
    found = list(stream_consequences(list(s.frames)))
    hits, _false, missed = score_scene(s.events, found)[kind]
    assert hits == 1 and missed == 0, found
