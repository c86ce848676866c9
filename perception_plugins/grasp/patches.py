"""Rendered training patches: hands in every grasp type (from the kinematic hand model) and the
48 kitchen objects (procedural shapes from ``objects.csv``). Everything is seeded.

Hand patches (how they are made): joint angles from the posture of the grasp type (see
``perception_plugins.hands.poses``) with N(0, 8°) noise; forward kinematics; a random view (tilt
up to 45° about a random axis, then an in-plane rotation within ±60° of fingers-up); orthographic projection; drawn at
twice the patch size with painter's order by depth: forearm, palm polygon, then each phalanx as
a thick capsule with a darker rim, brightness falling with depth; a random textured background,
brightness/contrast jitter, blur and pixel noise; downsampled to the patch size (grey).
"""
from __future__ import annotations

import csv
import io
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np
import torch

from reasoner.errors import PerceptionError
from reasoner.observations import ImageGrasp, RobotGrasp

from ..hands.kinematics import LANDMARK_NAMES, landmarks
from ..hands.poses import IMAGE_POSTURES, ROBOT_POSTURES, random_rotations, sample_angles

TAXONOMIES = {"image7": IMAGE_POSTURES, "robot6": ROBOT_POSTURES}
_L = {n: i for i, n in enumerate(LANDMARK_NAMES)}
_BONES = [("thumb_cmc", "thumb_mcp"), ("thumb_mcp", "thumb_ip"), ("thumb_ip", "thumb_tip")] + [
    (f"{f}_{a}", f"{f}_{b}") for f in ("index", "middle", "ring", "pinky")
    for a, b in (("mcp", "pip"), ("pip", "dip"), ("dip", "tip"))]
_PALM = ["wrist", "thumb_cmc", "index_mcp", "middle_mcp", "ring_mcp", "pinky_mcp"]


def grasp_classes(taxonomy: str) -> tuple[str, ...]:
    """Class labels (enum values) of a taxonomy, in enum order."""
    if taxonomy not in TAXONOMIES:
        raise PerceptionError(f"unknown grasp taxonomy {taxonomy!r} (known: {', '.join(TAXONOMIES)})")
    return tuple(g.value for g in TAXONOMIES[taxonomy])


def _background(rng, s: int) -> np.ndarray:
    base = rng.uniform(40, 200)
    noise = cv2.GaussianBlur(rng.normal(0, rng.uniform(5, 30), (s, s)).astype(np.float32), (0, 0), rng.uniform(1, 6))
    gx, gy = rng.uniform(-40, 40, 2)
    yy, xx = np.mgrid[0:s, 0:s] / s
    return (base + noise + gx * (xx - 0.5) + gy * (yy - 0.5)).astype(np.float32)


def _draw_hand(pts: np.ndarray, depth: np.ndarray, s2: int, rng, canvas: np.ndarray) -> None:
    skin = rng.uniform(120, 230)
    span = np.ptp(pts, axis=0).max()
    hand_len = np.linalg.norm(pts[_L["middle_tip"]] - pts[_L["wrist"]]) if span > 0 else 1.0
    dmin, dmax = depth.min(), depth.max() + 1e-9
    shade = lambda z: skin * (0.7 + 0.3 * (z - dmin) / (dmax - dmin))  # noqa: E731  near = bright
    # forearm: from the wrist away from the middle MCP, past the border
    w = pts[_L["wrist"]]
    away = w - pts[_L["middle_mcp"]]
    away = away / (np.linalg.norm(away) + 1e-9)
    arm_w = max(2, int(0.38 * hand_len * s2 / max(span, 1e-9) * (span / max(span, 1e-9))))
    end = w + away * 3 * s2
    cv2.line(canvas, tuple(map(int, w)), tuple(map(int, end)), float(shade(depth[_L["wrist"]]) * 0.9), arm_w, cv2.LINE_AA)
    items = [(float(np.mean(depth[[_L[n] for n in _PALM]])), "palm", None)]
    items += [(float((depth[_L[a]] + depth[_L[b]]) / 2), a, b) for a, b in _BONES]
    width = max(2, int(0.095 * hand_len))
    for z, a, b in sorted(items, key=lambda it: it[0]):
        if a == "palm":
            hull = cv2.convexHull(pts[[_L[n] for n in _PALM]].astype(np.int32))
            cv2.fillConvexPoly(canvas, hull, float(shade(z) * 0.8), cv2.LINE_AA)
            cv2.polylines(canvas, [hull], True, float(shade(z) * 0.55), max(1, width // 4), cv2.LINE_AA)
            continue
        p, q = tuple(map(int, pts[_L[a]])), tuple(map(int, pts[_L[b]]))
        wd = width if not a.startswith("thumb") else int(width * 1.15)
        cv2.line(canvas, p, q, float(shade(z) * 0.55), wd + max(2, wd // 3), cv2.LINE_AA)
        cv2.line(canvas, p, q, float(shade(z)), wd, cv2.LINE_AA)


def render_hand_patches(taxonomy: str = "image7", n_per_class: int = 100, *, size: int = 64,
                        seed: int = 0, joint_noise_deg: float = 8.0, max_tilt_deg: float = 45.0,
                        max_spin_deg: float = 60.0) -> tuple[np.ndarray, list[str]]:
    """(N, size, size) uint8 grey hand patches and their grasp labels (class order of the taxonomy)."""
    postures = TAXONOMIES.get(taxonomy)
    if postures is None:
        raise PerceptionError(f"unknown grasp taxonomy {taxonomy!r} (known: {', '.join(TAXONOMIES)})")
    if n_per_class < 1:
        raise PerceptionError(f"n_per_class must be >= 1, got {n_per_class}")
    rng = np.random.default_rng(seed)
    names, labels = [], []
    for grasp, options in postures.items():
        names += [options[i] for i in rng.integers(0, len(options), size=n_per_class)]
        labels += [grasp.value] * n_per_class
    unit = landmarks(torch.from_numpy(sample_angles(names, rng, joint_noise_deg))).numpy()
    n = len(names)
    tilt = random_rotations(n, rng, max_tilt_deg)
    spin = np.radians(rng.uniform(-max_spin_deg, max_spin_deg, n))
    s2 = 2 * size
    out = np.empty((n, size, size), np.uint8)
    for i in range(n):
        p = unit[i] @ tilt[i].T
        c, s = np.cos(spin[i]), np.sin(spin[i])
        xy = p[:, :2] @ np.array([[c, -s], [s, c]]).T
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        scale = rng.uniform(0.7, 0.92) * s2 / max(hi - lo)
        centre = (lo + hi) / 2
        pix = (xy - centre) * scale + s2 / 2 + rng.uniform(-0.06, 0.06, 2) * s2
        pix[:, 1] = s2 - pix[:, 1]   # image y grows downward
        canvas = _background(rng, s2)
        _draw_hand(pix, p[:, 2], s2, rng, canvas)
        img = cv2.resize(canvas, (size, size), interpolation=cv2.INTER_AREA)
        img = img * rng.uniform(0.75, 1.25) + rng.uniform(-25, 25)
        img = cv2.GaussianBlur(img, (0, 0), rng.uniform(0.3, 1.0)) + rng.normal(0, rng.uniform(1, 6), img.shape)
        out[i] = np.clip(img, 0, 255).astype(np.uint8)
    return out, labels


# ------------------------------------------------------------------ objects

@lru_cache(maxsize=1)
def object_table() -> tuple[dict, ...]:
    """The 48 rows of ``objects.csv``: name, shape, colour, colour2 (BGR), texture."""
    text = Path(__file__).with_name("objects.csv").read_text(encoding="utf-8")
    rows = [r for r in csv.DictReader(line for line in io.StringIO(text) if not line.startswith("#"))]
    return tuple({"name": r["name"], "shape": r["shape"], "texture": r["texture"],
                  "colour": tuple(float(r[k]) for k in ("b", "g", "r")),
                  "colour2": tuple(float(r[k]) for k in ("b2", "g2", "r2"))} for r in rows)


def object_classes() -> tuple[str, ...]:
    return tuple(r["name"] for r in object_table())


def _shape_mask(shape: str, s2: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Main-part mask and second-colour-part mask, unrotated, on an s2×s2 canvas."""
    m, m2 = np.zeros((s2, s2), np.uint8), np.zeros((s2, s2), np.uint8)
    c = s2 // 2
    k = lambda a: int(a * s2 * rng.uniform(0.85, 1.15))  # noqa: E731
    if shape == "round":
        cv2.circle(m, (c, c), k(0.33), 1, -1)
        cv2.line(m2, (c, c - k(0.3)), (c + k(0.05), c - k(0.42)), 1, max(2, k(0.04)))
    elif shape == "oval":
        cv2.ellipse(m, (c, c), (k(0.42), k(0.22)), 0, 0, 360, 1, -1)
    elif shape == "long":
        cv2.rectangle(m, (c - k(0.45), c - k(0.05)), (c + k(0.08), c + k(0.05)), 1, -1)
        cv2.rectangle(m2, (c + k(0.08), c - k(0.06)), (c + k(0.45), c + k(0.06)), 1, -1)
    elif shape == "box":
        cv2.rectangle(m, (c - k(0.3), c - k(0.2)), (c + k(0.3), c + k(0.28)), 1, -1)
        cv2.rectangle(m2, (c - k(0.3), c - k(0.28)), (c + k(0.3), c - k(0.2)), 1, -1)
    elif shape == "bowl":
        cv2.ellipse(m, (c, c), (k(0.42), k(0.32)), 0, 0, 180, 1, -1)
        cv2.ellipse(m2, (c, c), (k(0.42), k(0.1)), 0, 0, 360, 1, -1)
    elif shape == "bottle":
        cv2.rectangle(m, (c - k(0.18), c - k(0.15)), (c + k(0.18), c + k(0.42)), 1, -1)
        cv2.rectangle(m2, (c - k(0.08), c - k(0.4)), (c + k(0.08), c - k(0.15)), 1, -1)
    elif shape == "leafy":
        for _ in range(9):
            cv2.circle(m, (c + int(rng.normal(0, 0.12 * s2)), c + int(rng.normal(0, 0.12 * s2))), k(0.14), 1, -1)
        cv2.rectangle(m2, (c - k(0.04), c + k(0.1)), (c + k(0.04), c + k(0.4)), 1, -1)
    elif shape == "flat":
        pts = (rng.normal(0, 0.2, (8, 2)) * s2 + c).astype(np.int32)
        cv2.fillConvexPoly(m, cv2.convexHull(pts), 1)
    elif shape == "pile":
        for _ in range(40):
            r = abs(rng.normal(0, 0.18))
            a = rng.uniform(0, np.pi)
            cv2.circle(m, (c + int(r * np.cos(a) * s2 * 1.2), c + int(0.25 * s2 - r * np.sin(a) * s2)), k(0.05), 1, -1)
    else:
        raise PerceptionError(f"objects.csv: unknown shape {shape!r}")
    return m.astype(bool), (m2.astype(bool) & ~m.astype(bool)) if shape != "leafy" else m2.astype(bool)


def render_object_patches(n_per_class: int = 50, *, size: int = 32, seed: int = 0,
                          classes=None) -> tuple[np.ndarray, list[str]]:
    """(N, size, size, 3) uint8 BGR object patches and their class names."""
    table = {r["name"]: r for r in object_table()}
    classes = tuple(classes) if classes is not None else tuple(table)
    bad = [c for c in classes if c not in table]
    if bad:
        raise PerceptionError(f"unknown object class(es) {', '.join(bad)}")
    rng = np.random.default_rng(seed)
    s2 = 2 * size
    images, labels = [], []
    for name in classes:
        row = table[name]
        for _ in range(n_per_class):
            bg = np.repeat(_background(rng, s2)[..., None], 3, axis=2) * 0.5 + rng.uniform(40, 110, 3)
            m, m2 = _shape_mask(row["shape"], s2, rng)
            rot = cv2.getRotationMatrix2D((s2 / 2, s2 / 2), rng.uniform(0, 360), rng.uniform(0.7, 1.05))
            rot[:, 2] += rng.uniform(-0.08, 0.08, 2) * s2
            m = cv2.warpAffine(m.astype(np.uint8), rot, (s2, s2)).astype(bool)
            m2 = cv2.warpAffine(m2.astype(np.uint8), rot, (s2, s2)).astype(bool)
            col = np.clip(np.array(row["colour"]) + rng.uniform(-18, 18, 3), 0, 255)
            col2 = np.clip(np.array(row["colour2"]) + rng.uniform(-18, 18, 3), 0, 255)
            fg = np.empty((s2, s2, 3), np.float32)
            fg[:] = col
            yy, xx = np.mgrid[0:s2, 0:s2]
            if row["texture"] == "stripes":
                a = rng.uniform(0, np.pi)
                wave = (np.sin((xx * np.cos(a) + yy * np.sin(a)) / s2 * rng.uniform(15, 30)) > 0.3)
                fg[wave] = 0.5 * col + 0.5 * col2
            elif row["texture"] == "spots":
                for _ in range(int(rng.integers(6, 16))):
                    cv2.circle(fg, (int(rng.integers(0, s2)), int(rng.integers(0, s2))), int(rng.integers(1, 4)),
                               tuple(float(v) for v in col2), -1)
            shade = 0.8 + 0.35 * (1 - np.hypot(xx - s2 * 0.4, yy - s2 * 0.4) / s2)
            img = bg.astype(np.float32)
            img[m] = (fg * shade[..., None])[m]
            img[m2] = (col2 * shade[..., None])[m2]
            img = cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA)
            img = img * rng.uniform(0.8, 1.2) + rng.normal(0, 4, img.shape)
            images.append(np.clip(img, 0, 255).astype(np.uint8))
            labels.append(name)
    return np.stack(images), labels
