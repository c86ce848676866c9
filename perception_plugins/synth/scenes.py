"""Scene scripts: what happens in each synthetic video, frame by frame, and its ground truth.

Each scene is a function ``(rng, opts) -> Script``; ``render(script, ...)`` turns a script into
frames, per-object masks and a ``GroundTruth``. Geometry is designed on a 320×240 canvas and
scaled to the requested size; times are fractions of the video length, jittered by the seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from reasoner.errors import PerceptionError
from reasoner.observations import Triplet

from .groundtruth import Event
from .render import Sprite, ellipse_sprite, rect_sprite, textured

__all__ = ["SceneOptions", "Script", "HandState", "SCENES", "KITCHEN"]

KITCHEN = "kitchen"


#: Bounds of the scene options: frames per second; noise σ in grey levels (255 saturates every
#: pixel); lighting drift, the gain's amplitude (1 ± drift: above 1 the gain turns negative).
MAX_FPS = 1000.0
MAX_NOISE = 255.0
MAX_DRIFT = 1.0


@dataclass(frozen=True)
class SceneOptions:
    """Size, length and nuisance levels of a rendered scene."""
    width: int = 320
    height: int = 240
    frames: int = 60
    fps: float = 30.0
    noise: float | None = None        # Gaussian σ in grey levels; None: drawn from [2, 6] by seed
    drift: float | None = None        # lighting gain amplitude; None: drawn from [0.02, 0.08]
    occlusion: bool = True            # hands pass over the objects they handle

    def __post_init__(self):
        if not (48 <= self.width <= 4096 and 36 <= self.height <= 4096):
            raise PerceptionError(f"scene size {self.width}×{self.height} out of range (48×36 .. 4096×4096)")
        if self.frames < 12:
            raise PerceptionError(f"a scene needs at least 12 frames, got {self.frames}")
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise PerceptionError(f"fps must be a positive number, got {self.fps}")
        if not 1 <= self.fps <= MAX_FPS:   # OpenCV's video writers refuse fps < 1
            raise PerceptionError(f"fps must be in 1..{MAX_FPS}, got {self.fps}")
        for name, top in (("noise", MAX_NOISE), ("drift", MAX_DRIFT)):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0):
                raise PerceptionError(f"{name} must be a non-negative number, got {value}")
            if value is not None and value > top:   # past it the frame is saturated (and float32 overflows)
                raise PerceptionError(f"{name} must be at most {top}, got {value}")


@dataclass(frozen=True)
class HandState:
    """A hand in one frame: palm centre (pixels), grasp type (ImageGrasp value), held object."""
    palm: tuple[float, float]
    grasp: str = "rest_or_extension"
    holding: str | None = None


@dataclass
class Script:
    """Per frame: object layers ``(name, sprite, cx, cy)`` (drawn in order) and hand states;
    plus the scene's events, triplets and tool layers (drawn with the hands)."""
    kind: str
    frames: list = field(default_factory=list)          # list[list[(name, Sprite, cx, cy)]]
    hands: list = field(default_factory=list)           # list[dict[str, HandState]]
    tools: list = field(default_factory=list)           # list[list[(name, Sprite, cx, cy)]] over hands? no: under
    events: list = field(default_factory=list)
    triplets: list = field(default_factory=list)
    hand_size: float = 21.0


def _smooth(a: float) -> float:
    a = min(1.0, max(0.0, a))
    return a * a * (3 - 2 * a)


def _path(keys, t: float) -> tuple[float, float]:
    """Position at frame ``t`` along key frames ``[(frame, x, y), ...]`` (smoothstep between)."""
    if t <= keys[0][0]:
        return keys[0][1], keys[0][2]
    for (f0, x0, y0), (f1, x1, y1) in zip(keys, keys[1:]):
        if t <= f1:
            a = _smooth((t - f0) / max(1e-9, f1 - f0))
            return x0 + a * (x1 - x0), y0 + a * (y1 - y0)
    return keys[-1][1], keys[-1][2]


class _Ctx:
    """Scale, timing and jitter helpers shared by the scene functions."""

    def __init__(self, rng: np.random.Generator, opts: SceneOptions):
        self.rng, self.o = rng, opts
        self.s = min(opts.width / 320.0, opts.height / 240.0)
        self.n = opts.frames

    def p(self, x: float, y: float, jitter: float = 0.0) -> tuple[float, float]:
        j = self.rng.uniform(-jitter, jitter, 2) if jitter else (0.0, 0.0)
        return (x + j[0]) * self.o.width / 320.0, (y + j[1]) * self.o.height / 240.0

    def f(self, frac: float, jitter: float = 0.0) -> int:
        if jitter:
            frac += self.rng.uniform(-jitter, jitter)
        return int(round(min(0.97, max(0.03, frac)) * (self.n - 1)))

    def colour(self, bgr, j: float = 12.0):
        return tuple(float(np.clip(c + self.rng.uniform(-j, j), 0, 255)) for c in bgr)

    def tile(self, hx: float, hy: float, colour, **kw) -> np.ndarray:
        h, w = int(2 * hy * self.s) + 4, int(2 * hx * self.s) + 4
        return textured(self.rng, h, w, self.colour(colour), **kw)


def _rest_hand(c: _Ctx, side: str) -> tuple[float, float]:
    return c.p(20, 250) if side == "left" else c.p(300, 250)


def _hands(c: _Ctx, left=None, right=None) -> dict:
    out = {}
    for name, side, st in (("LeftHand", "left", left), ("RightHand", "right", right)):
        out[name] = st if st is not None else HandState(_rest_hand(c, side))
    return out


def _held(c: _Ctx, t: int, keys, grasp_at: int, release_at: int, grasp: str, obj: str) -> HandState:
    palm = _path(keys, t)
    if grasp_at <= t < release_at:
        return HandState(palm, grasp, obj)
    return HandState(palm)


# ---------------------------------------------------------------------------------- scenes

def scene_divide(rng: np.random.Generator, o: SceneOptions) -> Script:
    """A cucumber cut in two by a knife held in the right hand; one piece slides away."""
    c = _Ctx(rng, o)
    sc = Script("divide", hand_size=21 * c.s)
    hx, hy = rng.uniform(52, 64), rng.uniform(13, 17)
    cuc = ellipse_sprite(c.tile(hx + 4, hy + 3, (50, 150, 60), stripes=5.0, spots=0.4), (hx * c.s, hy * c.s))
    cx, cy = c.p(160, 135, 12)
    cut_col = cuc.alpha.shape[1] // 2 + int(rng.uniform(-0.2, 0.2) * hx * c.s)
    left, right = cuc.split(cut_col)
    blade = rect_sprite(textured(rng, int(46 * c.s) + 4, int(4 * c.s) + 4, (185, 185, 190), contrast=4),
                        (1.2 * c.s, 22 * c.s))
    xcut = cx - cuc.alpha.shape[1] / 2 + cut_col
    t_down, t_cut, t_sep = c.f(0.28, 0.04), c.f(0.45, 0.04), c.f(0.62, 0.04)
    sep = rng.uniform(12, 18) * c.s
    top, through = cy - hy * c.s - 26 * c.s, cy + hy * c.s - 20 * c.s
    keys = [(0, *c.p(300, -30)), (t_down, xcut, top), (t_cut, xcut, through), (t_sep, xcut, top),
            (o.frames, *c.p(330, -40))]
    for t in range(o.frames):
        dx = sep * _smooth((t - t_cut) / max(1, t_sep - t_cut)) if t > t_cut else 0.0
        sc.frames.append([("Cucumber", left, cx, cy), ("Cucumber", right, cx + dx, cy)])
        palm = _path(keys, t)
        sc.tools.append([("Knife", blade, palm[0], palm[1] + 24 * c.s)])
        sc.hands.append(_hands(c, right=HandState(palm, "power_cylindrical", "Knife")))
    sc.events.append(Event("DIVIDE", ("Cucumber",), t_cut, min(o.frames - 1, t_cut + max(3, (t_sep - t_cut) // 2))))
    return sc


def scene_assemble(rng: np.random.Generator, o: SceneOptions) -> Script:
    """Two breads: the right hand carries one onto the other."""
    c = _Ctx(rng, o)
    sc = Script("assemble", hand_size=21 * c.s)
    colour = (35, 165, 205)
    hx, hy = rng.uniform(26, 32), rng.uniform(20, 25)
    a = rect_sprite(c.tile(hx + 2, hy + 2, colour, spots=0.8), (hx * c.s, hy * c.s), 7 * c.s)
    b = rect_sprite(c.tile(hx + 2, hy + 2, colour, spots=0.8), (hx * c.s, hy * c.s), 7 * c.s)
    pa, pb = c.p(105, 150, 12), c.p(235, 110, 12)
    goal = (pa[0] + rng.uniform(6, 14) * c.s, pa[1] - rng.uniform(6, 14) * c.s)
    t_grasp, t_place, t_leave = c.f(0.22, 0.03), c.f(0.62, 0.04), c.f(0.82, 0.03)
    keys = [(0, *c.p(330, 260)), (t_grasp, pb[0], pb[1]), (t_place, *goal), (t_leave, goal[0] + 10, goal[1]),
            (o.frames, *c.p(340, 270))]
    contact = None
    span_x, span_y = 2 * hx * c.s, 2 * hy * c.s
    for t in range(o.frames):
        palm = _path(keys, t)
        posb = palm if t_grasp <= t < t_place else (pb if t < t_grasp else goal)
        if contact is None and abs(posb[0] - pa[0]) <= span_x + 1 and abs(posb[1] - pa[1]) <= span_y + 1:
            contact = t
        sc.frames.append([("BreadA", a, *pa), ("BreadB", b, *posb)])
        sc.hands.append(_hands(c, right=_held(c, t, keys, t_grasp, t_place, "power_spherical", "BreadB")))
    contact = t_place if contact is None else contact
    sc.events.append(Event("TRANSFER", ("BreadB",), t_grasp, contact))
    sc.events.append(Event("ASSEMBLE", ("BreadA", "BreadB"), contact, t_place))
    return sc


def _cup(c: _Ctx, rng) -> Sprite:
    r = rng.uniform(18, 23)
    tile = c.tile(r + 2, r + 2, (170, 90, 40), contrast=8)
    h, w = tile.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    rr = np.hypot(xx - w / 2, yy - h / 2)
    tile[rr < 0.6 * r * c.s] *= 0.55  # the cup's dark inside
    return ellipse_sprite(tile, (r * c.s, r * c.s))


def scene_transfer(rng: np.random.Generator, o: SceneOptions) -> Script:
    """A cup carried across the table by the right hand."""
    c = _Ctx(rng, o)
    sc = Script("transfer", hand_size=21 * c.s)
    cup = _cup(c, rng)
    start, goal = c.p(85, 140, 15), c.p(235, 125, 15)
    t_grasp, t_place, t_leave = c.f(0.22, 0.03), c.f(0.68, 0.04), c.f(0.85, 0.03)
    keys = [(0, *c.p(330, 260)), (t_grasp, *start), (t_place, *goal), (t_leave, goal[0] + 20, goal[1] + 30),
            (o.frames, *c.p(340, 270))]
    for t in range(o.frames):
        palm = _path(keys, t)
        pos = palm if t_grasp <= t < t_place else (start if t < t_grasp else goal)
        sc.frames.append([("Cup", cup, *pos)])
        sc.hands.append(_hands(c, right=_held(c, t, keys, t_grasp, t_place, "power_cylindrical", "Cup")))
    sc.events.append(Event("TRANSFER", ("Cup",), t_grasp, t_place))
    return sc


def scene_deform(rng: np.random.Generator, o: SceneOptions) -> Script:
    """A book opened in place: its outline doubles in width and white pages appear."""
    c = _Ctx(rng, o)
    sc = Script("deform", hand_size=21 * c.s)
    hx, hy = rng.uniform(24, 30), rng.uniform(30, 36)
    cover = c.colour((120, 75, 30))
    pos = c.p(160, 125, 12)
    t0, t1 = c.f(0.3, 0.04), c.f(0.62, 0.04)
    big = c.tile(2 * hx + 3, hy + 3, cover, contrast=8)
    pages = textured(rng, *big.shape[:2], c.colour((225, 230, 232), 6), stripes=9.0, contrast=4)
    keys = [(0, *c.p(330, 260)), (t0, pos[0] + hx * c.s, pos[1] + 0.5 * hy * c.s),
            (t1, pos[0] + 1.9 * hx * c.s, pos[1] + 0.5 * hy * c.s), (o.frames, *c.p(340, 270))]
    H, W = big.shape[:2]
    for t in range(o.frames):
        a = _smooth((t - t0) / max(1, t1 - t0))
        tile = big.copy()
        white = int(a * 3.0 * hx * c.s)
        x_mid = W // 2
        tile[:, x_mid - white // 2: x_mid + white // 2 + 1] = pages[:, x_mid - white // 2: x_mid + white // 2 + 1]
        book = rect_sprite(tile, ((1 + a) * hx * c.s, hy * c.s), 2 * c.s)
        sc.frames.append([("Book", book, *pos)])
        holding = "Book" if t0 - 2 <= t <= t1 else None
        sc.hands.append(_hands(c, right=HandState(_path(keys, t), "precision_lumbrical" if holding else
                                                  "rest_or_extension", holding)))
    sc.events.append(Event("DEFORM", ("Book",), t0, t1))
    return sc


def _box(c: _Ctx, rng) -> Sprite:
    hx, hy = rng.uniform(16, 21), rng.uniform(14, 18)
    return rect_sprite(c.tile(hx + 2, hy + 2, (20, 200, 230), stripes=3.0), (hx * c.s, hy * c.s), 3 * c.s)


def _plate(c: _Ctx, rng) -> tuple[str, Sprite, float, float]:
    r = rng.uniform(20, 26)
    plate = ellipse_sprite(c.tile(r + 2, r + 2, (200, 200, 120), contrast=6), (r * c.s, 0.8 * r * c.s))
    return ("Plate", plate, *c.p(80, 90, 10))


def _bbox_inside(sprite: Sprite, pos, o: SceneOptions) -> bool:
    h, w = sprite.alpha.shape
    return pos[0] - w / 2 >= 2 and pos[0] + w / 2 <= o.width - 2 and pos[1] - h / 2 >= 2 and pos[1] + h / 2 <= o.height - 2


def scene_create(rng: np.random.Generator, o: SceneOptions) -> Script:
    """A box carried into view by the right hand and put down beside a plate."""
    c = _Ctx(rng, o)
    sc = Script("create", hand_size=21 * c.s)
    box, plate = _box(c, rng), _plate(c, rng)
    goal = c.p(200, 150, 15)
    t_place, t_leave = c.f(0.45, 0.04), c.f(0.7, 0.04)
    keys = [(0, *c.p(390, goal[1] * 240 / o.height - 10)), (t_place, *goal), (t_leave, *c.p(340, 260)),
            (o.frames, *c.p(350, 270))]
    seen = None
    for t in range(o.frames):
        palm = _path(keys, t)
        pos = palm if t < t_place else goal
        if seen is None and _bbox_inside(box, pos, o):
            seen = t
        sc.frames.append([plate, ("Box", box, *pos)])
        sc.hands.append(_hands(c, right=_held(c, t, keys, 0, t_place, "power_spherical", "Box")))
    seen = t_place if seen is None else seen
    sc.events.append(Event("CREATE", ("Box",), seen, seen))
    if t_place - seen >= 5:
        sc.events.append(Event("TRANSFER", ("Box",), seen, t_place))
    return sc


def scene_consume(rng: np.random.Generator, o: SceneOptions) -> Script:
    """A box picked up by the right hand and carried out of view; a plate stays."""
    c = _Ctx(rng, o)
    sc = Script("consume", hand_size=21 * c.s)
    box, plate = _box(c, rng), _plate(c, rng)
    start = c.p(190, 140, 15)
    t_grasp, t_gone = c.f(0.3, 0.04), c.f(0.78, 0.04)
    keys = [(0, *c.p(340, 260)), (t_grasp, *start), (t_gone, *c.p(400, start[1] * 240 / o.height + 10)),
            (o.frames, *c.p(420, 280))]
    left_view = None
    for t in range(o.frames):
        palm = _path(keys, t)
        pos = palm if t >= t_grasp else start
        if left_view is None and t > t_grasp and not _bbox_inside(box, pos, o):
            left_view = t
        sc.frames.append([plate, ("Box", box, *pos)])
        sc.hands.append(_hands(c, right=_held(c, t, keys, t_grasp, o.frames + 1, "power_spherical", "Box")))
    left_view = t_gone if left_view is None else left_view
    if left_view - t_grasp >= 5:
        sc.events.append(Event("TRANSFER", ("Box",), t_grasp, left_view))
    gone = min(o.frames - 1, left_view + max(2, (t_gone - left_view) // 2))
    sc.events.append(Event("CONSUME", ("Box",), left_view, max(left_view, gone)))
    return sc


def scene_kitchen(rng: np.random.Generator, o: SceneOptions) -> Script:
    """A kitchen episode: the left hand grasps a knife, the right hand grasps a cucumber, the knife
    cuts the cucumber in two, both hands release and withdraw."""
    c = _Ctx(rng, o)
    sc = Script(KITCHEN, hand_size=21 * c.s)
    hx, hy = rng.uniform(50, 58), rng.uniform(13, 16)
    cuc = ellipse_sprite(c.tile(hx + 4, hy + 3, (50, 150, 60), stripes=5.0, spots=0.4), (hx * c.s, hy * c.s))
    ccx, ccy = c.p(185, 120, 8)
    cut_col = cuc.alpha.shape[1] // 2 + int(rng.uniform(-0.15, 0.15) * hx * c.s)
    piece_l, piece_r = cuc.split(cut_col)
    xcut = ccx - cuc.alpha.shape[1] / 2 + cut_col
    # the knife: a grey blade above a brown handle, lying upright on the left of the table
    kh, kw = int(70 * c.s) + 4, int(10 * c.s) + 4
    ktile = textured(rng, kh, kw, c.colour((190, 190, 195), 6), contrast=4)
    ktile[:int(0.4 * kh)] = textured(rng, int(0.4 * kh), kw, c.colour((35, 35, 42), 6), contrast=5)
    knife = rect_sprite(ktile, (4 * c.s, 33 * c.s), 1.5 * c.s)
    kpos0 = c.p(60, 160, 8)
    grip = -20 * c.s  # the palm sits on the handle, above the knife's centre
    tl_g, tr_g = c.f(0.18, 0.02), c.f(0.26, 0.02)
    t_over, t_cut0, t_cut, t_sep = c.f(0.38, 0.02), c.f(0.42, 0.02), c.f(0.55, 0.02), c.f(0.64, 0.02)
    tl_r, tr_r = c.f(0.78, 0.02), c.f(0.82, 0.02)
    sep = rng.uniform(12, 16) * c.s
    above = (xcut, ccy - hy * c.s - 36 * c.s + grip)
    down = (xcut, ccy + hy * c.s - 31 * c.s + grip)
    kdrop = c.p(80, 170, 6)
    lkeys = [(0, *c.p(-20, 260)), (tl_g, kpos0[0], kpos0[1] + grip), (t_over, *above),
             (t_cut0, *above), (t_cut, *down), (t_sep, *above), (tl_r, kdrop[0], kdrop[1] + grip),
             (o.frames, *c.p(-30, 270))]
    rgrip = (ccx + 0.75 * hx * c.s, ccy + 2 * c.s)
    rkeys = [(0, *c.p(340, 260)), (tr_g, *rgrip), (t_cut, *rgrip), (t_sep, rgrip[0] + sep, rgrip[1]),
             (tr_r, rgrip[0] + sep, rgrip[1]), (o.frames, *c.p(350, 270))]
    for t in range(o.frames):
        lpalm, rpalm = _path(lkeys, t), _path(rkeys, t)
        if t < tl_g:
            kpos = kpos0
        elif t < tl_r:
            kpos = (lpalm[0], lpalm[1] - grip)
        else:
            kpos = kdrop
        dx = sep * _smooth((t - t_cut) / max(1, t_sep - t_cut)) if t > t_cut else 0.0
        layers = [("Cucumber", piece_l, ccx, ccy), ("Cucumber", piece_r, ccx + dx, ccy)]
        knife_layer = [("Knife", knife, *kpos)]
        if tl_g <= t < tl_r:
            sc.tools.append(knife_layer)          # held: drawn over the cucumber, under the hand
        else:
            sc.tools.append([])
            layers = knife_layer + layers
        sc.frames.append(layers)
        sc.hands.append({
            "LeftHand": _held(c, t, lkeys, tl_g, tl_r, "power_cylindrical", "Knife"),
            "RightHand": _held(c, t, rkeys, tr_g, tr_r, "precision_pinch", "Cucumber"),
        })
    sc.events += [Event("TRANSFER", ("Knife",), tl_g, t_over),
                  Event("DIVIDE", ("Cucumber",), t_cut, min(o.frames - 1, t_cut + max(3, (t_sep - t_cut) // 2))),
                  Event("TRANSFER", ("Knife",), t_sep, tl_r)]
    sc.triplets += [
        Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=tl_g, end=tl_g),
        Triplet(subject="RightHand", action="Grasp", patient="Cucumber", start=tr_g, end=tr_g),
        Triplet(subject="Knife", action="Cut", patient="Cucumber", start=t_cut0, end=t_sep),
        Triplet(subject="LeftHand", action="Ungrasp", patient="Knife", start=tl_r, end=tl_r),
        Triplet(subject="RightHand", action="Ungrasp", patient="Cucumber", start=tr_r, end=tr_r),
    ]
    return sc


SCENES = {"divide": scene_divide, "assemble": scene_assemble, "transfer": scene_transfer,
          "deform": scene_deform, "create": scene_create, "consume": scene_consume, KITCHEN: scene_kitchen}
