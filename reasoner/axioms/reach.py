"""Plans the body can do: the planner's feasibility hook taken from an executor plugin.

``executor_feasibility("baxter", goal, init, objects, **options)`` asks the executor plugin for
its check of commands in the scene it will run a plan over these objects in (the plugin's
``feasibility(objects, **options)`` method, e.g. ``BaxterExecutor.feasibility``; a plugin whose
method takes ``focus`` also gets the goal's objects, which a layout puts where the body works
best). An executor
without one (``log``) can do whatever it is given: None, every action is feasible. The reasoner
never imports an executor: the plugin registry hands it over.
"""
from __future__ import annotations

import inspect
from collections.abc import Iterable
from typing import Any

from ..errors import MirrorError, PluginError
from .compiler import Atom, ground_atom, term_text

__all__ = ["executor_feasibility"]


def executor_feasibility(executor: str, goal, init: Iterable[str | Atom] = (), objects: Iterable[str] = (),
                         **options: Any):
    """The feasibility hook of the named executor plugin for this planning problem, or None."""
    from .. import plugins
    from .planner import problem_objects
    plugin = plugins.get_executor(executor)
    make = getattr(plugin, "feasibility", None)
    if make is None:
        return None
    atoms = [a if isinstance(a, Atom) else ground_atom(a) for a in init]
    names = problem_objects(objects, atoms, term_text(goal))
    extra = {}
    if "focus" in inspect.signature(make).parameters:
        extra["focus"] = problem_objects((), (), term_text(goal))   # the goal's objects
    try:
        return make(names, **extra, **options)
    except MirrorError:
        raise
    except Exception as exc:   # a plugin's own crash, reported as one line
        raise PluginError(f"executor {executor!r} could not build its feasibility check: "
                          f"{type(exc).__name__}: {exc}") from exc
