import json
import math
import re

import pytest
from hypothesis import given, strategies as st

from reasoner.errors import MirrorError, ValidationError
from reasoner.observations import (Belief, Command, Consequence, ConsequenceKind, Episode,
                                   ExecutionReport, CommandResult, GraspClass, Hand, ImageGrasp,
                                   Plan, RobotGrasp, SkeletonGrasp, Triplet, VisualSentence,
                                   grasp_class, image_to_robot, json_kind, json_schemas, json_text, parse_hand,
                                   parse_observation, parse_robot_grasp, skeleton_to_robot)

names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,10}", fullmatch=True).filter(lambda s: not s.endswith("Hand"))
masses = st.dictionaries(names, st.floats(min_value=0, max_value=1e6, allow_nan=False), min_size=1, max_size=8) \
    .filter(lambda d: math.fsum(d.values()) > 0)


@given(masses)
def test_belief_normalised_and_round_trips(p):
    b = Belief(p)
    assert math.isclose(math.fsum(b.p.values()), 1.0, rel_tol=1e-9)
    assert Belief.model_validate_json(b.model_dump_json()) == b
    assert hash(Belief(dict(reversed(list(p.items()))))) == hash(b)
    assert b.argmax() in p and b.top(1)[0][0] == b.argmax()
    assert 0 <= b.entropy() <= math.log(len(p)) + 1e-9


@pytest.mark.parametrize("bad, fragment", [({}, "at least one"), ({"a": -0.1}, "negative"),
                                           ({"a": float("nan")}, "nan"), ({"a": 0.0}, "zero total"),
                                           ({"a": float("inf")}, "inf")])
def test_belief_rejects(bad, fragment):
    with pytest.raises(ValidationError, match=fragment):
        Belief(bad)


def test_belief_top_and_ties():
    b = Belief({"b": 1, "a": 1, "c": 2})
    assert b.top(2) == [("c", 0.5), ("a", 0.25)]
    assert Belief({"b": 1, "a": 1}).argmax() == "a"


@given(names, names, names, st.integers(0, 10**6), st.integers(0, 1000))
def test_triplet_round_trip(s, a, p, start, length):
    t = Triplet(subject=s, action=a, patient=p, start=start, end=start + length)
    assert Triplet.model_validate_json(t.model_dump_json()) == t
    assert parse_observation(json.loads(t.model_dump_json())) == t


def test_triplet_hands_and_errors():
    assert Triplet(subject="LH", action="Grasp", patient="Knife").subject == "LeftHand"
    with pytest.raises(ValidationError, match="unknown hand 'MiddleHand'"):
        Triplet(subject="MiddleHand", action="Grasp", patient="Knife")
    with pytest.raises(ValidationError, match="before start"):
        Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=5, end=2)
    with pytest.raises(ValidationError, match="not a name"):
        Triplet(subject="Left Hand", action="Grasp", patient="Knife")
    with pytest.raises(ValidationError):
        parse_hand("Foot")


@given(masses, masses, masses, masses, masses)
def test_visual_sentence_round_trip(a, b, c, d, e):
    v = VisualSentence(left_grasp=a, left_object=b, action=c, right_grasp=d, right_object=e)
    assert VisualSentence.model_validate_json(v.model_dump_json()) == v
    assert isinstance(json.loads(v.model_dump_json())["action"], dict)


def test_consequence_and_episode():
    c = Consequence(kind="DIVIDE", objects=("cucumber",), start=3, end=5, score=0.9)
    assert c.kind is ConsequenceKind.DIVIDE and str(c) == "DIVIDE(cucumber)"
    with pytest.raises(ValidationError):
        Consequence(kind="EXPLODE", objects=("x",))
    with pytest.raises(ValidationError):
        Consequence(kind="DIVIDE", objects=())
    t = Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=1, end=1)
    e = Episode(observations=(t, c), source="x", frame_rate=30)
    assert Episode.model_validate_json(e.model_dump_json()) == e
    with pytest.raises(ValidationError, match="before the previous"):
        Episode(observations=(c, t))


@pytest.mark.parametrize("text", ["Grasp_PoS(LeftHand, Knife)", "Grasp_PrS(RightHand, Tofu)", "Cut(Knife, Tofu)",
                                  "Ungrasp(LeftHand, Knife)", "Put_on_top(cup, bowl)", "Grasp_Rest(RightHand, x)"])
def test_command_text_round_trip(text):
    c = Command.parse(text)
    assert str(c) == text and Command.parse(str(c)) == c
    assert Command.model_validate_json(c.model_dump_json()) == c


def test_command_errors():
    for bad in ["Grasp(LeftHand, Knife)", "Grasp_XxX(LeftHand, Knife)", "Grasp_PoS(Foot, Knife)", "Cut Knife",
                "Ungrasp(LeftHand)"]:
        with pytest.raises(MirrorError):
            Command.parse(bad)
    assert Command.parse("Grasp_PoS(LH, Knife)").hand is Hand.LEFT


def test_plan_parse_and_report():
    plan = Plan.parse("Grasp_PoS(LeftHand, Knife); Grasp_PrS(RightHand, Tofu)\nCut(Knife, Tofu)")
    assert [str(c) for c in plan.commands] == ["Grasp_PoS(LeftHand, Knife)", "Grasp_PrS(RightHand, Tofu)", "Cut(Knife, Tofu)"]
    assert Plan.model_validate_json(plan.model_dump_json()) == plan
    r = ExecutionReport(executor="x", commands=(CommandResult(command="Cut(Knife, Tofu)", success=False, reason="no"),))
    assert not r.success and r.to_json()["commands"][0]["reason"] == "no"


def test_grasp_taxonomies():
    assert grasp_class(ImageGrasp.POWER_HOOK) is GraspClass.POWER
    assert grasp_class(RobotGrasp.PRECISION_LARGE) is GraspClass.PRECISION
    assert grasp_class(SkeletonGrasp.REST) is GraspClass.REST
    for g in ImageGrasp:  # the mapping keeps the power/precision/rest split
        assert grasp_class(image_to_robot(g)) is grasp_class(g)
    for g in SkeletonGrasp:
        assert grasp_class(skeleton_to_robot(g)) is grasp_class(g)
    assert parse_robot_grasp("PoS") is RobotGrasp.POWER_SMALL and ImageGrasp.POWER_SPHERICAL.code == "PoS"
    assert {g.code for g in RobotGrasp} == {"PoS", "PoL", "PoP", "PrS", "PrL", "Rest"}


def test_json_schemas_export():
    schemas = json_schemas()
    assert {"Triplet", "VisualSentence", "Consequence", "Command", "Plan", "Episode", "Belief"} <= set(schemas)
    json.dumps(schemas)
    assert schemas["VisualSentence"]["$defs"]["Belief"]["type"] == "object"


# ---------------------------------------------------------------- issue 21: masses are numbers

@pytest.mark.parametrize("mass, kind", [("1", 'JSON string ("1")'), (True, "JSON boolean (true)"),
                                        (None, "JSON null"), ([1], "JSON array")])
def test_belief_masses_are_numbers_not_coerced(mass, kind):
    with pytest.raises(ValidationError, match=re.escape(f"belief mass of 'PoS' is a {kind}")):
        Belief({"PoS": mass, "PrS": 0.5})
    with pytest.raises(ValidationError, match=re.escape(f"belief mass of 'PoS' is a {kind}")):
        Belief.model_validate_json(json.dumps({"PoS": mass, "PrS": 0.5}))


def test_belief_masses_of_other_number_types():
    import numpy as np
    b = Belief({"a": np.float32(3), "b": np.int64(1), "c": 0})
    assert b.p == {"a": 0.75, "b": 0.25, "c": 0.0}


def test_belief_of_huge_finite_masses_is_normalised_not_an_overflow():
    b = Belief({"PoS": 1e308, "PrS": 1e308})
    assert b.p == {"PoS": 0.5, "PrS": 0.5}
    b = Belief({"a": 1.5e308, "b": 0.5e308, "c": 1e-300})
    assert math.isclose(b["a"], 0.75) and math.isclose(b["b"], 0.25) and 0 <= b["c"] < 1e-300
    assert math.isclose(math.fsum(b.p.values()), 1.0)


@pytest.mark.parametrize("mass", [float("inf"), float("nan")])
def test_belief_non_finite_masses(mass):
    with pytest.raises(ValidationError, match="not a finite number"):
        Belief({"PoS": mass})


def test_bad_belief_names_its_field():
    ok = {"a": 1.0}
    with pytest.raises(ValidationError, match=r"invalid VisualSentence: field 'right_object': belief mass of 'Tofu' "
                                              r"is a JSON string"):
        VisualSentence.model_validate({"left_grasp": ok, "left_object": ok, "action": ok, "right_grasp": ok,
                                       "right_object": {"Tofu": "0.9"}})
    with pytest.raises(ValidationError, match=r"field 'beliefs': belief 'grasp': belief mass of 'PoS' is a JSON "
                                              r"boolean"):
        Triplet(subject="LeftHand", action="Grasp", patient="Knife", beliefs={"grasp": {"PoS": True}})
    t = Triplet(subject="LeftHand", action="Grasp", patient="Knife", beliefs={"grasp": {"PoS": 2}})
    assert t.beliefs["grasp"] == Belief.certain("PoS")


def test_json_kind_and_text():
    assert [json_kind(v) for v in (None, True, 1, 1.5, "a", [], (), {})] == \
        ["null", "boolean", "number", "number", "string", "array", "array", "object"]
    assert json_text("x" * 100, limit=10) == '"xxxxxxxx…' and json_text(True) == "true"
