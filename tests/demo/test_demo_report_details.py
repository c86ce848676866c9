"""Issue 25's demo-report items, unit by unit (the slow end-to-end run is test_demo.py's):
the plan drawn step by step (Cut included), exact end-effector errors said so, consequence events
shown with the action they happened during, and the page written with the umask's mode."""
import os
import stat

from reasoner import report as rp
from reasoner.demo import during, error_text, plan_tree_steps
from reasoner.macfg import forests_from_commands
from reasoner.observations import Consequence, ConsequenceKind, Plan, Triplet


def test_plan_tree_steps_draw_every_command():
    plan = Plan.parse("Grasp_PoS(LeftHand, knife); Cut(knife, tomato); Ungrasp(LeftHand, knife)")
    forests = forests_from_commands(plan.commands)
    steps = plan_tree_steps(plan.commands, forests)
    assert [caption for caption, _ in steps] == ["LeftHand Grasp knife", "knife Cut tomato", "knife FinishedCut tomato",
                                                 "LeftHand Ungrasp knife"]
    svg = rp.forest_svg(steps[1][1])
    assert ">Cut1<" in svg and ">tomato<" in svg


def test_error_text():
    assert error_text(1.1e-16).startswith("exact in simulation")
    assert error_text(2.5e-3) == "2.50e-03" and error_text(None) == ""


def test_events_are_placed_during_tool_actions():
    cut = Triplet(subject="Knife", action="Cut", patient="Cucumber", start=40, end=70)
    grasp = Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=10, end=10)
    event = Consequence(kind=ConsequenceKind.DIVIDE, objects=("o3",), start=60, end=65)
    assert during(event, [grasp, cut]) == ["Knife Cut Cucumber"]
    assert during(Consequence(kind=ConsequenceKind.DIVIDE, objects=("o3",), start=80, end=90), [grasp, cut]) == []


def test_report_page_mode_follows_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        page = rp.write_report(tmp_path / "index.html", "t", "i", [])
    finally:
        os.umask(old)
    assert stat.S_IMODE(page.stat().st_mode) == 0o644


def test_event_text_names_the_action():
    from reasoner.demo import event_text
    cut = Triplet(subject="Knife", action="Cut", patient="Cucumber", start=40, end=70)
    event = Consequence(kind=ConsequenceKind.DIVIDE, objects=("o4", "o5"), start=60, end=65)
    assert event_text(event, [cut]) == "DIVIDE(o4, o5) during Knife Cut Cucumber"
