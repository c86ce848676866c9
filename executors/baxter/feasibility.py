"""Feasibility for the planner: can this body do a command in this scene?

``Feasibility(scene)`` is the planner's hook (``reasoner.axioms.plan(..., feasible=hook)``,
consulted through the clingo ``@feasible`` and ``@feasible_use`` functions while grounding).
It asks the executor's own engine what each command needs of an arm — the gripper-tip poses
of a grasp (``Engine.grasp_targets``: the effector mounted, the object not too wide for it,
the body model's preconditions) and of an action's motion around its patient
(``Engine.action_targets``: the held tool's working point through the motion pattern) — and
whether the arm reaches every one of those poses without touching the table (batched IK, the
same admissibility check the executor uses).

- A grasp is feasible when the commanded hand's arm reaches the object's pre-grasp, grasp and
  lift poses.
- ``use(command, hand)``, an action ``A(tool, patient)`` with the tool in ``hand``: the hand's
  arm grasps the tool where the scene has it (with the grasp the planner gives a tool), then
  moves it through the action's motion around the patient — resting where the scene has it,
  and, unless the body model wants the patient to rest, also lifted by the other arm's grasp
  (when that arm can grasp it) — so the tool's reach is checked at every waypoint, not only
  above the patient. A command ``A(tool, x)`` is feasible when some hand can do it.

Fast by construction: every IK answer is cached per (arm, pose); every object's grasp poses
are solved once, for both arms in one batch each, on first use; and the first question about
an action with a tool solves its waypoints around *every* patient of the scene, for both
hands and both patient poses, in one batch per arm, so the planner's later questions about
that tool are look-ups. The judgement is per waypoint, from the scene's initial poses: the
executor also plans the joint path between waypoints (and draws other IK starts when it meets
the table), and where earlier commands of a plan put things is not known here (the plan
scene, ``scene.plan_scene``, keeps every object in the band where both arms work).

The reasoner never imports this module: the caller passes the hook in (``mirror plan
--executor baxter`` and ``Mind.plan(executor="baxter")`` get it from ``BaxterExecutor.feasibility``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from reasoner.observations import HAND_ALIASES, Command, Hand, parse_hand

from . import ik
from .engine import Config, Engine, Refusal, arm_for
from .model import NEUTRAL, SIDES, Robot, load_robot
from .motions import MotionLibrary, load_motions
from .scene import Scene, default_scene
from .world import Hold, World, grip_tuple, initial_world, with_pose

QUICK_ITERATIONS = 12   # IK iterations of the first, batched pass over new poses


def _pose_key(T: np.ndarray) -> bytes:
    """A pose's cache key: its rotation and position rounded to 1e-6."""
    return np.round(np.asarray(T, dtype=float)[:3, :4], 6).tobytes()


@dataclass
class Feasibility:
    scene: Scene = field(default_factory=default_scene)
    config: Config = field(default_factory=Config)
    robot: Robot = field(default_factory=load_robot)
    motions: MotionLibrary = field(default_factory=load_motions)
    _cache: dict = field(default_factory=dict, repr=False)   # answers: grasps, uses, worlds
    _ik: dict = field(default_factory=dict, repr=False)      # (side, pose key) -> (reached, q)
    threads: int = 1                              # torch threads while solving IK
    asked: int = field(default=0, repr=False)     # how many times use() was asked (cached or not)
    solved: int = field(default=0, repr=False)    # how many poses IK was run on (each once)

    def _side(self, arm: str) -> str:
        if arm in SIDES:
            return arm
        if arm in HAND_ALIASES or arm.lower() in ("left_hand", "right_hand"):
            name = {"left_hand": "LeftHand", "right_hand": "RightHand"}.get(arm.lower(), arm)
            return arm_for(parse_hand(name), self.config.mirror)
        raise ValueError(f"unknown arm {arm!r} (left, right, LeftHand, RightHand)")

    def _engine(self) -> Engine:
        if "engine" not in self._cache:
            self._cache["engine"] = Engine(self.robot, self.scene, self.motions, self.config)
        return self._cache["engine"]

    def _threads(self):
        import torch
        old = torch.get_num_threads()
        torch.set_num_threads(self.threads)   # as the executor plans (its 'threads' option)
        return lambda: torch.set_num_threads(old)

    # ------------------------------------------------------------------ IK, per (arm, pose)
    def _run_ik(self, side: str, keyed: dict, quick: bool) -> None:
        """Solve the poses ``keyed`` (key -> pose) of ``side`` in one batch and cache the answers:
        ``quick``, a short pass with half the starts (most reachable poses converge in under 10
        iterations) whose misses stay undecided; else the executor's count of starts and
        iterations (without its second round for near misses), whose answers are final."""
        if not keyed:
            return
        res = ik.solve(self.robot.arm(side), np.stack(list(keyed.values())), np.array(NEUTRAL),
                       retries=max(1, self.config.retries // 2) if quick else self.config.retries,
                       rng=self.config.seed, continuous=False, admissible=self._engine().clear_of_table(side),
                       rescue=False, **({"max_iterations": QUICK_ITERATIONS} if quick else {}))
        for k, ok, q in zip(keyed, res.ok, res.q):
            self._ik[k] = (bool(ok), q, bool(ok) or not quick)
        self.solved += len(keyed)

    def _status(self, side: str, poses) -> list:
        """Per pose: True / False (decided) or None (missed by the quick pass, not solved in full
        yet); poses never seen get the quick pass, in one batch."""
        keys = [(side, _pose_key(T)) for T in poses]
        self._run_ik(side, {k: T for k, T in zip(keys, poses) if k not in self._ik}, quick=True)
        return [self._ik[k][0] if self._ik[k][2] else None for k in keys]

    def solve(self, side: str, poses) -> tuple[np.ndarray, np.ndarray]:
        """(reached (N,), joints (N,7)) for gripper-tip poses (N,4,4) of ``side``, each pose
        solved once (cached per arm and pose), the new ones of a call batched."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        self._status(side, poses)
        keys = [(side, _pose_key(T)) for T in poses]
        self._run_ik(side, {k: T for k, T in zip(keys, poses) if not self._ik[k][2]}, quick=False)
        return (np.array([self._ik[k][0] for k in keys], dtype=bool),
                np.array([self._ik[k][1] for k in keys]).reshape(-1, 7))

    def _reach_all(self, side: str, groups: list) -> list[bool]:
        """For several target sets of one arm, whether each is reached in full. One quick batch
        for all their poses; then, in rounds, one undecided pose per undecided set is solved in
        full (a set falls with its first unreachable pose, so most of an infeasible set's poses
        are never solved in full)."""
        groups = [np.asarray(g, dtype=float).reshape(-1, 4, 4) for g in groups]
        if not groups:
            return []
        self._status(side, np.concatenate(groups))
        keys = [[(side, _pose_key(T)) for T in g] for g in groups]
        answer: list = [None] * len(groups)
        while True:
            todo = {}
            for i, ks in enumerate(keys):
                if answer[i] is not None:
                    continue
                states = [self._ik[k][0] if self._ik[k][2] else None for k in ks]
                if False in states:
                    answer[i] = False
                elif None not in states:
                    answer[i] = True
                else:
                    j = states.index(None)
                    todo[ks[j]] = groups[i][j]
            if not todo:
                return [bool(a) for a in answer]
            self._run_ik(side, todo, quick=False)

    # ------------------------------------------------------------------ grasps
    def _grasp_targets(self, side: str, obj: str, tool: bool):
        """(targets, effector) of grasping ``obj`` with ``side`` from the start (the planner's
        grasp: a tool's or a patient's), or None when the engine refuses it."""
        from reasoner.axioms.grasps import grasp_for
        key = ("grasp", side, obj.lower(), tool)
        if key not in self._cache:
            hand = next(h for h in Hand if arm_for(h, self.config.mirror) == side)
            cmd = Command(action="Grasp", args=(hand.value, obj), grasp=grasp_for(obj, tool))
            try:
                _, targets, _, effector = self._engine().grasp_targets(initial_world(self.scene), cmd)
                self._cache[key] = (targets, effector)
            except Refusal:
                self._cache[key] = None
        return self._cache[key]

    def _all_grasps(self) -> None:
        """Solve every object's grasp poses for both arms once (one batch per arm)."""
        if "grasps" in self._cache:
            return
        for side in SIDES:
            sets = [g[0] for o in self.scene.objects for tool in (False, True)
                    if (g := self._grasp_targets(side, o.name, tool)) is not None]
            self._reach_all(side, sets)
        self._cache["grasps"] = True

    def reachable(self, arm: str, obj: str) -> bool:
        """Whether ``arm`` (left/right or a hand name) reaches ``obj``'s pre-grasp and grasp poses."""
        side = self._side(arm)
        o = self.scene.get(obj)
        if o is None:
            return False
        G = o.grasp_pose()
        pre = G.copy()
        pre[2, 3] += self.config.lift
        return bool(self.solve(side, np.stack([pre, G]))[0].all())

    def can_grasp(self, side: str, obj: str, tool: bool) -> bool:
        """Whether ``side`` can grasp ``obj`` from the start as the planner would (as a tool or not)."""
        self._all_grasps()
        g = self._grasp_targets(side, obj, tool)
        return g is not None and self._reach_all(side, [g[0]])[0]

    def _holding(self, world: World, side: str, obj: str, tool: bool) -> World:
        """``world`` after ``side`` grasped ``obj`` and lifted it (the grasp's last pose)."""
        targets, effector = self._grasp_targets(side, obj, tool)
        name = self.scene.get(obj).name
        _, q = self.solve(side, targets[-1:])
        G = targets[1] if len(targets) > 2 else targets[-1]
        grip = np.linalg.inv(G) @ world.pose(name)
        tip = self.robot.arm(side).fk(q[0])[0]
        w = replace(world, q={**world.q, side: tuple(float(v) for v in q[0])},
                    held={**world.held, side: Hold(name, effector, grip_tuple(grip))})
        return with_pose(w, name, tip @ grip)

    # ------------------------------------------------------------------ actions, per hand
    def _prepare(self, action: str, tool: str, patients) -> None:
        """Answer ``use`` for ``action`` with ``tool`` around each of ``patients``, for both
        hands, at once: the waypoints of all of them go to IK in one batch per arm."""
        engine = self._engine()
        start = initial_world(self.scene)
        fold = action.replace("_", "").lower()
        pending: dict[str, list] = {s: [] for s in SIDES}   # side -> [(key, [target sets])]
        for hand in Hand:
            side = arm_for(hand, self.config.mirror)
            other = next(s for s in SIDES if s != side)
            key = ("holding", side, tool.lower())
            if key not in self._cache:
                self._cache[key] = self._holding(start, side, tool, True) if self.can_grasp(side, tool, True) else None
            holding = self._cache[key]
            for patient in (self.scene.get(p) for p in patients):
                if patient.name.lower() == tool.lower():
                    continue
                key = ("use", fold, (tool.lower(), patient.name.lower()), hand)
                if holding is None:
                    self._cache[key] = False
                    continue
                cmd = Command(action=action, args=(self.scene.get(tool).name, patient.name))
                sets = []
                try:
                    sets.append(engine.action_targets(holding, cmd)[1])
                    pinned = "patient_unheld" in engine.body.for_action(action).needs
                    held = self._grasp_targets(other, patient.name, False)
                    if not pinned and held is not None and held[1] != "open" and self.can_grasp(other, patient.name, False):
                        lifted = self._holding(holding, other, patient.name, False)
                        sets.append(engine.action_targets(lifted, cmd)[1])   # the other arm holds it up
                except Refusal:
                    self._cache[key] = False
                    continue
                pending[side].append((key, sets))
        for side, items in pending.items():
            flat = [s for _, sets in items for s in sets]
            answers = iter(self._reach_all(side, flat))
            for key, sets in items:
                mine = [next(answers) for _ in sets]   # every answer taken, in order
                self._cache[key] = all(mine)

    def use(self, cmd: Command, hand: str | Hand) -> bool:
        """Whether ``cmd`` (an action A(tool, patient)) can be done with its tool in ``hand``."""
        restore = self._threads()
        try:
            return self._use(cmd, hand)
        finally:
            restore()

    def _use(self, cmd: Command, hand: str | Hand) -> bool:
        hand = parse_hand(str(hand)) if not isinstance(hand, Hand) else hand
        self.asked += 1
        if len(cmd.args) != 2 or any(self.scene.get(a) is None for a in cmd.args if a not in HAND_ALIASES):
            return False
        tool, patient = cmd.args
        fold = cmd.action.replace("_", "").lower()
        if tool in HAND_ALIASES:   # a bare hand: it does the motion itself, from the start
            key = ("use", fold, (tool, patient.lower()), hand)
            if key not in self._cache:
                try:
                    side, targets, _, _, _ = self._engine().action_targets(initial_world(self.scene), cmd)
                    self._cache[key] = self._reach_all(side, [targets])[0]
                except Refusal:
                    self._cache[key] = False
            return self._cache[key]
        if tool.lower() == patient.lower():
            return False
        key = ("use", fold, (tool.lower(), patient.lower()), hand)
        if key not in self._cache:
            self._prepare(cmd.action, tool, [o.name for o in self.scene.objects])
        return self._cache[key]

    def __call__(self, cmd: Command) -> bool:
        """The planner's hook: is this command doable by this robot here (by some hand)?"""
        restore = self._threads()
        try:
            return self._feasible(cmd)
        finally:
            restore()

    def _feasible(self, cmd: Command) -> bool:
        if cmd.action == "Grasp":
            obj = self.scene.get(cmd.args[1])
            if obj is None:
                return False
            self._all_grasps()
            side = arm_for(cmd.hand, self.config.mirror)
            try:
                _, targets, _, _ = self._engine().grasp_targets(initial_world(self.scene), cmd)
            except Refusal:
                return False
            return self._reach_all(side, [targets])[0]
        if cmd.action == "Ungrasp":
            return self.scene.get(cmd.args[1]) is not None
        return any(self.use(cmd, h) for h in Hand)
