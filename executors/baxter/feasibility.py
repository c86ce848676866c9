"""Feasibility for the planner: can this body do a command in this scene?

``Feasibility(scene).reachable(arm, object)`` solves IK for the object's pre-grasp and grasp
poses (cached per arm and object). Called with a ``Command`` it is the planner's hook
(``reasoner.axioms.plan(..., feasible=hook)``, consulted through the clingo ``@feasible``
function while grounding): a grasp is feasible when the commanded hand's arm reaches the
object and carries the effector its grasp type needs; an action when some arm reaches above
its patient. The reasoner never imports this module: the caller passes the hook in.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from reasoner.observations import HAND_ALIASES, Command, parse_hand

from . import ik
from .engine import Config, arm_for, effector_for
from .model import NEUTRAL, SIDES, Robot, load_robot
from .scene import Scene, default_scene


@dataclass
class Feasibility:
    scene: Scene = field(default_factory=default_scene)
    config: Config = field(default_factory=Config)
    robot: Robot = field(default_factory=load_robot)
    _cache: dict = field(default_factory=dict, repr=False)

    def _side(self, arm: str) -> str:
        if arm in SIDES:
            return arm
        if arm in HAND_ALIASES or arm.lower() in ("left_hand", "right_hand"):
            name = {"left_hand": "LeftHand", "right_hand": "RightHand"}.get(arm.lower(), arm)
            return arm_for(parse_hand(name), self.config.mirror)
        raise ValueError(f"unknown arm {arm!r} (left, right, LeftHand, RightHand)")

    def _reach(self, side: str, key: tuple, poses: np.ndarray) -> bool:
        if key not in self._cache:
            res = ik.solve(self.robot.arm(side), poses, np.array(NEUTRAL), retries=self.config.retries,
                           rng=self.config.seed, continuous=False)
            self._cache[key] = bool(res.ok.all())
        return self._cache[key]

    def reachable(self, arm: str, obj: str) -> bool:
        """Whether ``arm`` (left/right or a hand name) reaches ``obj``'s pre-grasp and grasp poses."""
        side = self._side(arm)
        o = self.scene.get(obj)
        if o is None:
            return False
        G = o.grasp_pose()
        pre = G.copy()
        pre[2, 3] += self.config.lift
        return self._reach(side, (side, "grasp", o.name), np.stack([pre, G]))

    def above(self, side: str, obj: str, height: float = 0.10) -> bool:
        """Whether ``side`` reaches a top-down pose ``height`` above ``obj``'s top centre."""
        o = self.scene.get(obj)
        if o is None:
            return False
        T = o.grasp_pose()
        T[:3, 3] = np.array(o.position) + np.array([0.0, 0.0, o.size[2] / 2 + height])
        return self._reach(side, (side, "above", o.name, height), T[None])

    def __call__(self, cmd: Command) -> bool:
        """The planner's hook: is this command doable by this robot here?"""
        if cmd.action == "Grasp":
            side = arm_for(cmd.hand, self.config.mirror)
            return effector_for(cmd) in self.config.mounted(side) and self.reachable(side, cmd.args[1])
        if cmd.action == "Ungrasp":
            return self.scene.get(cmd.args[1]) is not None
        if len(cmd.args) != 2 or self.scene.get(cmd.args[1]) is None:
            return False
        return any(self.above(side, cmd.args[1]) for side in SIDES)
