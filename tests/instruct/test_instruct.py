"""Instructions in English (issue 27, item 1): the instruction grammar's meanings, plans in the
order asked for, the log executor running them, and the errors bad instructions get."""
from __future__ import annotations

import json

import pytest

from reasoner import Mind
from reasoner.cli import main
from reasoner.errors import MirrorError, ValidationError
from reasoner.instruct import InstructionError, instruct, read_instruction


@pytest.fixture(scope="module")
def mind():
    return Mind()


MEANINGS = [
    ("cut the tomato", "divided(tomato)"),
    ("Cut a tomato.", "divided(tomato)"),
    ("chop the cucumber with the knife", "divided(cucumber)"),
    ("put the tomato on the plate", "on_top(tomato,plate)"),
    ("put the bread onto the tray", "on_top(bread,tray)"),
    ("hide the ball in the bowl", "contained(bowl,ball)"),
    ("put the apple into the bowl", "contained(bowl,apple)"),
    ("push the bowl", "moved(bowl)"),
    ("uncover the ball", "appear(ball)"),
    ("cut the tomato with the knife and put it on the plate", "divided(tomato) & on_top(tomato,plate)"),
    ("put the tomato on the plate then hide the ball in the bowl",
     "then(on_top(tomato,plate),contained(bowl,ball))"),
    ("cut the tomato and then put it on the plate", "then(divided(tomato),on_top(tomato,plate))"),
    ("cut the tomato, then put it on the plate", "then(divided(tomato),on_top(tomato,plate))"),
    ("Cut the tomato. Put it in the bowl.", "then(divided(tomato),contained(bowl,tomato))"),
    ("cut the tomato and put it on the plate then push the plate",
     "then((divided(tomato) & on_top(tomato,plate)),moved(plate))"),
    # "it" is the last *patient*, not the last object named (the plate)
    ("put the tomato on the plate and push it", "on_top(tomato,plate) & moved(tomato)"),
]


@pytest.mark.parametrize("text,meaning", MEANINGS)
def test_meanings(mind, text, meaning):
    ins = read_instruction(mind, text)
    assert str(ins.meaning) == meaning
    assert ins.readings == 1


def test_then_gives_ordered_goals_and_it_its_referent(mind):
    ins = read_instruction(mind, "put the tomato on the plate then cut it")
    assert ins.goals == ("on_top(tomato,plate)", "divided(tomato)")
    assert ins.referents == ("it (column 38) -> tomato",)
    assert ins.tokens[-1] == "tomato"


def test_objects_named_and_default_tool(mind):
    named = read_instruction(mind, "cut the tomato with the cleaver")
    assert named.objects == ("tomato", "cleaver") and named.defaults == ()
    default = read_instruction(mind, "cut the tomato and put it on the plate")
    assert default.objects == ("tomato", "plate", "knife")
    assert default.defaults == ("knife: divided(tomato) needs an edge tool; none named",)
    given = read_instruction(mind, "cut the tomato", objects=["cleaver", "bowl"])
    assert given.objects == ("tomato", "cleaver", "bowl") and given.defaults == ()
    # no tool needed to place things
    assert read_instruction(mind, "put the tomato on the plate").objects == ("tomato", "plate")


def test_plan_end_to_end_conjunction(mind):
    out = instruct(mind, "cut the tomato with the knife and put it on the plate")
    assert [str(c) for c in out.plan.commands] == [
        "Grasp_PoS(LeftHand, knife)", "Cut(knife, tomato)", "Grasp_PoP(RightHand, tomato)",
        "Put_on_top(tomato, plate)"]
    assert out.report is None


def test_plan_end_to_end_then_keeps_the_order(mind):
    out = instruct(mind, "put the tomato on the plate then cut it")
    first, second = out.steps
    assert [str(c) for c in first.plan.commands] == ["Grasp_PoP(LeftHand, tomato)", "Put_on_top(tomato, plate)"]
    # planned from the state the first plan reached: the left hand still holds the tomato
    assert [str(c) for c in second.plan.commands] == ["Grasp_PoS(RightHand, knife)", "Cut(knife, tomato)"]
    assert out.plan.commands == first.plan.commands + second.plan.commands
    # the other order gives the other plan: the order of the words is what is planned
    other = instruct(mind, "cut the tomato then put it on the plate")
    assert [c.action for c in other.plan.commands][:2] == ["Grasp", "Cut"]


def test_named_instrument_is_the_one_used(mind):
    # with both present the planner alone takes the cleaver (its least plan); the words decide
    assert [str(c) for c in instruct(mind, "cut the tomato", objects=["cleaver", "knife"]).plan.commands][1] \
        == "Cut(cleaver, tomato)"
    out = instruct(mind, "cut the tomato with the knife", objects=["cleaver"])
    assert out.instruction.instruments == ("knife",)
    assert [str(c) for c in out.plan.commands] == ["Grasp_PoS(LeftHand, knife)", "Cut(knife, tomato)"]
    out = instruct(mind, "cut the tomato using the cleaver", objects=["knife"])
    assert [str(c) for c in out.plan.commands][1] == "Cut(cleaver, tomato)"


def test_log_executor_runs_the_plan(mind):
    import io
    stream = io.StringIO()
    out = instruct(mind, "hide the ball in the bowl then put the tomato on the plate", execute="log", stream=stream)
    assert out.report is not None and out.report.success
    assert [c.command for c in out.report.commands] == [str(c) for c in out.plan.commands]
    assert "Hide(bowl, ball)" in stream.getvalue()


def test_mind_instruct(mind):
    out = mind.instruct("cut the tomato and put it on the plate", objects=["tray"])
    assert out.instruction.goals == ("divided(tomato) & on_top(tomato,plate)",)
    assert "tray" in out.instruction.objects


def test_cli_json_runs_the_log_executor(capsys):
    rc = main(["instruct", "cut the tomato then put it on the plate", "--execute", "log", "--json"])
    captured = capsys.readouterr()
    assert rc == 0
    data = json.loads(captured.out)
    assert data["meaning"] == "then(divided(tomato),on_top(tomato,plate))"
    assert data["goals"] == ["divided(tomato)", "on_top(tomato,plate)"]
    assert data["execution"]["success"] is True
    assert data["commands"] == [p for plan in data["plans"] for p in plan["commands"]]
    assert "Cut(knife, tomato)" in captured.err   # the log goes to stderr with --json


def test_cli_text(capsys):
    assert main(["instruct", "cut the tomato"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[:3] == ["meaning: divided(tomato)",
                                    "default: knife: divided(tomato) needs an edge tool; none named",
                                    "objects: tomato, knife"]


# --------------------------------------------------------------------------- bad input

def test_unplaceable_tokens_get_a_caret(mind):
    with pytest.raises(InstructionError) as e:
        read_instruction(mind, "cut the tomato the plate then push the bowl")
    assert e.value.column == 16   # under the first token no reading places
    assert "'the plate then'" in str(e.value)
    assert str(e.value).splitlines()[-1] == " " * 17 + "^"


def test_unfinished_and_disordered(mind):
    with pytest.raises(InstructionError, match="incomplete"):
        read_instruction(mind, "cut the tomato on")
    with pytest.raises(InstructionError, match="no reading"):
        read_instruction(mind, "the tomato cut")


def test_pronoun_without_antecedent(mind):
    with pytest.raises(InstructionError, match="'it' refers to nothing") as e:
        read_instruction(mind, "put it on the plate")
    assert e.value.column == 5


def test_unknown_objects(mind):
    with pytest.raises(InstructionError, match="unknown word 'tomatoe'.*tomato") as e:
        read_instruction(mind, "cut the tomatoe")
    assert e.value.column == 9
    with pytest.raises(ValidationError, match="unknown object 'knif'.*knife"):
        read_instruction(mind, "cut the tomato", objects=["knif"])


def test_bad_input_exits_2_and_executes_nothing(capsys):
    assert main(["instruct", "cut the tomato then put it on the zorg", "--execute", "log"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "unknown word 'zorg'" in captured.err
    assert "Cut(" not in captured.err


def test_impossible_request_runs_nothing(mind):
    import io
    stream = io.StringIO()
    # the second goal cannot be reached (the knife is no food: nothing cuts it) — the first never runs
    with pytest.raises(MirrorError):
        instruct(mind, "put the tomato on the plate then cut the knife", execute="log", stream=stream)
    assert stream.getvalue() == ""


def test_unknown_executor_is_refused_before_anything_is_printed(capsys):
    assert main(["instruct", "cut the tomato", "--execute", "no_such_executor"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "no_such_executor" in captured.err
