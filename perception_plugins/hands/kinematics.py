"""A 20-DoF kinematic hand chain (URDF text built from finger-segment proportions) and its
forward kinematics through pytorch-kinematics, giving the 21 landmarks of MediaPipe / DexYCB.

Segment lengths are fractions of hand length (wrist crease to middle fingertip) as published
by Buchholz, Armstrong & Goldstein (1992), "Anthropometric data for describing the kinematics of
the human hand", Ergonomics 35(3): metacarpal, proximal, middle, distal phalanx per digit (the
thumb has no middle phalanx). Palm breadth and the metacarpal fan are our choice (breadth 0.45
of hand length). Frame: wrist at the origin, fingers along +y, palm facing -z, thumb on +x;
flexion bends a digit toward -z (palm side).
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

if TYPE_CHECKING:                       # torch is imported where the chain is built or run
    import torch

DIGITS = ("thumb", "index", "middle", "ring", "pinky")
# Buchholz et al. (1992), segment length / hand length.
SEGMENT_PROPORTIONS = {
    "thumb": (0.251, 0.196, 0.158),
    "index": (0.463, 0.245, 0.143, 0.097),
    "middle": (0.446, 0.266, 0.170, 0.108),
    "ring": (0.421, 0.244, 0.165, 0.107),
    "pinky": (0.414, 0.204, 0.117, 0.093),
}
PALM_BREADTH = 0.45
# x position of each finger's MCP as a fraction of palm breadth (thumb: its CMC).
_BASE_X = {"thumb": 0.30, "index": 0.36, "middle": 0.12, "ring": -0.12, "pinky": -0.34}
# Joint order of the chain: per digit abduction then three flexions.
JOINTS = tuple(f"{d}_{j}" for d in DIGITS for j in (("cmc_abd", "cmc", "mcp", "ip") if d == "thumb"
                                                      else ("mcp_abd", "mcp", "pip", "dip")))
# The 21-landmark layout (MediaPipe Hands / DexYCB): the link whose origin is each landmark.
LANDMARK_NAMES = ("wrist",
                  "thumb_cmc", "thumb_mcp", "thumb_ip", "thumb_tip",
                  "index_mcp", "index_pip", "index_dip", "index_tip",
                  "middle_mcp", "middle_pip", "middle_dip", "middle_tip",
                  "ring_mcp", "ring_pip", "ring_dip", "ring_tip",
                  "pinky_mcp", "pinky_pip", "pinky_dip", "pinky_tip")
_LANDMARK_LINKS = ("palm",
                   "thumb_metacarpal", "thumb_proximal", "thumb_distal", "thumb_tip",
                   *[f"{d}_{s}" for d in DIGITS[1:] for s in ("proximal", "middle", "distal", "tip")])
_LIMIT = (-1.2, 2.2)  # radians, generous: the pose generator keeps angles anatomical


def _joint(name: str, kind: str, parent: str, child: str, xyz, rpy=(0.0, 0.0, 0.0), axis=None) -> str:
    origin = f'<origin xyz="{xyz[0]:.6f} {xyz[1]:.6f} {xyz[2]:.6f}" rpy="{rpy[0]:.6f} {rpy[1]:.6f} {rpy[2]:.6f}"/>'
    extra = ""
    if kind == "revolute":
        extra = (f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>'
                 f'<limit lower="{_LIMIT[0]}" upper="{_LIMIT[1]}" effort="1" velocity="1"/>')
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'{origin}{extra}</joint>')


def hand_urdf(hand_length: float = 1.0) -> str:
    """URDF text of the hand chain; lengths scale with ``hand_length`` (metres or units)."""
    links, joints = ["palm"], []
    flex, abd = (-1, 0, 0), (0, 0, 1)
    for d in DIGITS:
        seg = [s * hand_length for s in SEGMENT_PROPORTIONS[d]]
        bx = _BASE_X[d] * PALM_BREADTH * hand_length
        if d == "thumb":
            base = (bx, 0.12 * hand_length, -0.02 * hand_length)
            # thumb metacarpal points out to +x and is pronated so that its flexion crosses the palm
            rpy = (0.0, 0.9, -0.75)
            chain = [("cmc_abd", "revolute", abd, "thumb_abd", (0, 0, 0)),
                     ("cmc", "revolute", flex, "thumb_metacarpal", (0, 0, 0)),
                     ("mcp", "revolute", flex, "thumb_proximal", (0, seg[0], 0)),
                     ("ip", "revolute", flex, "thumb_distal", (0, seg[1], 0)),
                     ("tip", "fixed", None, "thumb_tip", (0, seg[2], 0))]
        else:
            base = (bx, math.sqrt(max(seg[0] ** 2 - bx ** 2, 0.0)), 0.0)
            rpy = (0.0, 0.0, -0.35 * math.atan2(bx, base[1]))
            chain = [("mcp_abd", "revolute", abd, f"{d}_abd", (0, 0, 0)),
                     ("mcp", "revolute", flex, f"{d}_proximal", (0, 0, 0)),
                     ("pip", "revolute", flex, f"{d}_middle", (0, seg[1], 0)),
                     ("dip", "revolute", flex, f"{d}_distal", (0, seg[2], 0)),
                     ("tip", "fixed", None, f"{d}_tip", (0, seg[3], 0))]
        links.append(f"{d}_base")
        joints.append(_joint(f"{d}_base", "fixed", "palm", f"{d}_base", base, rpy))
        parent = f"{d}_base"
        for jname, kind, axis, child, xyz in chain:
            links.append(child)
            joints.append(_joint(f"{d}_{jname}", kind, parent, child, xyz, axis=axis))
            parent = child
    body = "".join(f'<link name="{name}"/>' for name in links) + "".join(joints)
    return f'<?xml version="1.0"?><robot name="mirror_hand">{body}</robot>'


@lru_cache(maxsize=1)
def hand_chain():
    """The pytorch-kinematics chain of the unit-length hand (float64, CPU)."""
    import pytorch_kinematics as pk
    import torch
    chain = pk.build_chain_from_urdf(hand_urdf(1.0).encode()).to(dtype=torch.float64)
    names = tuple(chain.get_joint_parameter_names())
    if set(names) != set(JOINTS):
        raise RuntimeError(f"hand chain joints {names} differ from {JOINTS}")
    return chain, names


def landmarks(joint_angles: torch.Tensor) -> torch.Tensor:
    """Forward kinematics: (B, 20) joint angles in ``JOINTS`` order → (B, 21, 3) landmarks of a
    unit-length hand in the hand frame."""
    import torch
    chain, names = hand_chain()
    th = torch.as_tensor(joint_angles, dtype=torch.float64)
    if th.ndim != 2 or th.shape[1] != len(JOINTS):
        raise ValueError(f"joint angles must have shape (B, {len(JOINTS)}), got {tuple(th.shape)}")
    order = [JOINTS.index(n) for n in names]
    frames = chain.forward_kinematics(th[:, order])
    pts = [frames[link].get_matrix()[:, :3, 3] for link in _LANDMARK_LINKS]
    return torch.stack(pts, dim=1)
