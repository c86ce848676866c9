"""Where planned motion happens: ``sim`` (kinematic simulation, the default) or ``ros`` (a real
Baxter through the SDK conventions of BAXTER.md, used only when ``baxter_interface`` imports).

Both receive a fully planned and checked ``Step``; both return an ``Outcome`` with the world
after the step, the samples, the duration and the final end-effector position error.
"""
from __future__ import annotations

import importlib
import time
from dataclasses import dataclass, field

import numpy as np

from reasoner.errors import ExecutionError

from .engine import Engine, Step
from .world import World

GRIPPER_TYPE = {"parallel": "electric", "vacuum": "suction"}
# What the gripper does for the body model's effect of a command (reasoner/axioms/body.toml):
# a grasp that takes the object closes it, ungrasp opens it; a rest grasp (the open hand) and
# every action leave it as it is.
GRIPPER_ACTION = {"take": "close", "let_go": "open"}


@dataclass(frozen=True, eq=False)
class Outcome:
    success: bool
    world: World | None
    samples: list = field(default_factory=list)
    duration: float = 0.0
    position_error: float | None = None
    reason: str | None = None


class SimBackend:
    """Integrates the trajectory at the step's time resolution; the world follows exactly."""
    name = "sim"

    def perform(self, engine: Engine, world: World, step: Step) -> Outcome:
        new, samples = engine.simulate(world, step)
        q_end = new.joints(step.side)
        T = engine.robot.arm(step.side).fk(q_end)[0]
        err = float(np.linalg.norm(T[:3, 3] - step.targets[-1][:3, 3]))
        return Outcome(True, new, samples, step.traj.duration, err)


class RosBackend:
    """Streams each trajectory to ``Limb.set_joint_positions`` at its sample rate, settles with
    ``move_to_joint_positions``, and drives ``Gripper.close``/``open`` at the grasp and release
    via points. The world model follows the measured final joints.

    ``sdk`` is the ``baxter_interface`` module (imported when None); tests pass a recording
    double. ``realtime`` paces the stream with ``time.sleep``.
    """
    name = "ros"

    def __init__(self, sdk=None, *, realtime: bool = True, threshold: float = 0.008726646, timeout: float = 15.0):
        if sdk is None:
            try:
                sdk = importlib.import_module("baxter_interface")
            except ImportError:
                raise ExecutionError("backend 'ros' needs the Baxter SDK (baxter_interface), which does not "
                                     "import here; use backend=sim") from None
        self.sdk = sdk
        self.realtime = realtime
        self.threshold = threshold
        self.timeout = timeout
        sdk.RobotEnable().enable()
        self.limbs = {side: sdk.Limb(side) for side in ("left", "right")}
        self.grippers = {side: sdk.Gripper(side) for side in ("left", "right")}
        for limb in self.limbs.values():
            limb.set_joint_position_speed(0.3)

    def _names(self, side: str) -> list[str]:
        return list(self.limbs[side].joint_names())

    def perform(self, engine: Engine, world: World, step: Step) -> Outcome:
        side = step.side
        limb, gripper = self.limbs[side], self.grippers[side]
        want = GRIPPER_ACTION.get(step.does) if step.effector in GRIPPER_TYPE else None
        at = [v for v, k, _ in step.events if k == want]
        if want and not at:
            return Outcome(False, None, reason=f"the body model says the {side} gripper must {want} here, "
                                               f"but the motion has no {want} point")
        if want:
            have = gripper.type()
            if have != GRIPPER_TYPE[step.effector]:
                return Outcome(False, None, reason=f"the {side} gripper is {have!r}; a {step.effector} "
                                                   f"grasp needs {GRIPPER_TYPE[step.effector]!r}")
        names = self._names(side)
        traj = step.traj
        actions = {traj.via_index[at[0]]: want} if want else {}
        start = time.monotonic()
        for k in range(1, len(traj.t)):
            limb.set_joint_positions(dict(zip(names, (float(x) for x in traj.q[k]))))
            if self.realtime:
                time.sleep(float(traj.t[k] - traj.t[k - 1]))
            if k in actions:
                limb.move_to_joint_positions(dict(zip(names, (float(x) for x in traj.q[k]))),
                                             timeout=self.timeout, threshold=self.threshold)
                (gripper.close if actions[k] == "close" else gripper.open)()
        final = dict(zip(names, (float(x) for x in traj.q[-1])))
        limb.move_to_joint_positions(final, timeout=self.timeout, threshold=self.threshold)
        measured = limb.joint_angles()
        q_end = np.array([measured[n] for n in names])
        pos = np.array(limb.endpoint_pose()["position"], dtype=float)
        err = float(np.linalg.norm(pos - step.targets[-1][:3, 3]))
        new, samples = engine.simulate(world, step, q_final=q_end)
        duration = time.monotonic() - start if self.realtime else step.traj.duration
        if np.max(np.abs(q_end - traj.q[-1])) > 10 * self.threshold:
            return Outcome(False, new, samples, duration, err,
                           reason=f"the {side} arm stopped {np.max(np.abs(q_end - traj.q[-1])):.3f} rad short of its goal")
        return Outcome(True, new, samples, duration, err)


def make_backend(name: str, **kw):
    if name == "sim":
        return SimBackend()
    if name == "ros":
        return RosBackend(**kw)
    raise ExecutionError(f"unknown backend {name!r} (known: sim, ros)")
