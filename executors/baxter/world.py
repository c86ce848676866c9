"""The world state the executor tracks: both arms' joints, object poses, what each gripper
holds (and where in the gripper), and what each arm's tool has picked up.

A ``World`` is never changed in place: every step returns a new one, so a refused command
leaves the previous state intact.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .model import NEUTRAL, SIDES
from .scene import Scene, pose_matrix


@dataclass(frozen=True)
class Hold:
    obj: str
    effector: str               # "vacuum" | "parallel"
    grip: tuple                 # gripper-tip -> object transform, 16 floats row-major

    def G(self) -> np.ndarray:
        return np.array(self.grip).reshape(4, 4)


@dataclass(frozen=True)
class World:
    q: dict                                  # side -> tuple of 7 joint angles
    poses: dict                              # object -> 16-float tuple (4x4 row-major)
    held: dict = field(default_factory=dict)       # side -> Hold
    attached: dict = field(default_factory=dict)   # side -> tuple[(object, tip->object 16-tuple)]
    resting: dict = field(default_factory=dict)    # side -> object touched by an open hand
    effects: tuple = ()                      # consequences so far, e.g. "DIVIDE(Tofu)"
    time: float = 0.0

    def pose(self, name: str) -> np.ndarray:
        return np.array(self.poses[name]).reshape(4, 4)

    def holder(self, name: str) -> str | None:
        """The side whose gripper holds ``name`` (or whose tool carries it)."""
        for side, h in self.held.items():
            if h.obj == name:
                return side
        for side, items in self.attached.items():
            if any(o == name for o, _ in items):
                return side
        return None

    def joints(self, side: str) -> np.ndarray:
        return np.array(self.q[side])


def _flat(T: np.ndarray) -> tuple:
    return tuple(float(v) for v in np.asarray(T).reshape(-1))


def initial_world(scene: Scene, q0: dict | None = None) -> World:
    q = {side: tuple(NEUTRAL) for side in SIDES}
    if q0:
        q.update({k: tuple(v) for k, v in q0.items()})
    return World(q=q, poses={o.name: _flat(o.pose()) for o in scene.objects})


def with_pose(world: World, name: str, T: np.ndarray) -> World:
    return replace(world, poses={**world.poses, name: _flat(T)})


def support_height(scene: Scene, world: World, name: str, xy, ignore=()) -> float | None:
    """Top of the highest resting thing under ``xy`` (the table or another object), or None off the table."""
    best = scene.table.top if scene.table.covers(xy[0], xy[1]) else None
    carried = {o for o in world.poses if world.holder(o) is not None} | set(ignore)
    for other in scene.objects:
        if other.name == name or other.name in carried:
            continue
        T = world.pose(other.name)
        local = T[:3, :3].T @ (np.array([xy[0], xy[1], T[2, 3]]) - T[:3, 3])
        if abs(local[0]) <= other.size[0] / 2 and abs(local[1]) <= other.size[1] / 2:
            top = T[2, 3] + other.size[2] / 2
            best = top if best is None else max(best, top)
    return best


def stacked_on(scene: Scene, world: World, name: str) -> tuple[str, ...]:
    """Objects resting on ``name`` (directly or on each other), lowest first."""
    out, frontier = [], [name]
    while frontier:
        base = frontier.pop()
        obj, T = scene.get(base), world.pose(base)
        top = T[2, 3] + obj.size[2] / 2
        for other in scene.objects:
            if other.name in out or other.name == name or world.holder(other.name) is not None:
                continue
            P = world.pose(other.name)
            local = T[:3, :3].T @ (P[:3, 3] - T[:3, 3])
            if (abs(P[2, 3] - other.size[2] / 2 - top) < 2e-3 and abs(local[0]) <= obj.size[0] / 2
                    and abs(local[1]) <= obj.size[1] / 2):
                out.append(other.name)
                frontier.append(other.name)
    return tuple(sorted(out, key=lambda n: world.pose(n)[2, 3]))


def settled_pose(scene: Scene, world: World, name: str, T: np.ndarray, ignore=()) -> np.ndarray | None:
    """Where a let-go object comes to rest: upright, same yaw, on the support below its centre."""
    obj = scene.get(name)
    z = support_height(scene, world, name, T[:2, 3], ignore)
    if z is None:
        return None
    yaw = math.atan2(T[1, 0], T[0, 0])  # the heading of its x axis; tilt and roll are undone
    return pose_matrix((T[0, 3], T[1, 3], z + obj.size[2] / 2), yaw=yaw)


def grip_tuple(T: np.ndarray) -> tuple:
    return _flat(T)
