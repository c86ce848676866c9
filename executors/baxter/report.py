"""What an execution leaves behind: a JSON log of the joint trajectories, PNG plots (joint
angles over time; end-effector paths over the table, from above) and an optional GIF of the
arms as stick figures. All files are written atomically.
"""
from __future__ import annotations

import io
import json
import textwrap
from pathlib import Path

import numpy as np

from reasoner.fileio import atomic_write

from .model import SIDES, Robot
from .scene import Scene


def write_log(path: Path, records: list[dict], results, scene: Scene, world, backend: str) -> Path:
    data = {"executor": "baxter", "backend": backend, "scene": scene.source, "dt_note": "t in s from command start",
            "joint_order": ["s0", "s1", "e0", "e1", "w0", "w1", "w2"],
            "commands": [{**rec, "position_error_m": r.position_error_m, "reason": r.reason}
                         for rec, r in zip(records, results)],
            "final": {"joints": {s: list(world.q[s]) for s in SIDES},
                      "held": {s: h.obj for s, h in sorted(world.held.items())},
                      "objects": {n: [round(v, 6) for v in np.array(p).reshape(4, 4)[:3, 3]] for n, p in sorted(world.poses.items())},
                      "consequences": list(world.effects)}}
    return atomic_write(path, json.dumps(data, indent=1) + "\n")


def _figure_bytes(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    return plt


def _wrapped(title: str, width: int = 90) -> str:
    """A long title (a whole plan) on several lines, so the figure does not cut it off."""
    return "\n".join(textwrap.wrap(title, width, break_long_words=False, break_on_hyphens=False))


def plot_joints(path: Path, samples, title: str = "") -> Path:
    plt = _plt()
    t = np.array([s.t for s in samples])
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, side in zip(axes, SIDES):
        q = np.array([s.q[side] for s in samples])
        for j, name in enumerate(("s0", "s1", "e0", "e1", "w0", "w1", "w2")):
            ax.plot(t, q[:, j], label=name, lw=1.2)
        ax.set_ylabel(f"{side} arm (rad)")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=7, fontsize=8, loc="upper center")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(_wrapped(title) or "joint angles", fontsize=9 if title else None)
    fig.tight_layout()
    data = _figure_bytes(fig)
    plt.close(fig)
    return atomic_write(path, data)


def plot_paths(path: Path, samples, scene: Scene, world0, title: str = "") -> Path:
    plt = _plt()
    from matplotlib.patches import Polygon, Rectangle
    fig, ax = plt.subplots(figsize=(7, 7))
    tb = scene.table
    ax.add_patch(Rectangle((tb.center[1] - tb.size[1] / 2, tb.center[0] - tb.size[0] / 2), tb.size[1], tb.size[0],
                           fc="#f3ead8", ec="#8a7a5a"))
    for o in scene.objects:
        P = world0.pose(o.name)
        local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * np.array(o.size[:2]) / 2
        corners = local @ P[:2, :2].T + P[:2, 3]          # footprint in the torso frame (x, y)
        ax.add_patch(Polygon(corners[:, ::-1], closed=True, fc="#cfd8e3", ec="#60708a", lw=0.8))
        ax.text(P[1, 3], P[0, 3], o.name, fontsize=6, ha="center", va="center")
    colors = {"left": "#c0392b", "right": "#2471a3"}
    for side in SIDES:
        tips = np.array([s.tips[side] for s in samples])
        ax.plot(tips[:, 1], tips[:, 0], color=colors[side], lw=1.3, label=f"{side} gripper")
    moving = sorted({name for s in samples for name in s.objects})
    for name in moving:
        pts = np.array([s.objects[name] for s in samples if name in s.objects])
        ax.plot(pts[:, 1], pts[:, 0], ls=":", lw=1.0, label=f"{name} (carried)")
    ax.set_xlabel("y (m, left is +)")
    ax.set_ylabel("x (m, forward)")
    ax.invert_xaxis()  # seen from above, the robot's left on the left
    ax.set_aspect("equal")
    ax.set_xlim(tb.center[1] + tb.size[1] / 2, tb.center[1] - tb.size[1] / 2)
    ax.set_ylim(min(0.0, tb.center[0] - tb.size[0] / 2) - 0.05, tb.center[0] + tb.size[0] / 2 + 0.05)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(_wrapped(title) or "end-effector paths from above", fontsize=8 if title else None)
    fig.tight_layout()
    data = _figure_bytes(fig)
    plt.close(fig)
    return atomic_write(path, data)


def animate(path: Path, samples, robot: Robot, scene: Scene, frames: int = 40) -> Path:
    """A GIF of both arms as stick figures (from above and from the side)."""
    plt = _plt()
    from matplotlib.animation import PillowWriter
    idx = np.unique(np.linspace(0, len(samples) - 1, min(frames, len(samples))).astype(int))
    chains = {}
    for side in SIDES:
        q = np.array([samples[i].q[side] for i in idx])
        poses = robot.arm(side).link_poses(q)
        chains[side] = np.stack([poses[n][:, :3, 3] for n in poses], axis=1)  # (F, links, 3)
    fig, (top, front) = plt.subplots(1, 2, figsize=(8, 4))
    tb = scene.table
    top.set_title("from above")
    top.fill_between([tb.center[1] - tb.size[1] / 2, tb.center[1] + tb.size[1] / 2],
                     tb.center[0] - tb.size[0] / 2, tb.center[0] + tb.size[0] / 2, color="#f3ead8")
    front.set_title("from the side")
    front.fill_between([tb.center[0] - tb.size[0] / 2, tb.center[0] + tb.size[0] / 2], tb.top - 0.05, tb.top,
                       color="#f3ead8")
    top.set_xlim(0.8, -0.8)
    top.set_ylim(-0.1, 1.2)
    front.set_xlim(-0.1, 1.2)
    front.set_ylim(-0.4, 0.8)
    for ax in (top, front):
        ax.set_aspect("equal")
    lines = {}
    for side, c in (("left", "#c0392b"), ("right", "#2471a3")):
        lines[side] = (top.plot([], [], "-o", color=c, ms=2)[0], front.plot([], [], "-o", color=c, ms=2)[0])
    carried = (top.plot([], [], "s", color="k", ms=4)[0], front.plot([], [], "s", color="k", ms=4)[0])
    writer = PillowWriter(fps=8)
    tmp = Path(path).with_name(f".{Path(path).name}.tmp.gif")
    with writer.saving(fig, str(tmp), dpi=70):
        for f in range(len(idx)):
            for side in SIDES:
                pts = chains[side][f]
                lines[side][0].set_data(pts[:, 1], pts[:, 0])
                lines[side][1].set_data(pts[:, 0], pts[:, 2])
            objs = np.array(list(samples[idx[f]].objects.values())).reshape(-1, 3)
            carried[0].set_data(objs[:, 1], objs[:, 0])
            carried[1].set_data(objs[:, 0], objs[:, 2])
            writer.grab_frame()
    plt.close(fig)
    data = tmp.read_bytes()
    tmp.unlink()
    return atomic_write(path, data)
