"""From commands to arm motion: effector choice, waypoints, batched IK, trajectories, and the
kinematic simulation of what the motion does to the objects.

Each command is planned in full (every waypoint solved, the whole trajectory checked) before
anything moves; a refused command leaves the world exactly as it was and the report says why.
Later commands are still attempted against that unchanged world (so a command that depends on
a failed one fails with its own reason), unless ``stop_on_failure`` is set, in which case they
are reported as not attempted.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

import numpy as np

from reasoner.axioms.body import BodyModel, BodyState, body_model
from reasoner.observations import (
    HAND_ALIASES,
    Command,
    CommandResult,
    GraspClass,
    Hand,
    grasp_class,
)
from reasoner.plugins import command_problem

from . import ik
from .model import SIDES, Arm, Robot
from .motions import MotionLibrary, expand, flatten_steps
from .scene import Scene, pose_matrix, top_down
from .trajectory import Trajectory, min_jerk
from .world import Hold, World, grip_tuple, settled_pose, stacked_on, with_pose

IK_ATTEMPTS = 3   # draws of IK starts (seed, seed + 1, ...) before a colliding joint path is a refusal
EFFECTOR = {GraspClass.POWER: "vacuum", GraspClass.PRECISION: "parallel", GraspClass.REST: "open"}
_HANDLIKE = re.compile(r"^[A-Z][A-Za-z]*Hand$")


@dataclass(frozen=True)
class Config:
    """Executor settings (documented in the executor's docstring)."""
    mirror: bool = False                      # robot faces the human: LeftHand -> right arm
    grippers: tuple = (("left", ("parallel", "vacuum")), ("right", ("parallel", "vacuum")))
    speed: float = 0.5                        # fraction of each joint's velocity limit
    dt: float = 0.02                          # s, simulation step
    retries: int = 12                         # IK starts per waypoint
    lift: float = 0.10                        # m, pre-grasp height and lift after a grasp
    max_opening: float = 0.10                 # m, widest object the parallel gripper closes on
    clearance: float = 0.0                    # m, kept between arm spheres and the table top
    self_collision: bool = False              # also refuse motions whose spheres meet the other arm's
    stop_on_failure: bool = False
    seed: int = 0

    def mounted(self, side: str) -> tuple[str, ...]:
        return dict(self.grippers)[side] + ("open",)


class Refusal(Exception):
    """A command that cannot be done; the message is the report's reason."""


@dataclass(frozen=True)
class Sample:
    t: float
    q: dict            # side -> 7 joint angles
    tips: dict         # side -> tip position (3,)
    objects: dict      # held or carried object -> position (3,)


@dataclass(frozen=True, eq=False)
class Step:
    """One command's motion: the arm, its trajectory, and events at via points."""
    side: str
    targets: np.ndarray               # (N,4,4) tip poses of the via points after the start
    traj: Trajectory
    events: tuple                     # (via index (1-based in traj.via_index), kind, object)
    effector: str
    pos_err: float
    consequence: str | None = None
    does: str | None = None           # the body model's effect on the hand: take, rest, let_go or None


def arm_for(hand: Hand, mirror: bool) -> str:
    side = "left" if hand is Hand.LEFT else "right"
    return {"left": "right", "right": "left"}[side] if mirror else side


def hand_for(side: str, mirror: bool) -> Hand:
    """The hand whose commands an arm performs (the inverse of ``arm_for``)."""
    return next(h for h in Hand if arm_for(h, mirror) == side)


def body_state(world: World, mirror: bool = False) -> BodyState:
    """What the hands have in an executor world, as the body model (``body.toml``) sees it:
    what each gripper holds, what each open hand rests on, and what each arm carries along
    with what it holds (what stood on or in it when the gripper closed, what its tool picked up)."""
    return BodyState.of({hand_for(s, mirror): h.obj for s, h in world.held.items()},
                        {hand_for(s, mirror): o for s, o in world.resting.items()},
                        {hand_for(s, mirror): [o for o, _ in items] for s, items in world.attached.items() if items})


def effector_for(cmd: Command) -> str:
    """SPEC §1: power grasps use the vacuum gripper, precision the parallel one, rest the open hand."""
    return EFFECTOR[grasp_class(cmd.grasp)]


def _raised(T: np.ndarray, dz: float) -> np.ndarray:
    out = T.copy()
    out[2, 3] += dz
    return out


def _rot(axis: str, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    R = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
         "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]
    T = np.eye(4)
    T[:3, :3] = R
    return T


@dataclass
class Engine:
    robot: Robot
    scene: Scene
    motions: MotionLibrary
    config: Config = field(default_factory=Config)
    body: BodyModel = field(default_factory=body_model)   # what a command needs of the hands and does to them

    # ------------------------------------------------------------------ planning one command

    def _object(self, name: str, world: World):
        obj = self.scene.get(name)
        if obj is None:
            raise Refusal(f"unknown object {name!r} (the scene has: {', '.join(sorted(self.scene.names))})")
        return obj

    def plan(self, world: World, cmd: Command) -> Step:
        if cmd.action == "Grasp":
            step = self._plan_grasp(world, cmd)
        elif cmd.action == "Ungrasp":
            step = self._plan_ungrasp(world, cmd)
        else:
            step = self._plan_action(world, cmd)
        return replace(step, does=self.body.effect(cmd))

    def _body_check(self, world: World, cmd: Command) -> None:
        """Refuse what the body model says the hands cannot do now (the planner's preconditions)."""
        reason = self.body.check(body_state(world, self.config.mirror), cmd)
        if reason:
            raise Refusal(reason)

    def _plan_grasp(self, world: World, cmd: Command) -> Step:
        side, targets, events, effector = self.grasp_targets(world, cmd)
        return self._solve(world, side, targets, events, effector)

    def grasp_targets(self, world: World, cmd: Command):
        """What a grasp asks of the arm in ``world``, before any IK: (side, gripper-tip targets
        (N,4,4), events, effector); a ``Refusal`` when the body, the gripper or the scene rule it out."""
        side = arm_for(cmd.hand, self.config.mirror)
        obj = self._object(cmd.args[1], world)
        effector = effector_for(cmd)
        if effector not in self.config.mounted(side):
            raise Refusal(f"the {side} arm carries no {effector} gripper (mounted: "
                          f"{', '.join(self.config.mounted(side))}); {cmd.grasp.code} needs one")
        self._body_check(world, cmd)
        holder = world.holder(obj.name)
        if holder is not None:   # carried by the other arm's tool: not a hand's, but not free either
            raise Refusal(f"{obj.name} is carried by the {holder} arm's tool: two grippers on one object")
        if effector == "parallel":
            width = obj.width_at_grasp()
            if width > self.config.max_opening:
                raise Refusal(f"{obj.name} is {width:.3f} m wide at its grasp frame; the parallel "
                              f"gripper opens to {self.config.max_opening:.3f} m")
        G = obj.grasp_pose(world.pose(obj.name))
        lift = self.config.lift
        if effector == "open":
            targets = [_raised(G, lift), _raised(G, 0.01)]
            events = ((2, "rest_on", obj.name),)
        else:
            targets = [_raised(G, lift), G, _raised(G, lift)]
            events = ((2, "close", obj.name),)
        return side, np.asarray(targets), events, effector

    def _plan_ungrasp(self, world: World, cmd: Command) -> Step:
        side = arm_for(cmd.hand, self.config.mirror)
        name = self._object(cmd.args[1], world).name
        self._body_check(world, cmd)
        tip = self.robot.arm(side).fk(world.joints(side))[0]
        if world.resting.get(side) == name:
            return self._solve(world, side, [_raised(tip, self.config.lift)], ((1, "rest_off", name),), "open")
        hold = world.held[side]
        T_obj = tip @ hold.G()
        rest = settled_pose(self.scene, world, hold.obj, T_obj)
        if rest is None:
            raise Refusal(f"{hold.obj} is not over the table: letting go would drop it")
        down = tip.copy()
        down[2, 3] += rest[2, 3] - T_obj[2, 3] + 0.005
        targets = [down, _raised(down, self.config.lift)]
        return self._solve(world, side, targets, ((1, "open", hold.obj),), hold.effector)

    def _tool(self, world: World, name: str):
        """(side, held object or None) for an action's first argument."""
        if name in HAND_ALIASES:
            return arm_for(HAND_ALIASES[name], self.config.mirror), None
        obj = self._object(name, world)
        side = next(side for side, h in world.held.items() if h.obj == obj.name)   # the body check passed
        return side, obj

    def _plan_action(self, world: World, cmd: Command) -> Step:
        side, targets, events, effector, consequence = self.action_targets(world, cmd)
        return self._solve(world, side, targets, events, effector, consequence)

    def action_targets(self, world: World, cmd: Command):
        """What an action ``A(tool, patient)`` asks of the arm in ``world``, before any IK:
        (side, gripper-tip targets (N,4,4), events, effector, consequence); a ``Refusal`` when
        the body or the scene rules it out."""
        motion = self.motions.get(cmd.action)
        if motion is None:
            raise Refusal(f"no motion pattern for action {cmd.action!r} (known: {', '.join(self.motions.actions)})")
        problem = command_problem(cmd)
        if problem:
            raise Refusal(problem)
        if cmd.args[0] not in HAND_ALIASES:
            if _HANDLIKE.match(cmd.args[0]):
                raise Refusal(f"Baxter has two arms (LeftHand, RightHand); {cmd.args[0]!r} would be a third")
            self._object(cmd.args[0], world)
        patient = self._object(cmd.args[1], world)
        self._body_check(world, cmd)
        side, tool = self._tool(world, cmd.args[0])
        if tool is not None and tool.name == patient.name:
            raise Refusal(f"{cmd.action}: the tool and the patient are the same object ({tool.name})")
        pholder = world.holder(patient.name)
        if pholder == side:
            raise Refusal(f"{patient.name} is held by the {side} arm, which also moves the tool")
        attaches = any(s.get("event") == "attach" for s in flatten_steps(motion.steps))
        if attaches and pholder is not None:
            raise Refusal(f"{cmd.action} would take {patient.name} out of the {pholder} arm's gripper")
        arm = self.robot.arm(side)
        tip = arm.fk(world.joints(side))[0]
        if tool is None:
            P = world.pose(patient.name)
            heading = math.atan2(P[1, 3], P[0, 3])   # a bare hand pushes away from the robot
            ref = tip[:3, 3]
            tip_now = top_down(ref, heading)           # and works pointing down
        else:
            T_obj = tip @ world.held[side].G()
            heading = math.atan2(T_obj[1, 0], T_obj[0, 0])
            if motion.point == "working" and tool.working_point is not None:
                local = np.array(tool.working_point)
            elif motion.point == "bottom":
                local = np.array([0.0, 0.0, -tool.size[2] / 2])
            else:
                local = np.zeros(3)
            ref = T_obj[:3, :3] @ local + T_obj[:3, 3]
            tip_now = tip                              # the tool keeps its pose in the gripper
        H0 = pose_matrix(ref, yaw=heading)
        K = np.linalg.inv(H0) @ tip_now
        P = world.pose(patient.name)
        top = P[:3, 3] + np.array([0.0, 0.0, patient.size[2] / 2])
        waypoints = expand(motion, top, heading, max(patient.size[0], patient.size[1]) / 2, patient.size[2])
        targets, events = [], []
        for i, wp in enumerate(waypoints, start=1):
            H = pose_matrix(wp.position, yaw=heading) @ _rot("y", wp.tilt) @ _rot("x", wp.roll)
            targets.append(H @ K)
            if wp.event == "attach":
                events.append((i, "attach", patient.name))
            elif wp.event == "detach":
                events.append((i, "detach", patient.name))
            elif wp.event == "release":   # the body model keeps the tool in hand: only Ungrasp lets go
                raise Refusal(f"the motion of {cmd.action} releases {cmd.args[0]} at waypoint {i}, but in the "
                              f"body model (reasoner/axioms/body.toml) an action keeps its tool in hand; "
                              f"only Ungrasp lets go")
        effector = "open" if tool is None else world.held[side].effector
        consequence = f"{motion.consequence}({patient.name})" if motion.consequence else None
        return side, np.asarray(targets), tuple(events), effector, consequence

    def clear_of_table(self, side: str):
        """The IK admissibility check of ``side``'s answers: (M,7) -> (M,) no sphere meets the table."""
        arm, scene, clearance = self.robot.arm(side), self.scene, self.config.clearance

        def clear(q):   # an IK answer whose arm meets the table is no answer
            return ~table_contact(arm, q, scene, clearance).any(axis=1)
        return clear

    def _solve(self, world: World, side: str, targets, events, effector: str,
               consequence: str | None = None) -> Step:
        arm = self.robot.arm(side)
        targets = np.asarray(targets)
        q0 = world.joints(side)
        clear = self.clear_of_table(side)
        violation = None
        for attempt in range(IK_ATTEMPTS):   # another draw of starts when the joint path between answers fails
            res = ik.solve(arm, targets, q0, retries=self.config.retries, rng=self.config.seed + attempt,
                           admissible=clear)
            if not res.ok.all():
                i = int(np.flatnonzero(~res.ok)[0])
                p = targets[i, :3, 3]
                where = f"waypoint {i + 1} of {len(targets)} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m"
                if res.blocked is not None and res.blocked[i]:
                    raise Refusal(f"collision: the {side} arm meets the table in every pose found reaching {where}")
                raise Refusal(f"unreachable: the {side} arm cannot reach {where} (best IK error "
                              f"{res.pos_err[i]:.3f} m, {math.degrees(res.rot_err[i]):.1f} deg)")
            traj = min_jerk(np.vstack([q0, res.q]), arm.vmax, speed=self.config.speed, dt=self.config.dt)
            violation = check_trajectory(arm, traj, self.scene, self.config.clearance)
            if violation is None and self.config.self_collision:
                other = next(s for s in SIDES if s != side)
                violation = check_arms(arm, traj, self.robot.arm(other), world.joints(other))
            if violation is None:
                return Step(side, targets, traj, tuple(events), effector, float(res.pos_err[-1]), consequence)
        raise Refusal(violation)

    # ------------------------------------------------------------------ simulating one step

    def simulate(self, world: World, step: Step, q_final: np.ndarray | None = None) -> tuple[World, list[Sample]]:
        """Integrate the step's trajectory: arms move, held and carried objects move with the
        gripper, events change what is held. Returns the new world and the samples."""
        arm = self.robot.arm(step.side)
        traj = step.traj
        tips = arm.fk(traj.q)
        held = dict(world.held)
        attached = dict(world.attached)
        resting = dict(world.resting)
        w = world
        samples = []
        by_via = {}
        for via, kind, obj in step.events:
            by_via.setdefault(traj.via_index[via], []).append((kind, obj))
        other = {s: w.joints(s) for s in SIDES if s != step.side}
        still = {}   # what the other arm holds or carries stays where it is, and is drawn there
        for s in other:
            names = ([world.held[s].obj] if s in world.held else []) + [o for o, _ in world.attached.get(s, ())]
            still.update({o: world.pose(o)[:3, 3] for o in names})
        for k in range(len(traj.t)):
            T = tips[k]
            moving = dict(still)
            if step.side in held:
                h = held[step.side]
                Tobj = T @ h.G()
                w = with_pose(w, h.obj, Tobj)
                moving[h.obj] = Tobj[:3, 3]
            for obj, g in attached.get(step.side, ()):
                Tobj = T @ np.array(g).reshape(4, 4)
                w = with_pose(w, obj, Tobj)
                moving[obj] = Tobj[:3, 3]
            for kind, obj in by_via.get(k, ()):
                name = self.scene.get(obj).name
                if kind == "close":
                    riders = stacked_on(self.scene, w, name)   # what sits on it is lifted with it
                    held[step.side] = Hold(name, step.effector, grip_tuple(np.linalg.inv(T) @ w.pose(name)))
                    attached[step.side] = attached.get(step.side, ()) + tuple(
                        (r, grip_tuple(np.linalg.inv(T) @ w.pose(r))) for r in riders)
                elif kind == "open":
                    # letting go: the held object, then whatever the gripper carried, come to rest
                    carried = [name] + sorted((o for o, _ in attached.get(step.side, ())), key=lambda o: w.pose(o)[2, 3])
                    held.pop(step.side, None)
                    attached.pop(step.side, None)
                    w = replace(w, held=dict(held), attached=dict(attached))
                    for i, o in enumerate(carried):   # lowest first; the ones above are not supports yet
                        rest = settled_pose(self.scene, w, o, w.pose(o), ignore=carried[i + 1:])
                        w = with_pose(w, o, rest if rest is not None else w.pose(o))
                        moving[o] = w.pose(o)[:3, 3]
                elif kind == "attach":
                    attached[step.side] = attached.get(step.side, ()) + ((name, grip_tuple(np.linalg.inv(T) @ w.pose(name))),)
                elif kind == "detach":
                    attached[step.side] = tuple(x for x in attached.get(step.side, ()) if x[0] != name)
                    w = replace(w, attached=attached)
                    rest = settled_pose(self.scene, w, name, w.pose(name))
                    w = with_pose(w, name, rest if rest is not None else w.pose(name))
                    moving[name] = w.pose(name)[:3, 3]
                elif kind == "rest_on":
                    resting[step.side] = name
                elif kind == "rest_off":
                    resting.pop(step.side, None)
                w = replace(w, held=dict(held), attached=dict(attached), resting=dict(resting))
            q_all = {step.side: traj.q[k], **other}
            tip_all = {step.side: T[:3, 3]}
            for s, qs in other.items():
                tip_all[s] = self.robot.arm(s).fk(qs)[0][:3, 3] if k == 0 else samples[-1].tips[s]
            samples.append(Sample(world.time + float(traj.t[k]), q_all, tip_all, moving))
        q_end = traj.q[-1] if q_final is None else np.asarray(q_final)
        effects = world.effects + ((step.consequence,) if step.consequence else ())
        w = replace(w, q={**w.q, step.side: tuple(float(v) for v in q_end)}, held=held, attached=attached,
                    resting=resting, effects=effects, time=world.time + traj.duration)
        return w, samples


def table_contact(arm: Arm, q, scene: Scene, clearance: float = 0.0, centres: bool = False):
    """(N,S) bool: which of the arm's collision spheres, at joint vectors ``q`` (N,7), dip below
    the table top (plus ``clearance``) over the table; with ``centres`` also the (N,S,3) centres."""
    c, radii = arm.collision_spheres(q)
    t = scene.table
    over_table = ((np.abs(c[..., 0] - t.center[0]) <= t.size[0] / 2 + radii)
                  & (np.abs(c[..., 1] - t.center[1]) <= t.size[1] / 2 + radii))
    hit = over_table & (c[..., 2] - radii < t.top + clearance)
    return (hit, c) if centres else hit


def check_trajectory(arm: Arm, traj: Trajectory, scene: Scene, clearance: float = 0.0) -> str | None:
    """The first violation along a trajectory (joint limit, velocity limit, arm–table
    collision), or None when it is clean."""
    inside = arm.within_limits(traj.q)
    if not inside.all():
        k = int(np.flatnonzero(~inside)[0])
        j = int(np.flatnonzero((traj.q[k] < arm.low - 1e-9) | (traj.q[k] > arm.high + 1e-9))[0])
        return (f"joint limit: {arm.joint_names[j]} reaches {traj.q[k, j]:.3f} rad at t={traj.t[k]:.2f} s "
                f"(limits {arm.low[j]:.3f}..{arm.high[j]:.3f})")
    over = np.abs(traj.qd) > arm.vmax * (1 + 1e-6)
    if over.any():
        k, j = (int(v[0]) for v in np.nonzero(over))
        return f"velocity limit: {arm.joint_names[j]} at {traj.qd[k, j]:.2f} rad/s (limit {arm.vmax[j]:.2f})"
    hit, centres = table_contact(arm, traj.q, scene, clearance, centres=True)
    if hit.any():
        k, s = (int(v[0]) for v in np.nonzero(hit))
        c = centres[k, s]
        return (f"collision: the {arm.side} arm meets the table at t={traj.t[k]:.2f} s near "
                f"({c[0]:.3f}, {c[1]:.3f}, {c[2]:.3f}) m")
    return None


def check_arms(arm: Arm, traj: Trajectory, other: Arm, q_other: np.ndarray) -> str | None:
    """The first moment the moving arm's collision spheres meet the still arm's, or None."""
    moving, r1 = arm.collision_spheres(traj.q)
    still, r2 = other.collision_spheres(q_other[None])
    gap = np.linalg.norm(moving[:, :, None, :] - still[0][None, None, :, :], axis=-1) - (r1[:, None] + r2[None, :])
    hit = gap.min(axis=(1, 2)) < 0
    if not hit.any():
        return None
    k = int(np.flatnonzero(hit)[0])
    return (f"collision: the {arm.side} arm meets the {other.side} arm at t={traj.t[k]:.2f} s "
            f"(spheres overlap by {-gap[k].min():.3f} m)")


def run(engine: Engine, world: World, commands, backend,
        progress=None) -> tuple[World, list[CommandResult], list[Sample], list[dict]]:
    """Execute commands in order on a backend; returns the final world, the per-command results,
    the samples (for plots and the log) and one log record per command. ``progress(index,
    command, result)``, when given, is called as each command starts (``result`` None) and once
    it has ended (its ``CommandResult``; said before the next one starts), so a caller can say
    so while the plan runs."""
    results, samples, records = [], [], []
    failed = False

    def ended() -> None:          # the command just run has its result (each path appends one)
        if progress is not None and results:
            progress(len(results) - 1, results[-1].command, results[-1])

    for cmd in commands:
        ended()
        text = str(cmd)
        if progress is not None:
            progress(len(results), text, None)
        if failed and engine.config.stop_on_failure:
            results.append(CommandResult(command=text, success=False, reason="not attempted: an earlier command failed"))
            records.append({"command": text, "success": False})
            continue
        try:
            step = engine.plan(world, cmd)
        except Refusal as exc:
            results.append(CommandResult(command=text, success=False, reason=str(exc)))
            records.append({"command": text, "success": False, "reason": str(exc)})
            failed = True
            continue
        outcome = backend.perform(engine, world, step)
        if not outcome.success:
            results.append(CommandResult(command=text, success=False, reason=outcome.reason,
                                         duration_s=outcome.duration, position_error_m=outcome.position_error))
            records.append({"command": text, "success": False, "reason": outcome.reason})
            failed = True
            world = outcome.world if outcome.world is not None else world
            continue
        world = outcome.world
        samples.extend(outcome.samples)
        results.append(CommandResult(command=text, success=True, duration_s=round(step.traj.duration, 4),
                                     position_error_m=outcome.position_error))
        records.append({"command": text, "success": True, "arm": step.side, "effector": step.effector,
                        "start_s": outcome.samples[0].t if outcome.samples else world.time,
                        "duration_s": step.traj.duration, "consequence": step.consequence,
                        "t": [round(float(v), 4) for v in step.traj.t],
                        "q": [[round(float(x), 6) for x in row] for row in step.traj.q]})
    ended()
    return world, results, samples, records
