"""A second, independent scene generator for consequence detection (issue 23, item 7).

It shares no code with ``perception_plugins.synth`` (the renderer the detector was developed
on): other table textures (cloth weave, cutting mat, marble, slate, pale wood), other lighting
(a vignette, a moving key light, a slow exposure drift, a soft hand shadow), other hands (a
palm ellipse, five finger capsules of random length and spread, an arm from the frame border,
skin tones sampled from a range, shaded), other objects (noisy blobs, rounded boxes and
ellipses with stripes, speckle or two-tone paint) and camera noise (sensor noise, sub-pixel
shake, defocus blur), and the video goes through a real codec: MJPG (OpenCV) or H.264 (PyAV's
libx264, when ``av`` is importable).

``make_scene(kind, seed)`` returns a ``Scene2``: frames (BGR uint8) and the ground truth, the
events that happen in it. Each scene shows one of the six consequences (SPEC §6) done by a hand,
with one or two bystander objects. Events a scene also shows as a side effect (the TRANSFER of
an object that a hand carries into an ASSEMBLE) are listed as ``optional``: a detection of one
is neither a hit nor a false alarm. ``score_scene`` scores detections against a scene,
``score_runs`` sums it over scenes with each kind's precision and recall.
"""
from __future__ import annotations

import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from reasoner.errors import PerceptionError
from reasoner.fileio import atomic_write, read_text

__all__ = [
    "KINDS",
    "GTEvent",
    "Scene2",
    "h264_available",
    "judge_detections",
    "load_truth",
    "make_scene",
    "score_runs",
    "score_scene",
    "split_seeds",
    "write_scene",
]

KINDS = ("DIVIDE", "ASSEMBLE", "CREATE", "CONSUME", "TRANSFER", "DEFORM")
TEXTURES = ("weave", "mat", "marble", "slate", "wood")


@dataclass(frozen=True)
class GTEvent:
    """A consequence over frames ``start..end``; ``optional`` ones may or may not be reported."""
    kind: str
    objects: tuple[str, ...]
    start: int
    end: int
    optional: bool = False


@dataclass(frozen=True, eq=False)
class Scene2:
    kind: str
    seed: int
    frames: tuple = field(repr=False)
    events: tuple[GTEvent, ...]
    size: tuple[int, int]
    fps: float = 30.0
    masks: tuple = field(default=(), repr=False)    # (frame, {name: visible mask}) every ``mask_every`` frames

    def truth_json(self) -> str:
        return json.dumps({"generator": "synth2", "kind": self.kind, "seed": self.seed,
                           "size": list(self.size), "fps": self.fps,
                           "events": [{"kind": e.kind, "objects": list(e.objects), "start": e.start,
                                       "end": e.end, "optional": e.optional} for e in self.events]}, indent=1)


def split_seeds(split: str, n: int) -> list[int]:
    """Seeds of a split: ``dev`` (tuning, calibration) 0.., ``test`` (held out) 5000.."""
    if split not in ("dev", "test"):
        raise PerceptionError(f"synth2: split must be dev or test, got {split!r}")
    return list(range(0 if split == "dev" else 5000, (0 if split == "dev" else 5000) + n))


# --------------------------------------------------------------------------- textures and light

def _smooth_noise(rng, h, w, cell):
    g = rng.random((max(2, h // cell + 2), max(2, w // cell + 2))).astype(np.float32)
    return cv2.resize(g, (w, h), interpolation=cv2.INTER_CUBIC)


def _table(rng, w, h) -> np.ndarray:
    kind = TEXTURES[int(rng.integers(len(TEXTURES)))]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    if kind == "weave":
        base = np.array(rng.uniform([90, 80, 60], [170, 150, 120]), np.float32)   # blue-grey cloth (BGR)
        pat = 0.08 * np.sin(xx * 1.3) * np.sin(yy * 1.3) + 0.05 * _smooth_noise(rng, h, w, 40)
    elif kind == "mat":
        base = np.array(rng.uniform([60, 100, 40], [100, 150, 80]), np.float32)   # green cutting mat
        grid = ((xx.astype(int) % 48 < 2) | (yy.astype(int) % 48 < 2)).astype(np.float32)
        pat = 0.25 * grid + 0.04 * _smooth_noise(rng, h, w, 30)
    elif kind == "marble":
        base = np.array(rng.uniform([200, 200, 200], [235, 235, 235]), np.float32)
        n = _smooth_noise(rng, h, w, 60)
        pat = -0.12 * np.abs(np.sin(6 * n + xx / 90.0)) ** 6
    elif kind == "slate":
        base = np.array(rng.uniform([55, 55, 55], [85, 85, 90]), np.float32)
        pat = 0.1 * _smooth_noise(rng, h, w, 8) + 0.1 * _smooth_noise(rng, h, w, 50)
    else:   # pale, grey-washed wood: its grain along x
        base = np.array(rng.uniform([150, 160, 165], [175, 180, 185]), np.float32)
        phase = _smooth_noise(rng, h, w, 80) * 8
        pat = 0.06 * np.sin(yy / rng.uniform(3, 7) + phase)
    img = base[None, None, :] * (1.0 + pat[:, :, None])
    return np.clip(img, 0, 255)


def _light(rng, w, h, frames):
    """Per-frame multiplicative light fields: vignette × a key light that drifts × exposure."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    r2 = ((xx - w / 2) / w) ** 2 + ((yy - h / 2) / h) ** 2
    vignette = 1.0 - rng.uniform(0.2, 0.5) * r2
    k0 = rng.uniform([0, 0], [w, h])
    k1 = rng.uniform([0, 0], [w, h])
    amp = rng.uniform(0.08, 0.22)
    drift = rng.uniform(0.02, 0.07)
    period = rng.uniform(60, 200)
    out = []
    for t in range(frames):
        k = k0 + (k1 - k0) * t / max(1, frames - 1)
        key = amp * np.exp(-(((xx - k[0]) ** 2 + (yy - k[1]) ** 2) / (2 * (0.45 * w) ** 2)))
        out.append((vignette * (1 - amp / 2 + key) * (1 + drift * np.sin(2 * np.pi * t / period)))[:, :, None])
    return out


# --------------------------------------------------------------------------- objects

_PAINTS = [(40, 40, 200), (40, 170, 230), (200, 90, 30), (60, 170, 60), (150, 60, 150), (30, 200, 200),
           (210, 180, 40), (90, 40, 120), (20, 110, 20), (180, 60, 60)]


def _paint(rng, exclude=()) -> np.ndarray:
    choices = [i for i in range(len(_PAINTS)) if i not in exclude]
    i = int(rng.choice(choices))
    jitter = rng.uniform(-20, 20, 3)
    return np.clip(np.array(_PAINTS[i], np.float32) + jitter, 0, 255), i


def _shape_mask(rng, size: int, kind: str) -> np.ndarray:
    """A binary template (size×size) of a blob, a rounded box or an ellipse."""
    m = np.zeros((size, size), np.uint8)
    c = size / 2
    if kind == "blob":
        n = 14
        ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
        rad = c * 0.8 * (1 + 0.18 * rng.standard_normal(n)).clip(0.6, 1.15)
        pts = np.stack([c + rad * np.cos(ang), c + rad * np.sin(ang)], 1).astype(np.int32)
        cv2.fillPoly(m, [cv2.convexHull(pts)], 1)
    elif kind == "box":
        a, b = int(c * rng.uniform(0.55, 0.85)), int(c * rng.uniform(0.45, 0.85))
        r = int(min(a, b) * 0.35)
        cv2.rectangle(m, (int(c - a + r), int(c - b)), (int(c + a - r), int(c + b)), 1, -1)
        cv2.rectangle(m, (int(c - a), int(c - b + r)), (int(c + a), int(c + b - r)), 1, -1)
        for sx in (-1, 1):
            for sy in (-1, 1):
                cv2.circle(m, (int(c + sx * (a - r)), int(c + sy * (b - r))), r, 1, -1)
    else:
        cv2.ellipse(m, (int(c), int(c)), (int(c * rng.uniform(0.6, 0.9)), int(c * rng.uniform(0.45, 0.8))),
                    float(rng.uniform(0, 180)), 0, 360, 1, -1)
    return m.astype(bool)


@dataclass
class _Obj:
    name: str
    template: np.ndarray        # bool, size×size
    texture: np.ndarray         # float32 size×size×3
    x: float
    y: float
    visible: bool = True
    sx: float = 1.0             # DEFORM: squash factors
    sy: float = 1.0
    tint: float = 0.0           # DEFORM: colour change 0..1 toward ``tint_to``
    tint_to: np.ndarray | None = None


def _make_obj(rng, name, size, x, y, exclude=()) -> tuple[_Obj, int]:
    kind = ("blob", "box", "ellipse")[int(rng.integers(3))]
    t = _shape_mask(rng, size, kind)
    colour, idx = _paint(rng, exclude)
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    style = int(rng.integers(3))
    if style == 0:      # stripes
        pat = 0.12 * np.sign(np.sin((xx + yy) / rng.uniform(3, 6)))
    elif style == 1:    # speckle
        pat = 0.15 * (rng.random((size, size)) - 0.5)
    else:               # two-tone (a label)
        pat = np.where(np.abs(yy - size / 2) < size * 0.12, 0.25, 0.0)
    shade = 1.1 - 0.3 * (yy / size) - 0.1 * (xx / size)
    tex = colour[None, None, :] * (shade * (1 + pat))[:, :, None]
    return _Obj(name, t, np.clip(tex, 0, 255).astype(np.float32), x, y), idx


def _warped(o: _Obj):
    """(mask, texture) of the object at its current squash, centred at (0, 0) of its own box."""
    s = o.template.shape[0]
    if o.sx == 1.0 and o.sy == 1.0:
        return o.template, o.texture
    w, h = max(2, round(s * o.sx)), max(2, round(s * o.sy))
    m = cv2.resize(o.template.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST).astype(bool)
    tex = cv2.resize(o.texture, (w, h), interpolation=cv2.INTER_LINEAR)
    return m, tex


def _paste(canvas, mask, tex, cx, cy, shadow=True, out=None):
    h, w = mask.shape
    H, W = canvas.shape[:2]
    x0, y0 = round(cx - w / 2), round(cy - h / 2)
    xa, ya, xb, yb = max(0, x0), max(0, y0), min(W, x0 + w), min(H, y0 + h)
    if xa >= xb or ya >= yb:
        return
    m = mask[ya - y0:yb - y0, xa - x0:xb - x0]
    if shadow:   # a contact shadow, down-right
        sh = cv2.GaussianBlur(mask.astype(np.float32), (0, 0), max(1.0, w / 25))
        dx, dy = max(1, w // 20), max(1, h // 14)
        sx0, sy0 = x0 + dx, y0 + dy
        sxa, sya, sxb, syb = max(0, sx0), max(0, sy0), min(W, sx0 + w), min(H, sy0 + h)
        if sxa < sxb and sya < syb:
            canvas[sya:syb, sxa:sxb] *= (1 - 0.35 * sh[sya - sy0:syb - sy0, sxa - sx0:sxb - sx0])[:, :, None]
    region = canvas[ya:yb, xa:xb]
    region[m] = tex[ya - y0:yb - y0, xa - x0:xb - x0][m]
    if out is not None:
        out[ya:yb, xa:xb] |= m


# --------------------------------------------------------------------------- hands

def _skin(rng) -> np.ndarray:
    """A skin tone (BGR) inside the YCrCb skin box, from pale to dark."""
    for _ in range(100):
        y = rng.uniform(90, 200)
        cr = rng.uniform(145, 168)
        cb = rng.uniform(90, 118)
        ycc = np.uint8([[[y, cr, cb]]])
        bgr = cv2.cvtColor(ycc, cv2.COLOR_YCrCb2BGR)[0, 0].astype(np.float32)
        return bgr
    raise AssertionError("unreachable")


@dataclass
class _Hand:
    skin: np.ndarray
    entry: tuple[float, float]        # where the arm enters (frame border)
    size: float                       # palm radius in pixels
    fingers: np.ndarray               # 5 × (angle offset, length factor)
    open_: float = 1.0                # 1 open, 0 closed (fist)


def _draw_hand(canvas, hand: _Hand, palm: tuple[float, float], shadow_light: float = 0.3):
    H, W = canvas.shape[:2]
    px, py = palm
    ex, ey = hand.entry
    ang = np.arctan2(py - ey, px - ex)      # the arm points from the entry to the palm
    if np.hypot(px - ex, py - ey) < hand.size or not (0 <= px < W and 0 <= py < H):
        ang = np.arctan2(H / 2 - ey, W / 2 - ex)   # out of view or at the border: towards the centre
    r = hand.size
    m = np.zeros((H, W), np.uint8)
    # arm: from outside the border to the wrist
    wx, wy = px - 0.9 * r * np.cos(ang), py - 0.9 * r * np.sin(ang)
    far = (px - 2 * (H + W) * np.cos(ang), py - 2 * (H + W) * np.sin(ang))   # beyond the border
    cv2.line(m, (int(far[0]), int(far[1])), (int(wx), int(wy)), 1, int(1.5 * r))
    cv2.ellipse(m, (int(px), int(py)), (int(r), int(0.85 * r)), float(np.degrees(ang)), 0, 360, 1, -1)
    for i, (off, length) in enumerate(hand.fingers):
        a = ang + off
        base = (px + 0.7 * r * np.cos(a), py + 0.7 * r * np.sin(a))
        ln = r * length * (0.35 + 0.65 * hand.open_)
        tip = (base[0] + ln * np.cos(a), base[1] + ln * np.sin(a))
        cv2.line(m, (int(base[0]), int(base[1])), (int(tip[0]), int(tip[1])), 1, max(2, int(r * (0.34 if i else 0.4))))
    mb = m.astype(bool)
    # soft shadow of the hand on what lies below
    sh = cv2.GaussianBlur(m.astype(np.float32), (0, 0), max(2.0, r / 2))
    sh = np.roll(sh, (int(r / 3), int(r / 4)), axis=(0, 1))
    canvas *= (1 - shadow_light * sh)[:, :, None]
    yy, xx = np.nonzero(mb)
    shade = 1.05 - 0.25 * (((xx - px) * np.cos(ang + 1.2) + (yy - py) * np.sin(ang + 1.2)) / (3 * r)).clip(-1, 1)
    canvas[yy, xx] = hand.skin[None, :] * shade[:, None]
    return mb


def _new_hand(rng, w, h, side: str | None = None) -> _Hand:
    side = side or ("bottom", "right", "left")[int(rng.integers(3))]
    if side == "bottom":
        entry = (rng.uniform(0.3, 0.7) * w, h + 5)
    elif side == "right":
        entry = (w + 5, rng.uniform(0.4, 0.9) * h)
    else:
        entry = (-5, rng.uniform(0.4, 0.9) * h)
    size = rng.uniform(0.045, 0.06) * min(w, h) * 1.6
    offs = np.array([-1.1, -0.45, -0.12, 0.2, 0.52]) + rng.normal(0, 0.06, 5)
    lens = np.array([0.9, 1.35, 1.5, 1.4, 1.1]) * rng.uniform(0.85, 1.15, 5)
    return _Hand(_skin(rng), entry, size, np.stack([offs, lens], 1))


# --------------------------------------------------------------------------- scripts

def _ease(a: float) -> float:
    a = min(1.0, max(0.0, a))
    return a * a * (3 - 2 * a)


def _lerp(p, q, a):
    a = _ease(a)
    return (p[0] + (q[0] - p[0]) * a, p[1] + (q[1] - p[1]) * a)


def make_scene(kind: str, seed: int = 0, width: int = 640, height: int = 360, frames: int = 96,
               mask_every: int = 6) -> Scene2:
    """One scene showing ``kind`` (see the module doc); deterministic in ``seed``. ``masks``
    holds every ``mask_every``-th frame's visible object masks (what hands and other objects
    leave of them)."""
    if kind not in KINDS:
        raise PerceptionError(f"synth2: unknown consequence kind {kind!r} (known: {', '.join(KINDS)})")
    if width < 160 or height < 90 or frames < 60:
        raise PerceptionError(f"synth2: scenes need at least 160×90 pixels and 60 frames, got {width}×{height}, {frames}")
    rng = np.random.default_rng([seed, KINDS.index(kind), 23])
    w, h, T = width, height, frames
    table = _table(rng, w, h)
    light = _light(rng, w, h, T)
    size = int(rng.uniform(0.17, 0.23) * min(w, h))
    used: list[int] = []
    objs: list[_Obj] = []

    def obj(name, x, y, sz=size):
        o, i = _make_obj(rng, name, sz, x, y, exclude=used)
        used.append(i)
        objs.append(o)
        return o

    # layout: the main object left or right of centre, one or two bystanders out of the way
    left = bool(rng.integers(2))
    mx = w * (0.3 if left else 0.62)
    my = h * rng.uniform(0.35, 0.55)
    hand = _new_hand(rng, w, h)
    n_by = int(rng.integers(1, 3))
    # the phases (frames): reach, act, leave
    t_act0, t_act1, t_leave = int(0.3 * T), int(0.62 * T), int(0.85 * T)
    ex, ey = hand.entry
    d = np.array([ex - w / 2, ey - h / 2])
    d /= np.linalg.norm(d)
    off = (ex + d[0] * 4 * hand.size, ey + d[1] * 4 * hand.size)     # the hand out of view

    def grip(x, y):   # the palm over the object's edge on the arm's side: it hides part of it
        u = np.array([ex - x, ey - y])
        u /= max(1e-6, np.linalg.norm(u))
        return (x + u[0] * 0.42 * size, y + u[1] * 0.42 * size)

    events: list[GTEvent] = []
    a = obj("A", mx, my)
    script = {}
    if kind == "TRANSFER":
        dest = (mx + (0.3 if left else -0.3) * w, my + rng.uniform(-0.1, 0.1) * h)
        script = {"path": [(off, 0), (grip(mx, my), t_act0), (grip(*dest), t_act1), (off, t_leave)],
                      "carry": (a, t_act0, t_act1, dest)}
        events.append(GTEvent("TRANSFER", ("A",), t_act0, t_act1))
    elif kind == "ASSEMBLE":
        bx = mx + (0.3 if left else -0.3) * w
        b = obj("B", bx, my)
        dest = (bx - (1 if left else -1) * 0.8 * size, my)
        script = {"path": [(off, 0), (grip(mx, my), t_act0), (grip(*dest), t_act1), (off, t_leave)],
                      "carry": (a, t_act0, t_act1, dest)}
        events.append(GTEvent("ASSEMBLE", ("A", b.name), t_act1 - 8, t_act1 + 8))
        events.append(GTEvent("TRANSFER", ("A",), t_act0, t_act1, optional=True))
    elif kind == "DIVIDE":
        # the hand takes the far half of A away: A breaks into two pieces that come apart
        cut = a.template.shape[1] // 2
        keep, half = a.template.copy(), a.template.copy()
        if left:
            keep[:, cut:], half[:, :cut] = False, False
        else:
            keep[:, :cut], half[:, cut:] = False, False
        a.template = keep
        objs.append(_Obj("A2", half, a.texture.copy(), a.x, a.y))
        dest = (a.x + (0.25 if left else -0.25) * w, a.y + rng.uniform(-0.08, 0.08) * h)
        side = 0.3 * size if left else -0.3 * size
        script = {"path": [(off, 0), (grip(a.x + side, a.y), t_act0), (grip(dest[0] + side, dest[1]), t_act1),
                            (off, t_leave)], "carry": (objs[-1], t_act0, t_act1, dest)}
        events.append(GTEvent("DIVIDE", ("A",), t_act0, t_act0 + 16))
        events.append(GTEvent("TRANSFER", ("A2",), t_act0, t_act1, optional=True))
    elif kind == "CREATE":
        # the hand brings an object hidden in its fist and sets it down
        a.visible = False
        script = {"path": [(off, 0), ((mx, my), t_act0), ((mx, my), t_act0 + 5), (grip(mx, my), t_act0 + 9),
                            (off, t_act1)], "reveal": (a, t_act0 + 4)}
        events.append(GTEvent("CREATE", ("A",), t_act0 + 4, t_act1 + 8))
    elif kind == "CONSUME":
        # the hand closes over the object and takes it away in its fist
        script = {"path": [(off, 0), (grip(mx, my), t_act0 - 4), ((mx, my), t_act0), ((mx, my), t_act0 + 6),
                            (off, t_act1)], "hide": (a, t_act0 + 4)}
        events.append(GTEvent("CONSUME", ("A",), t_act0, t_act0 + 16))
    else:   # DEFORM: the hand presses the object flat (or, half the time, it changes colour untouched)
        if rng.integers(2):
            script = {"path": [(off, 0), (grip(mx, my), t_act0), ((mx, my + 0.1 * size), t_act1 - 6),
                                (off, t_leave)], "squash": (a, t_act0, t_act1 - 6)}
        else:
            a.tint_to = _paint(rng, exclude=used)[0][None, None, :] * np.ones_like(a.texture)
            script = {"path": [(off, 0), (off, T)], "tint": (a, t_act0, t_act1), "hand": False}
        events.append(GTEvent("DEFORM", ("A",), t_act0, t_act1))
    # bystanders: away from the main object and the hand's path
    for k in range(n_by):
        for _ in range(60):
            bx, by = rng.uniform(0.12, 0.88) * w, rng.uniform(0.2, 0.8) * h
            if all(np.hypot(bx - o.x, by - o.y) > 1.7 * size for o in objs) and not _on_path(script, bx, by, size):
                obj(f"Z{k}", bx, by, int(size * rng.uniform(0.7, 0.95)))
                break
    out, masks = [], []
    noise_sigma = rng.uniform(2.0, 6.0)
    blur = rng.uniform(0.0, 1.1)
    shake = rng.uniform(0.2, 0.9)
    path = script["path"]
    for t in range(T):
        palm = _along(path, t)
        hand.open_ = 1.0
        if "carry" in script:
            o, t0, t1, dest = script["carry"]
            if t == t0:
                start_xy = (o.x, o.y)
            if t0 <= t <= t1:
                o.x, o.y = _lerp(start_xy, dest, (t - t0) / max(1, t1 - t0))
                hand.open_ = 0.5
        if "reveal" in script:
            o, tr = script["reveal"]
            o.visible = t >= tr
            hand.open_ = 0.15 if t < tr else 1.0
        if "hide" in script:
            o, th = script["hide"]
            o.visible = t < th
            hand.open_ = 1.0 if t < th - 2 else 0.15
        if "squash" in script:
            o, t0, t1 = script["squash"]
            a_ = _ease((t - t0) / max(1, t1 - t0))
            o.sx, o.sy = 1 + 0.45 * a_, 1 - 0.45 * a_
        if "tint" in script:
            o, t0, t1 = script["tint"]
            o.tint = _ease((t - t0) / max(1, t1 - t0))
        canvas = table.copy()
        shown: dict = {}
        for o in objs:
            if not o.visible:
                continue
            m, tex = _warped(o)
            if o.tint_to is not None and o.tint > 0:
                tex = (1 - o.tint) * tex + o.tint * cv2.resize(o.tint_to, (tex.shape[1], tex.shape[0]))
            vis = np.zeros((h, w), bool) if t % mask_every == 0 else None
            _paste(canvas, m, tex, o.x, o.y, out=vis)
            if vis is not None:
                for other in shown.values():
                    other &= ~vis
                shown[o.name] = vis
        if script.get("hand", True):
            hand_mask = _draw_hand(canvas, hand, palm)
            for vis in shown.values():
                vis &= ~hand_mask
        canvas *= light[t]
        # camera: shake (sub-pixel), defocus, sensor noise
        dx, dy = rng.normal(0, shake, 2)
        canvas = cv2.warpAffine(canvas, np.float32([[1, 0, dx], [0, 1, dy]]), (w, h), borderMode=cv2.BORDER_REFLECT)
        if blur > 0.3:
            canvas = cv2.GaussianBlur(canvas, (0, 0), blur)
        canvas += rng.normal(0, noise_sigma, canvas.shape).astype(np.float32)
        out.append(np.clip(canvas, 0, 255).astype(np.uint8))
        if shown:
            masks.append((t, {k: v for k, v in shown.items() if v.any()}))
    return Scene2(kind, seed, tuple(out), tuple(events), (w, h), masks=tuple(masks))


def _along(path, t):
    for (p, t0), (q, t1) in itertools.pairwise(path):
        if t0 <= t <= t1:
            return _lerp(p, q, (t - t0) / max(1, t1 - t0))
    return path[-1][0]


def _on_path(script, x, y, size) -> bool:
    pts = [p for p, _ in script.get("path", [])]
    if "carry" in script:
        pts.append(script["carry"][3])
    for p, q in itertools.pairwise(pts):
        for a in np.linspace(0, 1, 12):
            if np.hypot(x - (p[0] + (q[0] - p[0]) * a), y - (p[1] + (q[1] - p[1]) * a)) < 1.6 * size:
                return True
    return False


# --------------------------------------------------------------------------- files

def h264_available() -> bool:
    """Whether H.264 can be written here (PyAV with libx264; the local OpenCV cannot)."""
    try:
        import av
    except ImportError:
        return False
    return "libx264" in av.codecs_available


def write_scene(scene: Scene2, path, codec: str = "mjpg") -> Path:
    """Write the scene's video (``mjpg``: .avi through OpenCV; ``h264``: .mp4 through PyAV) and its
    ground truth beside it (``<path>.json``); returns the video's path."""
    path = Path(path)
    h, w = scene.frames[0].shape[:2]
    if codec == "mjpg":
        tmp = path.with_name(f".{path.stem}.tmp.avi")
        wr = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"MJPG"), scene.fps, (w, h))
        if not wr.isOpened():
            raise PerceptionError("OpenCV cannot open an MJPG writer", source=str(path))
        try:
            for f in scene.frames:
                wr.write(f)
        finally:
            wr.release()
        tmp.replace(path)
    elif codec == "h264":
        if not h264_available():
            raise PerceptionError("H.264 needs PyAV with libx264 (pip install av)", source=str(path))
        import av
        tmp = path.with_name(f".{path.stem}.tmp.mp4")
        with av.open(str(tmp), "w") as box:
            st = box.add_stream("libx264", rate=round(scene.fps))
            st.width, st.height, st.pix_fmt = w, h, "yuv420p"
            st.options = {"crf": "26", "preset": "veryfast"}
            for f in scene.frames:
                for pkt in st.encode(av.VideoFrame.from_ndarray(f, format="bgr24")):
                    box.mux(pkt)
            for pkt in st.encode():
                box.mux(pkt)
        tmp.replace(path)
    else:
        raise PerceptionError(f"synth2: codec must be mjpg or h264, got {codec!r}")
    atomic_write(path.with_name(path.name + ".json"), scene.truth_json())
    return path


def load_truth(path) -> tuple[GTEvent, ...]:
    """The events of a scene written by ``write_scene`` (its video path or the JSON's)."""
    p = Path(path)
    if p.suffix != ".json":
        p = p.with_name(p.name + ".json")
    try:
        data = json.loads(read_text(p))
        return tuple(GTEvent(e["kind"], tuple(e["objects"]), int(e["start"]), int(e["end"]), bool(e.get("optional")))
                     for e in data["events"])
    except (KeyError, TypeError, ValueError) as exc:
        raise PerceptionError(f"synth2 ground truth is malformed: {exc}", source=str(p)) from None


def judge_detections(events, detections, tolerance: int = 8) -> list[bool | None]:
    """Per detection (in the order given): True when it hits a required event of its kind whose
    span (widened by ``tolerance`` frames) it overlaps, one to one in order of start; None when
    it overlaps only an optional event of its kind (ignored); False otherwise (a false alarm, a
    second report of a matched event too)."""
    out: list[bool | None] = [False] * len(detections)
    for kind in KINDS:
        req = sorted((e for e in events if e.kind == kind and not e.optional), key=lambda e: e.start)
        opt = [e for e in events if e.kind == kind and e.optional]
        order = sorted((i for i, d in enumerate(detections) if _kind(d) == kind), key=lambda i: detections[i].start)
        used = set()
        for i in order:
            d = detections[i]
            j = next((k for k, e in enumerate(req) if k not in used and
                      d.start <= e.end + tolerance and d.end >= e.start - tolerance), None)
            if j is not None:
                used.add(j)
                out[i] = True
            elif any(d.start <= e.end + tolerance and d.end >= e.start - tolerance for e in opt):
                out[i] = None
    return out


def score_scene(events, detections, tolerance: int = 8) -> dict[str, tuple[int, int, int]]:
    """Per kind (hits, false alarms, misses), from ``judge_detections``."""
    detections = list(detections)
    verdicts = judge_detections(events, detections, tolerance)
    out = {}
    for kind in KINDS:
        mine = [v for d, v in zip(detections, verdicts) if _kind(d) == kind]
        hits = sum(1 for v in mine if v is True)
        required = sum(1 for e in events if e.kind == kind and not e.optional)
        out[kind] = (hits, sum(1 for v in mine if v is False), required - hits)
    return out


def score_runs(runs, tolerance: int = 8) -> dict[str, tuple[int, int, int, float, float]]:
    """Per kind (hits, false alarms, misses, precision, recall) of ``score_scene`` summed over
    ``runs`` of (events, detections); a ratio with nothing to count is NaN."""
    tot = {k: [0, 0, 0] for k in KINDS}
    for events, detections in runs:
        for k, v in score_scene(events, detections, tolerance).items():
            for i in range(3):
                tot[k][i] += v[i]
    return {k: (h, fa, m, h / (h + fa) if h + fa else float("nan"), h / (h + m) if h + m else float("nan"))
            for k, (h, fa, m) in tot.items()}


def _kind(d) -> str:
    k = d.kind
    return getattr(k, "value", k)
