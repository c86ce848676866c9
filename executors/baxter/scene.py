"""The scene: a table and the objects a plan names, with poses, sizes, grasp frames and tools'
working points, read from a JSON scene file or the default kitchen layout (``data/kitchen.json``).

Poses are in Baxter's torso frame (metres; x forward, y left, z up); an object's frame sits at
its centre, yawed about z. A scene is immutable: the simulation derives new poses, never
edits these.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reasoner.errors import ExecutionError
from reasoner.fileio import read_text
from reasoner.streams import load_json

DEFAULT_SCENE = Path(__file__).parent / "data" / "kitchen.json"
SPEC_TRIPLES = Path(__file__).parent / "data" / "triples.txt"


def spec_triples() -> list[str]:
    """The twelve command triples of SPEC §3's kind for the default kitchen (``data/triples.txt``)."""
    lines = SPEC_TRIPLES.read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


@dataclass(frozen=True)
class Table:
    center: tuple[float, float]
    size: tuple[float, float]
    top: float

    def covers(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (abs(x - self.center[0]) <= self.size[0] / 2 + margin
                and abs(y - self.center[1]) <= self.size[1] / 2 + margin)


@dataclass(frozen=True)
class SceneObject:
    """An object: centre position, yaw (rad), box size, grasp frame and optional working point."""
    name: str
    position: tuple[float, float, float]
    yaw: float
    size: tuple[float, float, float]
    grasp_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    grasp_yaw: float = 0.0
    working_point: tuple[float, float, float] | None = None
    kind: str = "object"
    grasp_width: float | None = None   # what the fingers close over (a rim, a handle); None: the whole extent

    def width_at_grasp(self) -> float:
        """The extent a parallel gripper must span at the grasp frame."""
        if self.grasp_width is not None:
            return self.grasp_width
        return self.size[1] if abs(math.sin(self.grasp_yaw)) < 0.5 else self.size[0]

    def pose(self) -> np.ndarray:
        return pose_matrix(self.position, yaw=self.yaw)

    def grasp_pose(self, pose: np.ndarray | None = None) -> np.ndarray:
        """The top-down gripper-tip pose that grasps this object (tip z points down)."""
        T = self.pose() if pose is None else pose
        p = T[:3, :3] @ np.array(self.grasp_offset) + T[:3, 3]
        yaw = math.atan2(T[1, 0], T[0, 0]) + self.grasp_yaw
        return top_down(p, yaw)


@dataclass(frozen=True)
class Scene:
    table: Table
    objects: tuple[SceneObject, ...] = field(default=())
    source: str = "default kitchen"

    def get(self, name: str) -> SceneObject | None:
        """The object called ``name`` (exact, else case-insensitive), or None."""
        for o in self.objects:
            if o.name == name:
                return o
        low = name.lower()
        return next((o for o in self.objects if o.name.lower() == low), None)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)


def pose_matrix(position, yaw: float = 0.0, R: np.ndarray | None = None) -> np.ndarray:
    T = np.eye(4)
    if R is None:
        c, s = math.cos(yaw), math.sin(yaw)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T[:3, :3] = R
    T[:3, 3] = position
    return T


def top_down(position, yaw: float) -> np.ndarray:
    """A gripper pose at ``position`` pointing straight down, its x axis at ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])
    return pose_matrix(position, R=R)


def _vec(data, key: str, n: int, where: str, default=None) -> tuple[float, ...]:
    value = data.get(key, default)
    if value is None:
        raise ExecutionError(f"{where}: missing {key!r}")
    if (not isinstance(value, (list, tuple)) or len(value) != n
            or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in value)):
        raise ExecutionError(f"{where}: {key!r} must be a list of {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in value)


def scene_from_dict(data: dict, source: str = "<scene>") -> Scene:
    """Validate and build a scene; errors name the file and the offending entry."""
    if not isinstance(data, dict):
        raise ExecutionError(f"{source}: a scene is a JSON object with 'table' and 'objects'")
    tdata = data.get("table")
    if not isinstance(tdata, dict):
        raise ExecutionError(f"{source}: missing 'table' object")
    table = Table(_vec(tdata, "center", 2, f"{source}: table"), _vec(tdata, "size", 2, f"{source}: table"),
                  _vec({"top": [tdata.get("top")]} if "top" in tdata else {}, "top", 1, f"{source}: table")[0])
    if min(table.size) <= 0:
        raise ExecutionError(f"{source}: table size must be positive")
    objects, seen = [], set()
    raw = data.get("objects", [])
    if not isinstance(raw, list):
        raise ExecutionError(f"{source}: 'objects' must be a list")
    for i, od in enumerate(raw):
        where = f"{source}: objects[{i}]"
        if not isinstance(od, dict) or not isinstance(od.get("name"), str) or not od["name"]:
            raise ExecutionError(f"{where}: each object needs a 'name'")
        name = od["name"]
        where = f"{source}: object {name!r}"
        if name.lower() in seen:
            raise ExecutionError(f"{where}: duplicate object name")
        seen.add(name.lower())
        size = _vec(od, "size", 3, where)
        if min(size) <= 0:
            raise ExecutionError(f"{where}: size must be positive")
        pos = od.get("position")
        if isinstance(pos, list) and len(pos) == 2:
            position = _vec(od, "position", 2, where) + (table.top + size[2] / 2,)
        else:
            position = _vec(od, "position", 3, where)
        grasp = od.get("grasp", {}) or {}
        if not isinstance(grasp, dict):
            raise ExecutionError(f"{where}: 'grasp' must be an object")
        wp = od.get("working_point")
        objects.append(SceneObject(
            name=name, position=position, yaw=math.radians(float(od.get("yaw", 0.0))), size=size,
            grasp_offset=_vec(grasp, "offset", 3, f"{where} grasp", (0.0, 0.0, size[2] / 2)),
            grasp_yaw=math.radians(float(grasp.get("yaw", 0.0))),
            working_point=None if wp is None else _vec(od, "working_point", 3, where),
            grasp_width=None if grasp.get("width") is None else _vec({"w": [grasp["width"]]}, "w", 1, f"{where} grasp width")[0],
            kind=str(od.get("kind", "object"))))
    return Scene(table, tuple(objects), source)


def load_scene(path: str | Path | None = None) -> Scene:
    """A scene from a JSON file, or the default kitchen when ``path`` is None."""
    path = DEFAULT_SCENE if path is None else Path(path)
    data = load_json(read_text(path), str(path), error=ExecutionError)
    return scene_from_dict(data, "default kitchen" if path == DEFAULT_SCENE else str(path))


def default_scene() -> Scene:
    return load_scene(None)


# Where a plan's objects go (see plan_scene): the band of the table where Baxter's arms work
# top-down down to the table, and a held tool's working point (a knife's blade 14-15 cm ahead of
# the gripper) reaches what lies there (measured with the arms' IK and the table check: at
# x = 0.45-0.75 m the left arm grasps and cuts for y >= -0.3 m, the right arm mirrored; beyond
# x = 0.8 m neither reaches low poses, and the table's front edge is at x = 0.33 m).
WORK_NEAR_X = 0.46      # m, the near edge of the work band (objects' near sides)
WORK_FAR_X = 0.82       # m, its far edge (objects' far sides)
WORK_SIDE_Y = 0.16      # m, where an arm's own side begins (the middle: |y| < WORK_SIDE_Y)
WORK_GAP = 0.04         # m, kept between neighbours
SIDE_MARGIN = 0.05      # m, kept from the table's edges
WORK_CENTRE_X = 0.62    # m, where a column is centred (both arms reach |y| <= 0.2 m low there)
MIDDLE_HALF_Y = 0.20    # m, how far from y = 0 the middle group may spread before its columns deepen
BAND_MIN = 0.16         # m, the shallowest columns (one plate deep)
BAND_STEP = 0.06        # m, how much deeper the columns get when a group does not fit


def _generic_object(name: str) -> dict:
    """A scene entry for an object the kitchen does not have, shaped by its planner grasp
    (``reasoner.axioms.grasps``): handles are long tools, big containers boxes with a rim, round
    things small cubes, flat things plates; anything else a small block."""
    from reasoner.axioms.grasps import GRASP_TABLE
    from reasoner.observations import RobotGrasp
    shape = GRASP_TABLE.get(name.lower())
    if shape is RobotGrasp.POWER_SMALL:
        return {"name": name, "size": [0.24, 0.03, 0.03], "grasp": {"offset": [-0.07, 0, 0.0]},
                "working_point": [0.07, 0, -0.01], "kind": "tool"}
    if shape is RobotGrasp.POWER_LARGE:
        return {"name": name, "size": [0.12, 0.12, 0.08], "grasp": {"offset": [0, 0, 0.04]}, "kind": "container"}
    if shape is RobotGrasp.POWER_SPHERICAL:
        return {"name": name, "size": [0.06, 0.06, 0.06], "grasp": {"offset": [0, 0, 0.03]}, "kind": "food"}
    if shape is RobotGrasp.PRECISION_LARGE:
        return {"name": name, "size": [0.16, 0.16, 0.02], "grasp": {"offset": [0, -0.08, 0.01], "width": 0.02},
                "kind": "surface"}
    # 6 cm tall, as the tomato: a knife cutting a lower thing on the table brings the wrist to the table
    return {"name": name, "size": [0.08, 0.05, 0.06], "grasp": {"offset": [0, 0, 0.03]}, "kind": "object"}


def plan_scene(names, base: Scene | None = None, on=(), sides=None, focus=()) -> Scene:
    """The default scene for a plan: exactly the objects it names, laid out in the work band
    (``WORK_NEAR_X``..``WORK_FAR_X``), facing away from the robot (yaw 0). Each object keeps its
    shape, grasp and working point from ``base`` (the default kitchen) when it has one there
    (names match case-insensitively, the plan's spelling is kept), else a generic one for its
    kind. ``on``: (upper, lower) pairs of objects that start stacked (a planning problem's
    initial ``on_top``/``contained`` facts): the upper one stands centred on the lower one.

    ``sides``: which arms work with each object (name -> a set of ``left``/``right``; see
    ``plan_sides``): an object only the left arm grasps or acts on lies on the robot's left
    (y > ``WORK_SIDE_Y``), one only the right arm uses on its right, the others (both arms, or
    unknown: no ``sides``) in the middle, where both arms reach them with a hand or a held
    tool. Within a group objects go in columns from front to back (first fit, deepest first),
    each centred on x = ``WORK_CENTRE_X``, the columns side by side with ``WORK_GAP`` between
    them: the middle group centred on y = 0 (its first columns — tools and the ``focus`` objects,
    e.g. a goal's, deepest first, then the rest, deepest first — in the centre, the next ones
    alternately left and right of them), the left and right groups from the middle's edges
    outwards. Columns start one object deep (a row across the table) and
    deepen while the middle group spreads beyond |y| = ``MIDDLE_HALF_Y`` (up to the work band's
    depth) or the groups do not fit the table's width (up to the table's far edge: some 25
    kitchen objects need that; the arms reach less or nothing there, and the feasibility hook
    says so). Deterministic: the same names (and sides) give the same scene."""
    base = default_scene() if base is None else base
    unique: dict[str, str] = {}
    for n in names:
        unique.setdefault(n.lower(), n)
    entries = []
    for key in sorted(unique):
        name = unique[key]
        known = base.get(name)
        if known is None:
            entry = _generic_object(name)
        else:
            entry = {"name": name, "size": list(known.size), "kind": known.kind,
                     "grasp": {"offset": list(known.grasp_offset), "yaw": math.degrees(known.grasp_yaw),
                               **({"width": known.grasp_width} if known.grasp_width is not None else {})},
                     **({"working_point": list(known.working_point)} if known.working_point else {})}
        entries.append(entry)
    below = {u.lower(): l.lower() for u, l in on}
    for upper in below:   # a stack must end on the table: no cycles, no unknown objects
        seen, k = {upper}, upper
        while k in below:
            k = below[k]
            if k in seen or k not in unique:
                raise ExecutionError(f"plan scene: cannot stack {upper} "
                                     + ("in a cycle" if k in seen else f"on {k}, which is not among the objects"))
            seen.add(k)
    used = {str(k).lower(): frozenset(v) for k, v in (sides or {}).items()}
    groups: dict[str, list[dict]] = {"left": [], "middle": [], "right": []}
    for e in entries:
        if e["name"].lower() in below:
            continue
        arms = used.get(e["name"].lower(), frozenset())
        groups[next(iter(arms)) if len(arms) == 1 else "middle"].append(e)
    t = base.table
    limit = t.size[1] / 2 - SIDE_MARGIN
    far_edge = t.center[0] + t.size[0] / 2 - SIDE_MARGIN
    standard = WORK_FAR_X - WORK_NEAR_X
    band = BAND_MIN
    first = {e["name"].lower() for e in entries if e.get("working_point")} | {str(f).lower() for f in focus}
    # shallow columns first (a row across the table at WORK_CENTRE_X, where both arms reach
    # best), deeper while the middle group is wider than both arms reach (MIDDLE_HALF_Y) or the
    # groups do not fit the table; past the work band only for the table
    while True:
        columns = {g: _columns(es, band, first) for g, es in groups.items()}
        # the middle group centre-out: its first columns (the deepest: tools, then plates and
        # trays) nearest y = 0, where both arms reach them; the later ones alternately to the
        # left and the right
        mid = columns["middle"]
        columns["middle"] = mid[1::2][::-1] + mid[:1] + mid[2::2]
        width = {g: sum(w for w, _ in cols) + WORK_GAP * max(len(cols) - 1, 0) for g, cols in columns.items()}
        # the middle centred on y = 0; each side group from the middle's edge (or WORK_SIDE_Y) outwards
        edge = max(width["middle"] / 2 + (WORK_GAP if columns["middle"] else 0.0), WORK_SIDE_Y)
        starts = {"middle": (width["middle"] / 2, -1.0), "left": (edge, 1.0), "right": (-edge, -1.0)}
        fits = all(not columns[g] or (t.center[1] - limit <= min(y, y + d * width[g])
                                      and max(y, y + d * width[g]) <= t.center[1] + limit)
                   for g, (y, d) in starts.items())
        if fits and (width["middle"] <= 2 * MIDDLE_HALF_Y or band >= standard - 1e-9):
            break
        if WORK_NEAR_X + band + BAND_STEP > far_edge + 1e-9:
            if fits:
                break
            raise ExecutionError(f"plan scene: {len(entries)} objects do not fit on the table "
                                 f"({WORK_NEAR_X}-{far_edge:.2f} m in front of the robot, {2 * limit:.2f} m wide)")
        band = standard if band < standard - 1e-9 and band + BAND_STEP > standard else band + BAND_STEP
    for g in ("left", "middle", "right"):
        y, direction = starts[g]
        for w, col in columns[g]:   # from the middle outwards (the middle group: left to right)
            yc = y + direction * w / 2
            depth = sum(e["size"][0] for e in col) + WORK_GAP * (len(col) - 1)
            x = max(WORK_NEAR_X, WORK_CENTRE_X - depth / 2)   # centred on the row, within the band
            for e in col:
                e["position"] = [round(x + e["size"][0] / 2, 6), round(yc, 6)]
                e["yaw"] = 0
                x += e["size"][0] + WORK_GAP
            y += direction * (w + WORK_GAP)
    by_key = {e["name"].lower(): e for e in entries}

    def place(key: str) -> None:   # centred on what it stands on, which is placed first
        e = by_key[key]
        if "position" in e:
            return
        lower = by_key[below[key]]
        place(below[key])
        z = lower["position"][2] + lower["size"][2] / 2 if len(lower["position"]) == 3 else t.top + lower["size"][2]
        e["position"] = [lower["position"][0], lower["position"][1], z + e["size"][2] / 2]
        e["yaw"] = 0
    for key in sorted(below):
        place(key)
    table = {"center": list(t.center), "size": list(t.size), "top": t.top}
    return scene_from_dict({"table": table, "objects": entries}, "plan scene")


def _columns(entries: list[dict], band: float, first=frozenset()) -> list[tuple[float, list[dict]]]:
    """Objects in columns, front to back, as many as ``band`` (m of depth) holds: first fit,
    the objects named in ``first`` before the others, each part deepest first (ties by name),
    each object into the first column with room for it (an object deeper than the band gets a
    column of its own). (column width, objects) in order."""
    cols: list[list[dict]] = []
    for e in sorted(entries, key=lambda e: (e["name"].lower() not in first, -e["size"][0], e["name"].lower())):
        for col in cols:
            if sum(o["size"][0] for o in col) + WORK_GAP * len(col) + e["size"][0] <= band:
                col.append(e)
                break
        else:
            cols.append([e])
    return [(max(o["size"][1] for o in col), col) for col in cols]


def plan_sides(commands, mirror: bool = False) -> dict[str, frozenset]:
    """Which arms work where each object starts, over a plan: the arm that grasps an object
    there (or rests a hand on it), and the arm whose hand or held tool acts on what lies there
    (``Cut(knife, x)``: the arm holding the knife, at x's place). Things move: an object a
    command puts on, hides in or works at another (``Put_on_top(cup, plate)``) is from then on
    at that one's place, and so is what was put on it (a carried stack moves whole), so a later
    ``Grasp(..., cup)`` counts at the plate's place. Keys are lower-case names of the objects
    whose places are used; hands are left out. ``mirror`` as the executor's option."""
    from reasoner.observations import HAND_ALIASES, is_hand

    from .engine import arm_for
    from .motions import load_motions
    motions = load_motions()
    uses: dict[str, set] = {}
    place: dict[str, str] = {}     # object -> the object whose starting place it is at now
    on: dict[str, str] = {}        # object -> what it stands on
    holding: dict[str, str] = {}   # object -> the side holding it

    def at(obj: str) -> str:
        return place.setdefault(obj, obj)

    def move(obj: str, to: str) -> None:   # obj and everything standing on it go to ``to``'s place
        place[obj] = to
        for upper in [u for u, lower in on.items() if lower == obj]:
            move(upper, to)
    for c in commands:
        if c.action in ("Grasp", "Ungrasp"):
            hand, obj = c.args[0], c.args[1].lower()
            if hand not in HAND_ALIASES:
                continue
            side = arm_for(HAND_ALIASES[hand], mirror)
            if c.action == "Grasp":
                uses.setdefault(at(obj), set()).add(side)
                holding[obj] = side
                on.pop(obj, None)
            else:
                holding.pop(obj, None)
            continue
        if len(c.args) != 2 or is_hand(c.args[1]):
            continue
        tool, patient = c.args[0].lower(), c.args[1].lower()
        side = arm_for(HAND_ALIASES[c.args[0]], mirror) if c.args[0] in HAND_ALIASES else holding.get(tool)
        if side is None:
            continue
        uses.setdefault(at(patient), set()).add(side)
        if c.args[0] not in HAND_ALIASES:   # the held tool (and what stands on it) is now at the patient
            move(tool, at(patient))
            motion = motions.get(c.action)
            if motion is not None and motion.point == "bottom":   # put down on it (Put, Hide), not beside
                on[tool] = patient
    return {k: frozenset(v) for k, v in uses.items()}


def plan_objects(commands) -> tuple[str, ...]:
    """The objects a plan's commands name (hands left out), in order of first mention."""
    from reasoner.observations import is_hand
    out: dict[str, str] = {}
    for c in commands:
        for a in (c.args[1:] if c.action in ("Grasp", "Ungrasp") else c.args):
            if not is_hand(a):
                out.setdefault(a.lower(), a)
    return tuple(out.values())
