"""Feasibility for the planner: can this body do a command in this scene?

``Feasibility(scene).reachable(arm, object)`` solves IK for the object's pre-grasp and grasp
poses (cached per arm and object). Called with a ``Command`` it is the planner's hook
(``reasoner.axioms.plan(..., feasible=hook)``, consulted through the clingo ``@feasible``
function while grounding): a grasp is feasible when the commanded hand's arm reaches the
object and carries the effector its grasp type needs; an action ``A(tool, patient)`` when some
hand can do it (``use``). ``use(command, hand)`` (the planner's ``@feasible_use``, asked per
ground action and hand) plans the action's motion with the executor's own engine: the hand's
arm grasps the tool where the scene has it (with the grasp the planner gives a tool), then
moves it through the action's motion pattern around the patient — resting where the scene has
it, and lifted by the other arm's grasp (unless the body model wants the patient to rest) —
so the tool's reach is checked at every waypoint, not only above the patient. Each answer is
cached. The judgement is made at the scene's initial poses: where earlier commands of a plan
put things is not known here (the plan scene, ``scene.plan_scene``, keeps every object where
both arms reach it, so that is enough there).

The reasoner never imports this module: the caller passes the hook in (``mirror plan
--executor baxter`` and ``Mind.plan(executor="baxter")`` get it from ``BaxterExecutor.feasibility``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from reasoner.observations import HAND_ALIASES, Command, Hand, parse_hand

from . import ik
from .engine import Config, Engine, Refusal, arm_for, effector_for
from .model import NEUTRAL, SIDES, Robot, load_robot
from .motions import MotionLibrary, load_motions
from .scene import Scene, default_scene
from .world import initial_world


@dataclass
class Feasibility:
    scene: Scene = field(default_factory=default_scene)
    config: Config = field(default_factory=Config)
    robot: Robot = field(default_factory=load_robot)
    motions: MotionLibrary = field(default_factory=load_motions)
    _cache: dict = field(default_factory=dict, repr=False)
    threads: int = 1                              # torch threads while planning motions
    asked: int = field(default=0, repr=False)     # how many times use() was asked (cached or not)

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

    # ------------------------------------------------------------------ actions, per hand
    def _engine(self) -> Engine:
        if "engine" not in self._cache:
            self._cache["engine"] = Engine(self.robot, self.scene, self.motions, self.config)
        return self._cache["engine"]

    def _after(self, world, cmd: Command, key: tuple | None = None):
        """The world after ``cmd`` (None when the executor refuses it), cached under ``key``."""
        if key is not None and key in self._cache:
            return self._cache[key]
        engine = self._engine()
        try:
            step = engine.plan(world, cmd)
            out = engine.simulate(world, step)[0]
        except Refusal:
            out = None
        if key is not None:
            self._cache[key] = out
        return out

    def _can(self, world, cmd: Command) -> bool:
        """Whether the executor would do ``cmd`` in ``world`` (its motion planned and checked)."""
        try:
            self._engine().plan(world, cmd)
        except Refusal:
            return False
        return True

    def use(self, cmd: Command, hand: str | Hand) -> bool:
        """Whether ``cmd`` (an action A(tool, patient)) can be done with its tool in ``hand``."""
        import torch
        threads = torch.get_num_threads()
        torch.set_num_threads(self.threads)   # as the executor plans (its 'threads' option)
        try:
            return self._use(cmd, hand)
        finally:
            torch.set_num_threads(threads)

    def _use(self, cmd: Command, hand: str | Hand) -> bool:
        from reasoner.axioms.grasps import grasp_for
        hand = parse_hand(str(hand)) if not isinstance(hand, Hand) else hand
        if len(cmd.args) != 2 or any(self.scene.get(a) is None for a in cmd.args if a not in HAND_ALIASES):
            return False
        key = ("use", cmd.action.replace("_", "").lower(), cmd.args, hand)
        self.asked += 1
        if key in self._cache:
            return self._cache[key]
        engine = self._engine()
        tool, patient = cmd.args
        start = initial_world(self.scene)
        ok = False
        if tool in HAND_ALIASES:   # a bare hand: it does the motion itself
            ok = self._can(start, cmd)
        else:
            holding = self._after(start, Command(action="Grasp", args=(hand.value, tool), grasp=grasp_for(tool, True)),
                                  ("holding", hand, tool))
            if holding is not None:
                ok = self._can(holding, cmd)
                pinned = "patient_unheld" in engine.body.for_action(cmd.action).needs
                other = next(h for h in Hand if h is not hand)
                lifted = None if pinned or not ok else self._after(
                    holding, Command(action="Grasp", args=(other.value, patient), grasp=grasp_for(patient, False)),
                    ("lifted", hand, tool, patient))
                if lifted is not None:   # the other hand can hold the patient up: the tool must reach it there too
                    ok = self._can(lifted, cmd)
        self._cache[key] = ok
        return ok

    def __call__(self, cmd: Command) -> bool:
        """The planner's hook: is this command doable by this robot here (by some hand)?"""
        import torch
        threads = torch.get_num_threads()
        torch.set_num_threads(self.threads)
        try:
            return self._feasible(cmd)
        finally:
            torch.set_num_threads(threads)

    def _feasible(self, cmd: Command) -> bool:
        if cmd.action == "Grasp":
            side = arm_for(cmd.hand, self.config.mirror)
            return effector_for(cmd) in self.config.mounted(side) and self.reachable(side, cmd.args[1])
        if cmd.action == "Ungrasp":
            return self.scene.get(cmd.args[1]) is not None
        return any(self.use(cmd, h) for h in Hand)
