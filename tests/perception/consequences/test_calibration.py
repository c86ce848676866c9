"""Calibrated consequence scores and abstention (issue 23, item 6)."""
import numpy as np
import pytest

from perception_plugins.consequences.calibrate import (
    CALIBRATION_PATH,
    ConsequenceCalibration,
    calibrated,
    consequence_calibration,
    fit,
)
from perception_plugins.consequences.detector import KINDS
from perception_plugins.consequences.plugin import ConsequencesPlugin, parse_options
from perception_plugins.synth2 import GTEvent, judge_detections, score_scene
from reasoner.errors import PerceptionError
from reasoner.observations import Consequence


def _c(kind, start, end, score=1.0, objects=("o1",)):
    return Consequence(kind=kind, objects=objects, start=start, end=end, score=score)


def test_judge_is_one_to_one_and_ignores_optional_events():
    events = [GTEvent("TRANSFER", ("a",), 10, 20), GTEvent("DEFORM", ("a",), 40, 50, True)]
    dets = [_c("TRANSFER", 12, 18), _c("TRANSFER", 15, 19), _c("DEFORM", 45, 46), _c("DIVIDE", 5, 6)]
    assert judge_detections(events, dets) == [True, False, None, False]
    assert score_scene(events, dets)["TRANSFER"] == (1, 1, 0) and score_scene(events, dets)["DIVIDE"] == (0, 1, 0)


def test_fit_is_monotone_in_the_score_and_separates_kinds(tmp_path):
    rng = np.random.default_rng(0)
    kinds = np.array([KINDS[i % 6] for i in range(600)])
    scores = rng.random(600)
    # TRANSFER is right when its score is high; CREATE mostly wrong
    spans = rng.integers(1, 40, 600)
    right = np.where(kinds == "CREATE", rng.random(600) < 0.1, rng.random(600) < scores) & (spans > 3)
    cal = fit(kinds, scores, spans, right)
    assert cal("TRANSFER", 0.9, 20) > cal("TRANSFER", 0.2, 20)
    assert cal("CREATE", 0.9, 20) < cal("TRANSFER", 0.9, 20)
    assert cal("TRANSFER", 0.9, 2) < cal("TRANSFER", 0.9, 30)       # short spans were wrong
    path = tmp_path / "cal.json"
    path.write_text(cal.to_json(), encoding="utf-8")
    again = ConsequenceCalibration.load(path)
    assert float(again("DIVIDE", 0.5, 7)) == pytest.approx(float(cal("DIVIDE", 0.5, 7)))
    with pytest.raises(PerceptionError, match="right and wrong"):
        fit(kinds, scores, spans, np.ones(600, bool))


def test_calibrated_replaces_scores_and_abstains():
    cal = ConsequenceCalibration({k: 0.0 for k in KINDS} | {"CREATE": -5.0}, 2.0)
    found = [_c("TRANSFER", 0, 5, 1.0), _c("CREATE", 3, 4, 1.0)]
    out = list(calibrated(found, cal, min_confidence=0.5))
    assert [c.kind.value for c in out] == ["TRANSFER"] and out[0].score == pytest.approx(1 / (1 + np.exp(-2)))
    assert len(list(calibrated(found, cal))) == 2           # 0 keeps everything, scores still calibrated


def test_stored_calibration_loads_and_says_where_it_came_from():
    assert CALIBRATION_PATH.exists()
    cal = consequence_calibration()
    assert set(cal.intercepts) == set(KINDS) and cal.provenance.get("examples", 0) > 0
    assert "synth2_dev_seeds" in cal.provenance


def test_malformed_calibration_is_a_clear_error(tmp_path):
    bad = tmp_path / "c.json"
    bad.write_text('{"slope": 1}', encoding="utf-8")
    with pytest.raises(PerceptionError, match="malformed"):
        ConsequenceCalibration.load(bad)
    with pytest.raises(PerceptionError, match="lacks the kinds"):
        ConsequenceCalibration({"DIVIDE": 0.0}, 1.0)


def test_plugin_options_for_calibration():
    run, _, _ = parse_options({"min_confidence": "0.3", "calibrated": "on"})
    assert run == {"min_confidence": 0.3, "calibrated": True}
    with pytest.raises(PerceptionError, match="from 0 to 1"):
        parse_options({"min_confidence": "2"})
    with pytest.raises(PerceptionError, match="needs calibrated"):
        list(ConsequencesPlugin().observe([np.zeros((20, 20, 3), np.uint8)], calibrated="off", min_confidence="0.2"))


def test_outside_the_fitted_support_the_calibration_does_not_vouch(tmp_path):
    """An unstable tracker (churn beyond what the fit saw) or a segment at the frame's border:
    the probability is capped under the abstention threshold."""
    cal = ConsequenceCalibration({k: 3.0 for k in KINDS}, 1.0, churn_max=6.0)
    inside = float(cal("TRANSFER", 1.0, 10, churn=5.0, border=False))
    assert inside > 0.95 and inside == pytest.approx(float(cal("TRANSFER", 1.0, 10)))
    assert float(cal("TRANSFER", 1.0, 10, churn=12.0)) == pytest.approx(0.25)      # ½ · 6 / 12
    assert float(cal("TRANSFER", 1.0, 10, churn=60.0)) == pytest.approx(0.05)
    assert float(cal("TRANSFER", 1.0, 10, churn=1.0, border=True)) == pytest.approx(0.25)
    path = tmp_path / "cal.json"
    path.write_text(cal.to_json(), encoding="utf-8")
    assert ConsequenceCalibration.load(path).churn_max == 6.0
    found = [_c("TRANSFER", 0, 5), _c("CREATE", 3, 4)]
    out = list(calibrated(found, cal, 0.5, churn=[1.0, 20.0], border=[False, False]))
    assert [c.kind.value for c in out] == ["TRANSFER"]
    # a fit records the highest churn of its examples
    kinds = np.array([KINDS[i % 6] for i in range(60)])
    right = np.arange(60) % 3 > 0
    assert fit(kinds, np.ones(60), np.full(60, 5), right, churn=np.linspace(0, 4, 60)).churn_max == 4.0


def test_the_stream_abstains_and_records_what_it_dropped():
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.synth2 import make_scene
    s = make_scene("TRANSFER", 1, width=240, height=136, frames=72)
    stats: dict = {}
    raw = list(stream_consequences(list(s.frames), stats=stats))
    assert raw and len(stats["churn"]) == len(raw) and len(stats["border"]) == len(raw) == len(stats["border_load"])
    never = ConsequenceCalibration({k: -20.0 for k in KINDS}, 0.0)
    st2: dict = {}
    assert list(stream_consequences(list(s.frames), calibration=never, min_confidence=0.5, stats=st2)) == []
    assert [(c.kind, c.objects, c.start) for c in st2["abstained"]] == [(c.kind, c.objects, c.start) for c in raw]
    assert all(c.score < 0.5 for c in st2["abstained"])
    always = ConsequenceCalibration({k: 20.0 for k in KINDS}, 0.0)
    kept = list(stream_consequences(list(s.frames), calibration=always, min_confidence=0.5))
    # (a segment at the frame's border is capped at 0.25 even so)
    assert [(c.kind, c.start) for c in kept] == [(c.kind, c.start) for c, b in zip(raw, stats["border"]) if not b]


def test_abstentions_are_said_not_reported():
    from perception_plugins.consequences.plugin import _say_abstained
    with pytest.warns(UserWarning, match=r"abstained on 2 detection\(s\).*CREATE\(o1\) 3-4 p=0.20"):
        _say_abstained([_c("CREATE", 3, 4, 0.2), _c("DIVIDE", 8, 9, 0.1)], 0.5)


def test_a_tracker_following_the_frames_surround_is_outside_the_fitted_support(tmp_path):
    """Real clip (cups before a shirt and a garden): 3 to 4 segments a frame were background cut
    by the frame's border, where no fitted scene had more than one; the fit does not vouch there."""
    from perception_plugins.consequences.detector import (
        FrameMeasures,
        OnlineDecider,
        border_load,
    )

    cal = ConsequenceCalibration({k: 3.0 for k in KINDS}, 1.0, churn_max=6.0, border_load_max=1.5)
    assert float(cal("DIVIDE", 1.0, 10, border_load=1.5)) == pytest.approx(float(cal("DIVIDE", 1.0, 10)))
    assert float(cal("DIVIDE", 1.0, 10, border_load=3.0)) == pytest.approx(0.25)      # ½ · 1.5 / 3
    assert float(cal("TRANSFER", 1.0, 10, border_load=3.0)) == pytest.approx(0.25)    # its border not known
    low = ConsequenceCalibration({k: 3.0 for k in KINDS}, 1.0, border_load_max=0.25)
    # one segment a frame on the border is a hand's arm: up to it the cap does not bite
    assert float(low("CREATE", 1.0, 10, border_load=1.0)) == pytest.approx(float(low("CREATE", 1.0, 10)))
    assert float(low("CREATE", 1.0, 10, border_load=2.5)) == pytest.approx(0.2)       # ½ · 1 / 2.5
    path = tmp_path / "cal.json"
    path.write_text(cal.to_json(), encoding="utf-8")
    assert ConsequenceCalibration.load(path).border_load_max == 1.5
    out = list(calibrated([_c("DEFORM", 0, 5), _c("CREATE", 3, 4)], cal, 0.5, border_load=[0.2, 3.5]))
    assert [c.kind.value for c in out] == ["DEFORM"]
    kinds = np.array([KINDS[i % 6] for i in range(60)])
    right = np.arange(60) % 3 > 0
    assert fit(kinds, np.ones(60), np.full(60, 5), right, border_load=np.linspace(0, 0.7, 60)).border_load_max == 0.7
    # the load: border segments per frame, a mean over the frames
    ms = [FrameMeasures(i, (), border=frozenset({"o1", "o2"} if i < 50 else ())) for i in range(200)]
    assert border_load(ms) == pytest.approx(0.5) and border_load(ms[:10]) == pytest.approx(2.0)
    od = OnlineDecider()
    for fm in ms[:60]:
        od.add(fm)
    assert od.border_load == pytest.approx(100 / 60)


def test_a_carry_inside_the_view_is_not_capped_by_the_surround():
    """Real cups clip: the cups moved by hands (TRANSFERs of segments off the border) abstained
    at p <= 0.20 because the shirt and the garden kept 2.5-3.5 segments a frame on the border."""
    cal = ConsequenceCalibration({k: 3.0 for k in KINDS}, 1.0, churn_max=6.0, border_load_max=0.5)
    free = float(cal("TRANSFER", 1.0, 10))
    assert float(cal("TRANSFER", 1.0, 10, border=False, border_load=3.0)) == pytest.approx(free)
    assert float(cal("TRANSFER", 1.0, 10, border=True, border_load=3.0)) == pytest.approx(0.5 / 3.0)
    for kind in ("DIVIDE", "ASSEMBLE", "CREATE", "CONSUME", "DEFORM"):      # the surround makes these
        assert float(cal(kind, 1.0, 10, border=False, border_load=3.0)) == pytest.approx(0.5 / 3.0)
    assert float(cal("TRANSFER", 1.0, 10, churn=12.0, border=False, border_load=3.0)) == pytest.approx(0.25)
    out = list(calibrated([_c("TRANSFER", 0, 5), _c("DIVIDE", 3, 4)], cal, 0.5, border=[False, False],
                          border_load=[3.0, 3.0]))
    assert [c.kind.value for c in out] == ["TRANSFER"]
