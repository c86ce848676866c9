"""One action model for planning and execution (issue 22 §3, reasoner/axioms/body.toml).

Every plan of the benchmark suite (benchmarks/bench_axioms.py's planning problems, the quick
grid) and of tests/axioms' planner tests is replayed step by step through the planner's model
(the reasoner's World over the plan's ASP actions) and the executor's (the simulated Baxter on
the plan scene): after every command both hands hold the same objects in both, and an object
put on or hidden in another stands over it in the simulation; every command runs.
"""
import random
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from executors.baxter.backends import SimBackend
from executors.baxter.engine import Engine, Refusal, body_state
from executors.baxter.model import load_robot
from executors.baxter.motions import load_motions
from executors.baxter.scene import plan_objects, plan_scene, plan_sides
from executors.baxter.world import initial_world
from reasoner.axioms.planner import plan, replay

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))   # benchmarks/

_HOLDING = re.compile(r"holding\((\w+),(\w+)\)")
_PLACED = {"put_on_top", "hide"}          # the tool ends over the patient
_HANDS = {"left_hand": "LeftHand", "right_hand": "RightHand"}


def _bench_problems():
    """The quick grid of bench_axioms.bench_planning, drawn with its own seed and order."""
    from benchmarks.bench_axioms import BARE, DOMAIN, random_problem
    rng = random.Random(0)
    out = []
    for track, domain in (("strips", BARE), ("axioms", DOMAIN)):
        for n, length in [(2, 2), (3, 4), (4, 6), (6, 8)][:3]:
            objects, goal = random_problem(rng, n, length, domain)
            out.append((f"bench {track} {n} objects", domain, goal, (), tuple(objects), None))
    return out


def _axioms_problems():
    """The planning problems of tests/axioms/test_planner.py (its kitchen domain)."""
    import importlib.util

    from reasoner.axioms import Domain, compile_action
    spec = importlib.util.spec_from_file_location("axioms_conftest", ROOT / "tests" / "axioms" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    MEANINGS = module.MEANINGS   # the kitchen domain of tests/axioms
    kitchen = Domain(actions=tuple(compile_action(m, w) for w, m in MEANINGS.items()))
    return [
        ("axioms cut", kitchen, "divided(cucumber)", (), ("knife", "cucumber"), ["cut"]),
        ("axioms four facts", kitchen, "divided(cucumber) & on_top(cucumber,plate) & moved(knife) & -connected(cup,bowl)",
         ("on_top(cup,bowl)",), ("knife",), None),
        ("axioms A3", kitchen, "divided(ball) & divided(box)", ("contained(box,ball)",), ("knife",), ["cut"]),
        ("axioms three cuts", kitchen, "divided(apple) & divided(pear)", (), ("knife", "cleaver"), ["cut"]),
    ]


PROBLEMS = _bench_problems() + _axioms_problems()
IDS = [p.values[0] if hasattr(p, "values") else p[0] for p in PROBLEMS]


def _planner_hands(facts) -> set:
    return {(_HANDS[h], o.lower()) for h, o in (_HOLDING.match(f).groups() for f in facts if f.startswith("holding("))}


def _stack(init) -> list:
    return [tuple(re.match(r"\w+\((\w+),(\w+)\)", f).groups()) for f in init if f.startswith(("on_top(", "contained("))]


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def _over(world, scene, upper: str, lower: str) -> bool:
    u, lo = world.pose(scene.get(upper).name)[:3, 3], world.pose(scene.get(lower).name)
    local = lo[:3, :3].T @ (u - lo[:3, 3])
    half = np.array(scene.get(lower).size[:2]) / 2
    return bool(np.all(np.abs(local[:2]) <= half + 0.01) and u[2] > lo[2, 3])


@pytest.mark.slow
@pytest.mark.parametrize("name, domain, goal, init, objects, actions", PROBLEMS, ids=IDS)
def test_planner_and_executor_agree_step_by_step(robot, name, domain, goal, init, objects, actions):
    result = plan(domain, goal, init=init, objects=objects, actions=actions, time_limit=120)
    commands = result.plan.commands
    planned = replay(domain, result.actions[0], init)
    # the executor's own default scene: laid out by the arms the plan uses each object with
    stacked = tuple(o for pair in _stack(init) for o in pair)   # a stack's base the plan need not name
    scene = plan_scene(plan_objects(commands) + tuple(objects) + stacked, on=_stack(init), sides=plan_sides(commands))
    engine = Engine(robot, scene, load_motions())
    world = initial_world(scene)
    for i, (cmd, action) in enumerate(zip(commands, result.actions[0]), 1):
        step = engine.plan(world, cmd)   # a refusal fails the test with its reason
        world = SimBackend().perform(engine, world, step).world
        executed = {(h.value, o.lower()) for h, o in body_state(world).holds}
        assert executed == _planner_hands(planned.primitive(i)), f"{name}: hands differ after {i}. {cmd}"
        pred = action.split("(", 1)[0]
        if pred in _PLACED:
            upper, lower = cmd.args
            assert _over(world, scene, upper, lower), f"{name}: {upper} is not over {lower} after {i}. {cmd}"


def test_the_executor_refuses_what_the_body_model_refuses(robot):
    """The executor's refusals before any motion are the body model's (one source of reasons)."""
    from reasoner.axioms.body import body_model
    from reasoner.observations import Plan
    scene = plan_scene(["knife", "tofu", "plate"])
    engine = Engine(robot, scene, load_motions())
    model = body_model()
    world, state = initial_world(scene), body_state(initial_world(scene))
    text = ("Grasp_PoS(LeftHand, knife); Grasp_PrS(LeftHand, tofu); Grasp_PrS(RightHand, knife); "
            "Cut(tofu, knife); Grasp_PrS(RightHand, tofu); Push(knife, tofu); Put_on_top(knife, plate); "
            "Ungrasp(RightHand, knife); Ungrasp(LeftHand, knife)")
    refused = []
    for cmd in Plan.parse(text).commands:
        reason = model.check(state, cmd)
        try:
            step = engine.plan(world, cmd)
        except Refusal as exc:
            assert reason is not None and str(exc) == reason, cmd
            refused.append(str(cmd))
            continue
        assert reason is None, (cmd, reason)
        world = SimBackend().perform(engine, world, step).world
        state = model.apply(state, cmd)
        assert body_state(world) == state, cmd
    assert refused == ["Grasp_PrS(LeftHand, tofu)", "Grasp_PrS(RightHand, knife)", "Cut(tofu, knife)",
                       "Push(knife, tofu)", "Ungrasp(RightHand, knife)"]


def test_body_state_carries_what_stands_on_the_held_object(robot):
    """The executor's world tells the body model what an arm carries along (riders attached when
    its gripper closed), so its refusals are the body model's for riders too."""
    from reasoner.axioms.body import body_model
    from reasoner.observations import Command, Hand
    scene = plan_scene(["plate", "cup"], on=[("cup", "plate")])
    engine = Engine(robot, scene, load_motions())
    world = initial_world(scene)
    assert body_state(world).carries == ()
    grasp = Command.parse("Grasp_PoS(LeftHand, plate)")
    world = SimBackend().perform(engine, world, engine.plan(world, grasp)).world
    state = body_state(world)
    assert state.carries == ((Hand.LEFT, "cup"),) and state.carrier("cup") is Hand.LEFT
    assert state == body_model().apply(body_state(initial_world(scene)), grasp, riders=["cup"])
    take = Command.parse("Grasp_PrS(RightHand, cup)")
    reason = body_model().check(state, take)
    assert reason is not None
    with pytest.raises(Refusal) as err:
        engine.plan(world, take)
    assert str(err.value) == reason
