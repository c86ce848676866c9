"""The ros backend against a recording double of the Baxter SDK (baxter_interface)."""
import types

import numpy as np
import pytest

from executors.baxter.backends import RosBackend
from executors.baxter.executor import BaxterExecutor
from executors.baxter.model import NEUTRAL, load_robot
from reasoner.errors import ExecutionError
from reasoner.observations import Plan

JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")


def recording_sdk(gripper_types=None, lag=0.0):
    """A stand-in for baxter_interface: a kinematic robot that records every call in order."""
    calls = []
    robot = load_robot()
    state = {side: dict(zip([f"{side}_{j}" for j in JOINTS], NEUTRAL)) for side in ("left", "right")}
    types_ = {"left": "suction", "right": "electric", **(gripper_types or {})}

    class RobotEnable:
        def enable(self):
            calls.append(("enable",))

    class Limb:
        def __init__(self, side):
            self.side = side
            calls.append(("Limb", side))

        def joint_names(self):
            return [f"{self.side}_{j}" for j in JOINTS]

        def joint_angles(self):
            return dict(state[self.side])

        def set_joint_position_speed(self, speed):
            assert 0.0 <= speed <= 1.0
            calls.append(("speed", self.side, speed))

        def set_joint_positions(self, positions):
            assert set(positions) == set(self.joint_names())
            state[self.side].update(positions)
            calls.append(("set", self.side))

        def move_to_joint_positions(self, positions, timeout=15.0, threshold=0.008726646):
            assert set(positions) == set(self.joint_names()) and timeout > 0 and threshold > 0
            state[self.side].update({k: v + lag for k, v in positions.items()})
            calls.append(("move", self.side))

        def endpoint_pose(self):
            q = np.array([state[self.side][n] for n in self.joint_names()])
            T = robot.arm(self.side).fk(q)[0]
            return {"position": tuple(T[:3, 3]), "orientation": (0.0, 0.0, 0.0, 1.0)}

    class Gripper:
        def __init__(self, side):
            self.side = side
            calls.append(("Gripper", side))

        def type(self):
            return types_[self.side]

        def close(self):
            calls.append(("close", self.side))

        def open(self):
            calls.append(("open", self.side))

    sdk = types.SimpleNamespace(RobotEnable=RobotEnable, Limb=Limb, Gripper=Gripper)
    return sdk, calls


def _compress(calls):
    out = []
    for c in calls:
        if not out or out[-1] != c:
            out.append(c)
    return out


def test_calls_and_their_order():
    sdk, calls = recording_sdk()
    plan = Plan.parse("Grasp_PoS(LH, Knife); Grasp_PrS(RH, Tofu); Cut(Knife, Tofu); Ungrasp(RH, Tofu)")
    report = BaxterExecutor().execute(plan, backend="ros", sdk=sdk, realtime=False)
    assert report.success, report.commands
    assert calls[0] == ("enable",)
    seq = _compress(calls)
    # set-up, then the left grasp: stream, settle at the grasp pose, close, stream the lift, settle
    assert seq[:3] == [("enable",), ("Limb", "left"), ("Limb", "right")]
    motion = [c for c in seq if c[0] in ("set", "move", "close", "open")]
    assert motion == [("set", "left"), ("move", "left"), ("close", "left"), ("set", "left"), ("move", "left"),
                      ("set", "right"), ("move", "right"), ("close", "right"), ("set", "right"), ("move", "right"),
                      ("set", "left"), ("move", "left"),
                      ("set", "right"), ("move", "right"), ("open", "right"), ("set", "right"), ("move", "right")]
    assert all(c.position_error_m < 1e-3 for c in report.commands)


def test_wrong_gripper_type_is_refused_before_moving():
    sdk, calls = recording_sdk(gripper_types={"left": "electric"})
    report = BaxterExecutor().execute(Plan.parse("Grasp_PoS(LH, Knife)"), backend="ros", sdk=sdk, realtime=False)
    assert not report.success and "'electric'" in report.commands[0].reason
    assert not [c for c in calls if c[0] in ("set", "move", "close")]


def test_an_arm_that_stops_short_is_a_failure():
    sdk, _ = recording_sdk(lag=0.2)
    report = BaxterExecutor().execute(Plan.parse("Grasp_PoS(LH, Knife)"), backend="ros", sdk=sdk, realtime=False)
    assert not report.success and "short of its goal" in report.commands[0].reason


def test_without_the_sdk_ros_is_a_clear_error():
    pytest.importorskip("torch")
    try:
        import baxter_interface  # noqa: F401
        pytest.skip("the real SDK is installed")
    except ImportError:
        pass
    with pytest.raises(ExecutionError, match="baxter_interface"):
        RosBackend()
