"""The ``baxter`` executor: a Plan of commands performed by a (simulated or real) Baxter.

``mirror execute baxter PLAN.json [--scene SCENE.json] [--out DIR] [--json] [--option k=v ...]``
or ``mirror execute baxter --commands "Grasp_PoS(LeftHand, Knife); Grasp_PrS(RightHand, Tofu); Cut(Knife, Tofu)"``.
Exit 0 when every command succeeded, 1 when one failed, 2 for bad input.

Options (``execute(plan, **options)``; from the CLI as ``--option key=value`` strings):
- ``scene``: a JSON scene file (see ``data/kitchen.json``), a dict, a ``Scene``, or ``kitchen`` (the
  default kitchen's fixed layout); default: the plan scene — the objects the plan names, shaped
  as in the kitchen, in the band of the table where the arms work, each on the side of the
  arm the plan uses it with (in the middle when both do) (``scene.plan_scene``).
- ``out``: a folder for ``trajectory.json`` (the joint-trajectory log), ``joints.png`` and
  ``paths.png``; with ``gif=true`` also ``arms.gif``. Nothing is written without ``out``.
- ``backend``: ``sim`` (default, kinematic simulation) or ``ros`` (the Baxter SDK; needs
  ``baxter_interface``); ``sdk`` (an object with the SDK's ``RobotEnable``, ``Limb`` and
  ``Gripper``, used instead of importing it), ``realtime`` (pace the ros stream, default true).
- ``mirror`` (false): the robot faces the human, so LeftHand drives the right arm.
- ``grippers``: effectors mounted per arm, e.g. ``left=vacuum,right=parallel``
  (``+`` joins several: ``left=parallel+vacuum``); default both on both arms.
- ``speed`` (0.5): fraction of each joint's velocity limit; ``dt`` (0.02 s) simulation step.
- ``stop_on_failure`` (false): after a failed command, report the rest as not attempted
  (otherwise they are attempted on the unchanged world and fail with their own reason when they
  depend on the failed one).
- ``self_collision`` (false): also refuse a motion whose collision spheres meet the other
  (still) arm's. Off by default: the sphere model is conservative, and in the two-arm actions
  of the default kitchen the tool arm works where the holding gripper is, so the spheres of the
  two wrists overlap by 1-8 cm (see the report of issue 11).
- ``motions``: a motion-pattern file replacing ``data/motions.json``; ``seed`` (0); ``threads`` (1)
  torch threads while planning.

Grasp types pick the effector (SPEC §1): power → vacuum, precision → parallel, rest → the
open hand resting on the object. An action ``A(tool, patient)`` moves the arm holding ``tool``
(or the named bare hand) through ``A``'s motion pattern relative to ``patient``; the other
arm keeps its pose (holding the patient, when it does).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from reasoner.errors import ExecutionError
from reasoner.observations import ExecutionReport, Plan

_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}
KNOWN = ("scene", "out", "backend", "sdk", "realtime", "mirror", "grippers", "speed", "dt",
         "stop_on_failure", "self_collision", "motions", "seed", "threads", "gif", "plots")


def _bool(key: str, v: Any) -> bool:
    if isinstance(v, bool):
        return v
    if isinstance(v, str) and v.lower() in _TRUE | _FALSE:
        return v.lower() in _TRUE
    raise ExecutionError(f"baxter executor: option {key}={v!r} is not a boolean (true/false)")


def _number(key: str, v: Any, lo: float, hi: float, kind=float):
    try:
        x = kind(v)
    except (TypeError, ValueError):
        raise ExecutionError(f"baxter executor: option {key}={v!r} is not a number") from None
    if not lo <= x <= hi:
        raise ExecutionError(f"baxter executor: option {key}={x} is outside {lo}..{hi}")
    return x


def _grippers(v: Any) -> tuple:
    if isinstance(v, dict):
        items = v.items()
    else:
        items = []
        for part in str(v).split(","):
            if "=" not in part:
                raise ExecutionError(f"baxter executor: grippers={v!r}: expected side=effector[+effector], ...")
            side, eff = part.split("=", 1)
            items.append((side.strip(), eff.strip()))
    out = {"left": ("parallel", "vacuum"), "right": ("parallel", "vacuum")}
    for side, eff in items:
        if side not in out:
            raise ExecutionError(f"baxter executor: grippers: unknown arm {side!r} (left, right)")
        effs = tuple(eff.split("+")) if isinstance(eff, str) else tuple(eff)
        bad = [e for e in effs if e not in ("parallel", "vacuum")]
        if bad:
            raise ExecutionError(f"baxter executor: grippers: unknown effector {bad[0]!r} (parallel, vacuum)")
        out[side] = effs
    return tuple(sorted(out.items()))


def _config(options: dict):
    from .engine import Config
    return Config(
        mirror=_bool("mirror", options.get("mirror", False)),
        grippers=_grippers(options["grippers"]) if "grippers" in options else Config().grippers,
        speed=_number("speed", options.get("speed", 0.5), 0.01, 1.0),
        dt=_number("dt", options.get("dt", 0.02), 0.001, 0.5),
        stop_on_failure=_bool("stop_on_failure", options.get("stop_on_failure", False)),
        self_collision=_bool("self_collision", options.get("self_collision", False)),
        seed=_number("seed", options.get("seed", 0), 0, 2**31, int))


def _check_options(options: dict) -> None:
    unknown = sorted(set(options) - set(KNOWN))
    if unknown:
        raise ExecutionError(f"baxter executor: unknown options {', '.join(unknown)} (known: {', '.join(KNOWN)})")


def resolve_scene(scene_opt: Any, objects, sides=None, focus=()):
    """The scene of the ``scene`` option: a ``Scene``, a dict, a JSON file, ``kitchen`` (the
    default kitchen's fixed layout), or None: the plan scene of ``objects`` (``plan_scene``;
    ``sides``: which arms use each object, ``scene.plan_sides``; ``focus``: objects to lay out
    nearest the middle)."""
    from .scene import Scene, load_scene, plan_scene, scene_from_dict
    if isinstance(scene_opt, Scene):
        return scene_opt
    if isinstance(scene_opt, dict):
        return scene_from_dict(scene_opt)
    if scene_opt is None:
        return plan_scene(objects, sides=sides, focus=focus)
    if str(scene_opt) == "kitchen":
        return load_scene(None)
    return load_scene(scene_opt)


class BaxterExecutor:
    """Performs a plan on Baxter (see the module docstring for the options)."""
    name = "baxter"
    api_version = 1

    def feasibility(self, objects=(), focus=(), **options: Any):
        """The planner's hook for this body (``executors.baxter.feasibility.Feasibility``) in the
        scene a plan over ``objects`` is executed in: the ``scene`` option, or the plan scene of
        ``objects`` (no plan yet: all in the middle, tools and the ``focus`` objects — the
        goal's, from ``reasoner.axioms.reach`` — nearest y = 0, where both arms reach them). Options as for ``execute`` (``scene``, ``mirror``, ``grippers``, ``motions``,
        ``seed``; the others do not change what is feasible and are accepted)."""
        _check_options(options)
        from .feasibility import Feasibility
        from .motions import load_motions
        motions = load_motions(None if options.get("motions") is None else str(options["motions"]))
        return Feasibility(scene=resolve_scene(options.get("scene"), tuple(objects), focus=tuple(focus)),
                           config=_config(options),
                           motions=motions, threads=_number("threads", options.get("threads", 1), 1, 256, int))

    def execute(self, plan: Plan, progress=None, **options: Any) -> ExecutionReport:
        """Run ``plan`` (options: the module's docstring). ``progress(index, command, result)``
        (Python only; ``mirror execute`` passes one) is called as each command starts (``result``
        None) and ends (its ``CommandResult``): a command takes seconds of planning."""
        _check_options(options)
        if progress is not None and not callable(progress):
            raise ExecutionError(f"baxter executor: progress takes a function (from Python), got {progress!r:.40}")
        if not isinstance(plan, Plan):
            raise ExecutionError("baxter executor: expected a Plan")
        import torch

        from .backends import make_backend
        from .engine import Engine, run
        from .model import load_robot
        from .motions import load_motions
        from .scene import plan_objects, plan_sides
        from .world import initial_world

        config = _config(options)
        # the plan scene lays the objects out by the arms the plan uses them with
        scene = resolve_scene(options.get("scene"), plan_objects(plan.commands),
                              plan_sides(plan.commands, config.mirror))
        motions = load_motions(None if options.get("motions") is None else str(options["motions"]))
        backend_name = str(options.get("backend", "sim"))
        kw = {}
        if backend_name == "ros":
            kw = {"sdk": options.get("sdk"), "realtime": _bool("realtime", options.get("realtime", True))}
        elif "sdk" in options or "realtime" in options:
            raise ExecutionError("baxter executor: sdk/realtime apply to backend=ros only")
        out = options.get("out")
        if out is not None:
            out = Path(out)
            if out.exists() and not out.is_dir():
                raise ExecutionError(f"baxter executor: out={out} exists and is not a folder")
        gif = _bool("gif", options.get("gif", False))
        plots = _bool("plots", options.get("plots", True))
        threads = _number("threads", options.get("threads", 1), 1, 256, int)
        backend = make_backend(backend_name, **kw)
        old_threads = torch.get_num_threads()
        torch.set_num_threads(threads)
        try:
            robot = load_robot()
            engine = Engine(robot, scene, motions, config)
            world0 = initial_world(scene)
            world, results, samples, records = run(engine, world0, plan.commands, backend, progress)
        finally:
            torch.set_num_threads(old_threads)
        details = {"backend": backend_name, "scene": scene.source, "mirror": str(config.mirror).lower(),
                   "consequences": "; ".join(world.effects),
                   "held": ", ".join(f"{s}: {h.obj}" for s, h in sorted(world.held.items())) or "nothing"}
        if out is not None:
            from . import report
            out.mkdir(parents=True, exist_ok=True)
            details["log"] = str(report.write_log(out / "trajectory.json", records, results, scene, world, backend_name))
            if plots and samples:
                details["joints_png"] = str(report.plot_joints(out / "joints.png", samples, str(plan)))
                details["paths_png"] = str(report.plot_paths(out / "paths.png", samples, scene, world0, str(plan)))
            if gif and samples:
                details["gif"] = str(report.animate(out / "arms.gif", samples, robot, scene))
        return ExecutionReport(executor=self.name, commands=tuple(results), details=details)
