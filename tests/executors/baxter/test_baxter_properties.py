"""Random command sequences never corrupt the simulated world (hypothesis)."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from executors.baxter.backends import SimBackend
from executors.baxter.engine import Refusal
from executors.baxter.world import initial_world
from reasoner.observations import Command

OBJECTS = ["Knife", "Spoon", "Tofu", "Bowl", "Plate", "Nothing"]
GRASPS = ["PoS", "PoL", "PrS", "Rest"]
ACTIONS = ["Cut", "Stir", "Put", "Push", "Dance"]

command = st.one_of(
    st.builds(lambda g, h, o: Command.parse(f"Grasp_{g}({h}, {o})"), st.sampled_from(GRASPS),
              st.sampled_from(["LH", "RH"]), st.sampled_from(OBJECTS)),
    st.builds(lambda h, o: Command.parse(f"Ungrasp({h}, {o})"), st.sampled_from(["LH", "RH"]), st.sampled_from(OBJECTS)),
    st.builds(lambda a, t, p: Command.parse(f"{a}({t}, {p})"), st.sampled_from(ACTIONS),
              st.sampled_from(OBJECTS + ["LeftHand", "ThirdHand"]), st.sampled_from(OBJECTS)),
)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(command, min_size=1, max_size=4))
def test_random_plans_keep_the_world_consistent(engine, commands):
    world = initial_world(engine.scene)
    backend = SimBackend()
    for cmd in commands:
        try:
            step = engine.plan(world, cmd)
        except Refusal as exc:
            assert str(exc)            # a refusal always says why; the world is not touched
            continue
        world = backend.perform(engine, world, step).world
        holders = [h.obj for h in world.held.values()]
        assert len(holders) == len(set(holders))                       # never two grippers on one object
        for side, h in world.held.items():
            T = engine.robot.arm(side).fk(world.joints(side))[0]
            np.testing.assert_allclose(world.pose(h.obj), T @ h.G(), atol=1e-9)   # held objects move with the gripper
        for side in ("left", "right"):
            arm = engine.robot.arm(side)
            assert arm.within_limits(world.joints(side)).all()
