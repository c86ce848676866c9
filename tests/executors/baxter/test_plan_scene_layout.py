"""Plans the body can do (issue 22 §4): the plan scene keeps a plan's objects where the arms
work, laid out by the arm that uses them; IK answers through the table are no answers; the
feasibility hook's batched, cached answers agree with the executor."""
import sys
from pathlib import Path

import numpy as np
import pytest

from executors.baxter import BaxterExecutor, Feasibility, ik
from executors.baxter.engine import Config, Engine, check_trajectory
from executors.baxter.model import NEUTRAL, load_robot
from executors.baxter.motions import load_motions
from executors.baxter.scene import (
    WORK_FAR_X,
    WORK_NEAR_X,
    plan_objects,
    plan_scene,
    plan_sides,
    scene_from_dict,
    top_down,
)
from executors.baxter.world import initial_world
from reasoner.errors import ExecutionError
from reasoner.observations import Command, Plan

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))   # benchmarks/


def _footprint(o):
    return (o.position[0] - o.size[0] / 2, o.position[0] + o.size[0] / 2,
            o.position[1] - o.size[1] / 2, o.position[1] + o.size[1] / 2)


@pytest.mark.parametrize("n", [3, 10, 20, 30])
def test_every_object_lies_on_the_work_band_without_overlap(n):
    """The old rows ran off the table's front edge from the third on (x = 0.22 m, then behind
    the robot): a 12-object plan grasped a cleaver at x = -0.05 m. Up to 20 kitchen objects fit
    the work band; 30 make its columns deeper, still on the table."""
    from benchmarks.bench_plan_kitchen import POOL
    scene = plan_scene(POOL[:n])
    t = scene.table
    far = WORK_FAR_X if n <= 20 else t.center[0] + t.size[0] / 2
    boxes = [_footprint(o) for o in scene.objects]
    for o, (x0, x1, y0, y1) in zip(scene.objects, boxes):
        assert WORK_NEAR_X - 1e-9 <= x0 and x1 <= far + 1e-9, o
        assert t.covers(x0, y0) and t.covers(x1, y1), o
        assert abs(o.position[2] - (t.top + o.size[2] / 2)) < 1e-9, o   # standing on the table
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert a[1] <= b[0] or b[1] <= a[0] or a[3] <= b[2] or b[3] <= a[2], (a, b)


def test_objects_go_to_the_side_of_the_arm_that_uses_them():
    plan = Plan.parse("Grasp_PoS(LeftHand, cleaver); Grasp_PoL(RightHand, bowl); Cut(cleaver, tomato); "
                      "Hide(bowl, egg); Put_on_top(bowl, plate); Ungrasp(LeftHand, cleaver); "
                      "Grasp_PoP(LeftHand, tomato); Put_on_top(tomato, plate)")
    sides = plan_sides(plan.commands)
    assert sides == {"cleaver": {"left"}, "tomato": {"left"}, "bowl": {"right"}, "egg": {"right"},
                     "plate": {"left", "right"}}
    scene = plan_scene(plan_objects(plan.commands), sides=sides)
    y = {o.name: o.position[1] for o in scene.objects}
    assert y["cleaver"] > 0 and y["tomato"] > 0 and y["bowl"] < 0 and y["egg"] < 0
    assert abs(y["plate"]) < min(abs(y[n]) for n in ("cleaver", "tomato", "bowl", "egg"))
    mirrored = plan_sides(plan.commands, mirror=True)   # the robot faces the human
    assert mirrored["cleaver"] == {"right"} and mirrored["bowl"] == {"left"}


def test_plan_sides_follows_where_commands_move_things():
    """contain-4's failure: the pot was hidden over the milk by the right arm, let go there, and
    then the left arm hid a cup in it, at the milk's place."""
    plan = Plan.parse("Grasp_PoL(RightHand, pot); Hide(pot, milk); Ungrasp(RightHand, pot); "
                      "Grasp_PoL(LeftHand, cup); Hide(cup, pot)")
    assert plan_sides(plan.commands) == {"pot": {"right"}, "milk": {"left", "right"}, "cup": {"left"}}
    plan = Plan.parse("Grasp_PoL(RightHand, plate); Put_on_top(plate, tray); Ungrasp(RightHand, plate); "
                      "Grasp_PoL(LeftHand, plate)")   # the plate is taken up again where the tray is
    assert plan_sides(plan.commands) == {"plate": {"right"}, "tray": {"left", "right"}}


def test_a_table_too_small_for_the_objects_is_a_clear_error():
    base = scene_from_dict({"table": {"center": [0.73, 0.0], "size": [0.8, 0.3], "top": -0.2}, "objects": []})
    with pytest.raises(ExecutionError, match="do not fit on the table"):
        plan_scene([f"block{i}" for i in range(12)], base=base)


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def test_ik_answers_through_the_table_are_no_answers(robot):
    arm = robot.arm("left")
    T = top_down((0.6, 0.1, -0.1), 0.0)[None]
    assert ik.solve(arm, T, np.array(NEUTRAL)).ok.all()
    res = ik.solve(arm, T, np.array(NEUTRAL), admissible=lambda q: np.zeros(len(q), dtype=bool))
    assert not res.ok.any() and res.blocked.all()   # reached, but every answer refused


def test_the_left_arm_cuts_on_the_right_side_without_meeting_the_table(robot):
    """cut-3's failure: the left arm, holding the cleaver at y = 0.16 m, cut the bread at
    y = -0.13 m through the table (the IK answer nearest the previous one had the forearm low)."""
    cleaver = {"name": "cleaver", "position": [0.62, 0.163], "size": [0.24, 0.03, 0.03],
               "grasp": {"offset": [-0.07, 0, 0.0]}, "working_point": [0.07, 0, -0.01]}
    bread = {"name": "bread", "position": [0.62, -0.128], "size": [0.1, 0.1, 0.04], "grasp": {"offset": [0, 0, 0.02]}}
    scene = scene_from_dict({"table": {"center": [0.73, 0.0], "size": [0.8, 1.6], "top": -0.2},
                             "objects": [cleaver, bread]})
    engine = Engine(robot, scene, load_motions(), Config())
    world = initial_world(scene)
    step = engine.plan(world, Command.parse("Grasp_PoS(LeftHand, cleaver)"))
    world = engine.simulate(world, step)[0]
    step = engine.plan(world, Command.parse("Cut(cleaver, bread)"))
    assert step.side == "left" and check_trajectory(robot.arm("left"), step.traj, scene) is None


def test_the_hook_agrees_with_the_executor_and_solves_each_pose_once():
    objects = ["knife", "tomato", "plate"]
    scene = plan_scene(objects)
    hook = Feasibility(scene)
    cut = Command.parse("Cut(knife, tomato)")
    answers = {h: hook.use(cut, h) for h in ("LeftHand", "RightHand")}
    solved = hook.solved
    assert hook.use(Command.parse("Cut(knife, plate)"), "LeftHand") in (True, False)
    assert hook.solved == solved   # the knife's other patient was solved in the same batch
    assert hook(cut) is any(answers.values())
    for hand, ok in answers.items():
        report = BaxterExecutor().execute(Plan.parse(f"Grasp_PoS({hand}, knife); Cut(knife, tomato)"), scene=scene)
        assert report.success is ok, (hand, [(c.command, c.reason) for c in report.commands])
    assert hook(Command.parse("Grasp_PoS(LeftHand, knife)")) and hook.solved == solved   # cached grasps


@pytest.mark.slow
@pytest.mark.parametrize("task", ["cut-3", "place-3", "contain-4", "breakfast", "mixed-5", "mixed-6", "mixed-8"])
def test_the_kitchen_plans_that_failed_run_on_the_simulated_baxter(task):
    """The seven tasks of benchmarks/bench_plan_kitchen.py whose plans failed on the simulated
    Baxter (table collisions, objects off the table or out of reach), planned as the benchmark
    does and run in the executor's default scene."""
    from benchmarks.bench_plan_kitchen import TASKS, domain
    from reasoner.axioms import plan
    t = next(t for t in TASKS if t.name == task)
    result = plan(domain(), t.goal, init=list(t.init), objects=t.scene(), time_limit=60, optimal=False)
    report = BaxterExecutor().execute(Plan(commands=tuple(result.plan.commands), source="planned", goal=t.goal))
    assert report.success, [(c.command, c.reason) for c in report.commands if not c.success]


def test_the_hook_scene_keeps_tools_and_the_goal_objects_in_the_middle():
    """sandwich-build with the hook found no plan: in the hook's scene (no plan yet, all ten
    objects in the middle group, spread to |y| = 0.38 m) the tools lay at the left, where only
    the left arm grasps them, and the bread at the right, out of the left arm's reach, so no
    hand could cut it. Tools and the goal's objects (reach.py passes them as ``focus``) now
    take the middle columns."""
    from benchmarks.bench_plan_kitchen import TASKS
    from reasoner.axioms.reach import executor_feasibility
    task = next(t for t in TASKS if t.name == "sandwich-build")
    hook = executor_feasibility("baxter", task.goal, list(task.init), task.scene())
    y = {o.name: abs(o.position[1]) for o in hook.scene.objects}
    assert max(y[n] for n in ("bread", "meat", "knife", "cleaver", "spoon")) <= 0.2
    assert max(y.values()) > 0.2   # the others lie further out
    assert hook(Command.parse("Hide(bread, meat)")) and hook(Command.parse("Cut(cleaver, bread)"))
