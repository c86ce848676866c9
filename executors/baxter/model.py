"""The robot model: Baxter's two 7-DoF arms from ``baxter.urdf`` as pytorch-kinematics chains.

One serial chain per arm, from the torso frame ``base`` to the gripper tip; joint limits and
velocity limits are read from the URDF; collision spheres are sampled from the URDF's
primitive collision cylinders and boxes. ``dh_forward`` is the independent standard-DH model
of BAXTER.md, used to cross-check the URDF.
"""
from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytorch_kinematics as pk
import torch

URDF_PATH = Path(__file__).with_name("baxter.urdf")
SIDES = ("left", "right")
JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
NEUTRAL = (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)
DTYPE = torch.float64


@dataclass(frozen=True, eq=False)
class Arm:
    """One arm: its chain, joint names, limits (rad) and velocity limits (rad/s)."""
    side: str
    chain: object
    joint_names: tuple[str, ...]
    low: np.ndarray
    high: np.ndarray
    vmax: np.ndarray
    spheres: tuple[tuple[str, np.ndarray, np.ndarray], ...]  # (link, centres (k,3) in link frame, radii (k,))

    def fk(self, q) -> np.ndarray:
        """Gripper-tip poses (N,4,4) in the torso frame for joint vectors (N,7)."""
        q = torch.as_tensor(np.atleast_2d(q), dtype=DTYPE)
        return self.chain.forward_kinematics(q).get_matrix().numpy()

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """Every link's pose (N,4,4) for joint vectors (N,7)."""
        q = torch.as_tensor(np.atleast_2d(q), dtype=DTYPE)
        frames = self.chain.forward_kinematics(q, end_only=False)
        return {name: tf.get_matrix().numpy() for name, tf in frames.items()}

    def collision_spheres(self, q) -> tuple[np.ndarray, np.ndarray]:
        """World centres (N,S,3) and radii (S,) of the arm's collision spheres."""
        poses = self.link_poses(q)
        centres, radii = [], []
        for link, local, r in self.spheres:
            T = poses[link]
            centres.append(np.einsum("nij,kj->nki", T[:, :3, :3], local) + T[:, None, :3, 3])
            radii.append(r)
        return np.concatenate(centres, axis=1), np.concatenate(radii)

    def within_limits(self, q, tol: float = 1e-9) -> np.ndarray:
        q = np.atleast_2d(q)
        return np.all((q >= self.low - tol) & (q <= self.high + tol), axis=-1)


@dataclass(frozen=True, eq=False)
class Robot:
    arms: dict
    urdf: str

    def arm(self, side: str) -> Arm:
        return self.arms[side]


def _rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _floats(text: str | None, n: int = 3) -> np.ndarray:
    return np.array([float(v) for v in text.split()]) if text else np.zeros(n)


def _link_spheres(link: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    """Spheres covering a link's collision primitives (cylinders: along the axis; boxes: one)."""
    centres, radii = [], []
    for col in link.findall("collision"):
        origin = col.find("origin")
        xyz = _floats(origin.get("xyz") if origin is not None else None)
        R = _rpy_matrix(*_floats(origin.get("rpy") if origin is not None else None))
        geom = col.find("geometry")
        cyl, box = geom.find("cylinder"), geom.find("box")
        if cyl is not None:
            r, length = float(cyl.get("radius")), float(cyl.get("length"))
            n = max(2, int(math.ceil(length / r)) + 1)
            for t in np.linspace(-length / 2, length / 2, n):
                centres.append(xyz + R @ np.array([0.0, 0.0, t]))
                radii.append(r)
        elif box is not None:
            size = _floats(box.get("size"))
            centres.append(xyz)
            radii.append(float(np.linalg.norm(size)) / 2 * 0.6)  # a snug sphere, not the circumscribed one
    return np.array(centres).reshape(-1, 3), np.array(radii)


@functools.lru_cache(maxsize=1)
def load_robot() -> Robot:
    """The two arms of ``baxter.urdf`` (cached: the model is immutable)."""
    data = URDF_PATH.read_bytes()
    root = ET.fromstring(data)
    links = {link.get("name"): link for link in root.findall("link")}
    arms = {}
    for side in SIDES:
        chain = pk.build_serial_chain_from_urdf(data, f"{side}_gripper").to(dtype=DTYPE)
        low, high = (np.array(v) for v in chain.get_joint_limits())
        vmax = np.array(chain.get_joint_velocity_limits()[1])
        names = tuple(chain.get_joint_parameter_names())
        frames = chain.get_frame_names(exclude_fixed=False)
        spheres = []
        for name in frames:
            if name in ("base", f"{side}_arm_mount", f"{side}_upper_shoulder"):
                continue  # the shoulder sits above the torso: it cannot meet the table
            centres, radii = _link_spheres(links[name])
            if len(radii):
                spheres.append((name, centres, radii))
        arms[side] = Arm(side, chain, names, low, high, vmax, tuple(spheres))
    return Robot(arms, data.decode("utf-8"))


# --------------------------------------------------------------------------- the DH cross-check

_MOUNT = {"left": ((0.024645, 0.219645, 0.118588), 0.7854), "right": ((0.024645, -0.219645, 0.118588), -0.7854)}
_S0_OFFSET = (0.055695, 0.0, 0.011038)
_DH = ((0.27035, 0.069, -math.pi / 2, 0.0), (0.0, 0.0, math.pi / 2, math.pi / 2),
       (0.36435, 0.069, -math.pi / 2, 0.0), (0.0, 0.0, math.pi / 2, 0.0),
       (0.37429, 0.010, -math.pi / 2, 0.0), (0.0, 0.0, math.pi / 2, 0.0), (0.229525, 0.0, 0.0, 0.0))


def dh_forward(side: str, q) -> np.ndarray:
    """Hand-frame poses (N,4,4) from the standard DH table of BAXTER.md (independent of the URDF)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    (mx, my, mz), yaw = _MOUNT[side]
    base = np.eye(4)
    base[:3, :3] = _rpy_matrix(0, 0, yaw)
    base[:3, 3] = (mx, my, mz)
    off = np.eye(4)
    off[:3, 3] = _S0_OFFSET
    out = np.empty((len(q), 4, 4))
    for n, qn in enumerate(q):
        T = base @ off
        for (d, a, alpha, theta0), th in zip(_DH, qn):
            t = th + theta0
            ct, st, ca, sa = math.cos(t), math.sin(t), math.cos(alpha), math.sin(alpha)
            T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                              [0, sa, ca, d], [0, 0, 0, 1]])
        out[n] = T
    return out
