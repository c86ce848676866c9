"""The planner's feasibility hook: plans this body can do (issue 7's planner, issue 11's check)."""
import pytest

from executors.baxter import BaxterExecutor, Feasibility
from executors.baxter.scene import scene_from_dict
from reasoner.observations import Command

axioms = pytest.importorskip("reasoner.axioms")


def scene(knife_at, saw_at=None):
    objects = [{"name": "Knife", "position": knife_at, "size": [0.28, 0.03, 0.03], "grasp": {"offset": [-0.08, 0, 0]},
                "working_point": [0.07, 0, -0.01]},
               {"name": "Cucumber", "position": [0.52, 0.0], "size": [0.18, 0.045, 0.045]}]
    if saw_at:
        objects.append({"name": "Saw", "position": saw_at, "size": [0.30, 0.04, 0.03], "grasp": {"offset": [-0.08, 0, 0]},
                        "working_point": [0.08, 0, -0.01]})
    return scene_from_dict({"table": {"center": [0.75, 0], "size": [0.8, 1.6], "top": -0.2}, "objects": objects})


@pytest.fixture(scope="module")
def domain():
    return axioms.Domain(actions=(axioms.compile_action(r"\y.\x.cut(x,y) -> divided(y)", "Cut"),))


def test_reachable_is_ik_and_cached():
    hook = Feasibility(scene([0.50, -0.45]))
    assert hook.reachable("right", "Knife") and hook.reachable("RightHand", "knife")
    assert not hook.reachable("left", "Knife")
    assert not hook.reachable("left", "Spaceship")
    n = hook.solved
    assert hook.reachable("right", "Knife") and hook.solved == n   # each pose is solved once
    assert hook(Command.parse("Grasp_PoS(LeftHand, knife)")) is False
    assert hook(Command.parse("Grasp_PoS(RightHand, knife)")) is True
    assert hook(Command.parse("Cut(knife, cucumber)")) is True


def test_unreachable_grasp_gets_the_other_arm(domain):
    sc = scene([0.50, -0.45])          # only the right arm reaches the knife
    blind = axioms.plan(domain, "divided(cucumber)", objects=["knife", "cucumber"])
    assert str(blind.plan.commands[0]) == "Grasp_PoS(LeftHand, knife)"   # the obvious plan
    r = axioms.plan(domain, "divided(cucumber)", objects=["knife", "cucumber"], feasible=Feasibility(sc))
    assert [str(c) for c in r.plan.commands] == ["Grasp_PoS(RightHand, knife)", "Cut(knife, cucumber)"]
    report = BaxterExecutor().execute(r.plan, scene=sc)
    assert report.success, report.commands
    assert not BaxterExecutor().execute(blind.plan, scene=sc).success


def test_unreachable_tool_gets_another_tool(domain):
    sc = scene([1.05, 0.0], saw_at=[0.50, 0.30])   # the knife is out of both arms' reach
    blind = axioms.plan(domain, "divided(cucumber)", objects=["knife", "saw", "cucumber"])
    assert "knife" in str(blind.plan)
    r = axioms.plan(domain, "divided(cucumber)", objects=["knife", "saw", "cucumber"], feasible=Feasibility(sc))
    assert "knife" not in str(r.plan) and "Cut(saw, cucumber)" in str(r.plan)
    assert BaxterExecutor().execute(r.plan, scene=sc).success


def test_the_tool_action_is_checked_per_hand_along_its_whole_motion():
    """The README's cucumber plan on the kitchen layout: the cucumber lies at the robot's right,
    x = 0.42 m; the blind plan's cut (knife in the right hand, 15 cm behind its blade) cannot
    reach waypoint 1 (issue 22). The hook plans the whole motion per hand, so the returned
    plan runs on the kitchen; Mind.plan(executor="baxter") consults it by default."""
    from executors.baxter.scene import default_scene
    from reasoner import Mind
    goal, objects = "divided(cucumber) & on_top(cucumber,plate)", ["knife", "cucumber", "plate"]
    mind = Mind()
    blind = mind.plan(goal, objects=objects)
    report = BaxterExecutor().execute(blind.plan, scene="kitchen")
    assert not report.success and "unreachable" in report.commands[2].reason
    hook = Feasibility(default_scene())
    assert not hook.use(Command.parse("Cut(knife, cucumber)"), "RightHand")
    assert hook.use(Command.parse("Cut(knife, cucumber)"), "LeftHand")
    outcome = mind.plan(goal, objects=objects, executor="baxter", scene="kitchen")
    assert outcome.plan.commands[0] == Command.parse("Grasp_PoS(LeftHand, knife)")
    report = mind.execute(outcome, executor="baxter", scene="kitchen")
    assert report.success, [(c.command, c.reason) for c in report.commands if not c.success]
