"""Consequence detection on generated videos, the VSG, the measures and the evaluation."""
import numpy as np
import pytest

from perception_plugins.consequences import (DetectorConfig, build_graph, contour_distance, correspondence,
                                             decide, run_pipeline)
from perception_plugins.consequences.evaluate import Score, match, score, sweep
from perception_plugins.consequences.shape import contour_points, shape_distance
from perception_plugins.synth import render_scene
from perception_plugins.tracking import TrackEvent, TrackFrame, TrackedObject
from reasoner.observations import Consequence

MAIN = {"divide": "DIVIDE", "assemble": "ASSEMBLE", "transfer": "TRANSFER", "deform": "DEFORM",
        "create": "CREATE", "consume": "CONSUME"}


@pytest.mark.parametrize("kind", sorted(MAIN))
def test_the_scene_consequence_is_found(kind):
    r = render_scene(kind, 1, width=160, height=120, frames=40)
    res = run_pipeline(r.frames)
    s = score(list(r.truth.events), res.consequences)
    assert s[MAIN[kind]].recall == 1.0, (res.consequences, r.truth.events)
    assert all(isinstance(c, Consequence) and 0 <= c.score <= 1 for c in res.consequences)
    assert set(res.timings) == {"frame", "track", "vsg", "decide"}


def _obj(oid, mask, parents=()):
    ys, xs = np.nonzero(mask)
    return TrackedObject(oid, mask, (float(xs.mean()), float(ys.mean())), float(mask.sum()),
                         (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1),
                         np.full(256, 1 / 256), parents, 0, 1.0, 0.0)


def test_vsg_edges_and_correspondence():
    a = np.zeros((40, 60), bool)
    a[10:20, 5:20] = True
    b = np.zeros_like(a)
    b[10:20, 21:30] = True          # 2 pixels from a: shares a border
    c = np.zeros_like(a)
    c[30:38, 45:55] = True          # far away
    g = build_graph(TrackFrame(0, (_obj("o1", a), _obj("o2", b), _obj("o3", c)), ()), touch=3.0)
    assert set(g.edges) == {("o1", "o2")} and g.nodes["o3"]["area"] == 80
    assert contour_distance(a, b, 10) == pytest.approx(2.0, abs=0.1) and contour_distance(a, c, 10) == float("inf")
    gz = build_graph(TrackFrame(1, (_obj("o4", a, ("o1",)), _obj("o5", b, ("o1",)), _obj("o3", c)), ()))
    ev = TrackEvent("split", ("o1",), ("o4", "o5"), 1, 1)
    corr = correspondence(g, gz, [ev])
    assert corr["o1"] == ("o4", "o5") and corr["o3"] == ("o3",) and corr["o2"] == ()


def test_shape_context_distance():
    sq = np.zeros((60, 60), bool)
    sq[10:40, 10:40] = True
    big = np.zeros((120, 120), bool)
    big[20:80, 20:80] = True
    bar = np.zeros((60, 60), bool)
    bar[25:32, 5:55] = True
    p = contour_points(sq)
    assert shape_distance(p, contour_points(big)) < 0.1            # scale invariant
    assert shape_distance(p, contour_points(bar)) > 2 * shape_distance(p, contour_points(big)) + 0.05


def test_topological_change_is_tested_first():
    """A frame with a division does not also report its pieces' motion as TRANSFER."""
    from perception_plugins.consequences.detector import FrameMeasures
    ms = [FrameMeasures(t, (), {}, frozenset(), {"o1": 1.0}, {}, {"o1": (10.0 + 5 * t, 10.0)}, {"o1": 5.0})
          for t in range(10)]
    moving = decide(ms)
    assert [c.kind.value for c in moving] == ["TRANSFER"]
    ms[4] = FrameMeasures(4, (("DIVIDE", ("o1", "o2", "o3"), 2, 0.9),), {}, frozenset(), {"o1": 1.0}, {},
                          {"o1": (30.0, 10.0)}, {"o1": 5.0})
    kinds = [c.kind.value for c in decide(ms)]
    assert "DIVIDE" in kinds
    assert all(not (c.kind.value == "TRANSFER" and c.start <= 4 <= c.end) for c in decide(ms))


def test_matching_and_sweep():
    from perception_plugins.synth import Event
    truth = [Event("DIVIDE", ("C",), 20, 24), Event("TRANSFER", ("C",), 30, 40)]
    dets = [Consequence(kind="DIVIDE", objects=("o1",), start=28, end=29),
            Consequence(kind="DIVIDE", objects=("o2",), start=50, end=51)]
    assert match(truth[:1], dets, 5) == 1 and match(truth[:1], dets, 2) == 0
    s = score(truth, dets)
    assert s["DIVIDE"] == Score(1, 2, 1) and s["DIVIDE"].precision == 0.5 and s["TRANSFER"].recall == 0.0
    r = render_scene("transfer", 2, width=160, height=120, frames=36)
    res = run_pipeline(r.frames)
    curves = sweep([list(res.measures)], [list(r.truth.events)], DetectorConfig(), factors=(0.01, 1.0, 50.0))
    recall = [p[1] for p in curves["TRANSFER"]]
    assert recall[0] >= recall[1] >= recall[2] and recall[2] == 0.0


def test_depth_channel_and_flow_options(tmp_path):
    """Depth adds a fourth histogram channel and depth edges; Farnebäck flow can replace the
    constant-velocity term; both run through the plugin's options."""
    from perception_plugins.consequences import ConsequencesPlugin
    r = render_scene("transfer", 3, width=128, height=96, frames=30)
    depth = np.where(r.masks["Cup"], 0.8, 1.2).astype(np.float32)
    np.save(tmp_path / "d.npy", depth)
    res = run_pipeline(r.frames, depth=tmp_path / "d.npy")
    assert any(c.kind.value == "TRANSFER" for c in res.consequences)
    found = list(ConsequencesPlugin().observe(r.frames, flow="true", transfer="0.4"))
    assert any(c.kind.value == "TRANSFER" for c in found)
    with pytest.raises(Exception, match="depth stream has 29 frames"):
        run_pipeline(r.frames, depth=depth[:29])
