"""The plugin registry: perception frontends and executors found through entry points.

Groups: ``mirror.perception`` and ``mirror.executors`` (``importlib.metadata``). Discovery is
lazy and cached per registry. A plugin that fails to import, lacks the protocol or declares an
incompatible ``api_version`` is *skipped* with a warning naming it and the reason, and the host
keeps working; set ``MIRROR_STRICT_PLUGINS=1`` to make that an error (for plugin developers).

Duplicate names: the first entry point in (distribution name, entry-point value) order wins and
the others are reported as skipped ("duplicate of ..."); a plugin added with ``register()``
replaces a discovered one of the same name (tests use this to inject plugins).
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Iterator, Protocol, runtime_checkable

from .errors import PluginError
from .observations import ExecutionReport, Plan

API_VERSION = 1
GROUPS = {"perception": "mirror.perception", "executor": "mirror.executors"}

__all__ = ["API_VERSION", "PerceptionPlugin", "Executor", "PluginInfo", "Registry", "registry",
           "get_perception", "get_executor", "register", "list_plugins"]


@runtime_checkable
class PerceptionPlugin(Protocol):
    """A perception frontend: turns a source (a file, a folder, frames) into observations."""
    name: str
    api_version: int

    def observe(self, source: Any, **options: Any) -> Iterator[Any]:
        """Yield ``Triplet``, ``VisualSentence`` or ``Consequence`` values in time order."""


@runtime_checkable
class Executor(Protocol):
    """An executor: performs a plan and reports what happened to each command."""
    name: str
    api_version: int

    def execute(self, plan: Plan, **options: Any) -> ExecutionReport:
        """Run ``plan``; failures of single commands go in the report, not in exceptions."""


@dataclass(frozen=True)
class PluginInfo:
    """What the registry knows of one plugin (loaded or skipped)."""
    name: str
    kind: str
    origin: str
    version: str
    status: str            # "loaded" or "skipped"
    reason: str = ""
    cls: Any = field(default=None, compare=False, repr=False)


def _strict() -> bool:
    return os.environ.get("MIRROR_STRICT_PLUGINS", "") not in ("", "0", "false", "no")


def _check(cls: Any, kind: str) -> str | None:
    """Why ``cls`` is not a usable plugin of ``kind`` (None when it is)."""
    method = "observe" if kind == "perception" else "execute"
    if not isinstance(getattr(cls, "name", None), str):
        return "has no string attribute 'name'"
    if not callable(getattr(cls, method, None)):
        return f"has no method {method}()"
    version = getattr(cls, "api_version", None)
    if version != API_VERSION:
        return f"api_version {version!r} is incompatible (this host speaks {API_VERSION})"
    return None


class Registry:
    """Plugins of both kinds, discovered on first use."""

    def __init__(self) -> None:
        self._infos: dict[tuple[str, str], PluginInfo] | None = None
        self._skipped: list[PluginInfo] = []
        self._instances: dict[tuple[str, str], Any] = {}

    def _problem(self, info: PluginInfo) -> None:
        if _strict():
            raise PluginError(f"{info.kind} plugin {info.name!r} ({info.origin}): {info.reason}")
        warnings.warn(f"mirror: {info.kind} plugin {info.name!r} skipped: {info.reason}", RuntimeWarning, stacklevel=3)
        self._skipped.append(info)

    def _discover(self) -> dict[tuple[str, str], PluginInfo]:
        if self._infos is not None:
            return self._infos
        found: dict[tuple[str, str], PluginInfo] = {}
        for kind, group in GROUPS.items():
            eps = metadata.entry_points(group=group)
            ordered = sorted(eps, key=lambda e: ((e.dist.name if e.dist else ""), e.value, e.name))
            for ep in ordered:
                dist = ep.dist.name if ep.dist else "?"
                version = ep.dist.version if ep.dist else "?"
                origin = f"{dist}:{ep.value}"
                if (kind, ep.name) in found:
                    first = found[(kind, ep.name)]
                    self._problem(PluginInfo(ep.name, kind, origin, version, "skipped",
                                             f"duplicate of {first.origin} (first in distribution order wins)"))
                    continue
                try:
                    cls = ep.load()
                except Exception as exc:  # any failure inside a plugin's import is the plugin's
                    self._problem(PluginInfo(ep.name, kind, origin, version, "skipped",
                                             f"failed to import: {type(exc).__name__}: {exc}"))
                    continue
                reason = _check(cls, kind)
                if reason:
                    self._problem(PluginInfo(ep.name, kind, origin, version, "skipped", reason))
                    continue
                found[(kind, ep.name)] = PluginInfo(ep.name, kind, origin, version, "loaded", "", cls)
        self._infos = found
        return found

    def register(self, cls: Any, kind: str) -> None:
        """Add (or replace) a plugin by hand, checked like a discovered one."""
        if kind not in GROUPS:
            raise PluginError(f"unknown plugin kind {kind!r} (known: {', '.join(GROUPS)})")
        reason = _check(cls, kind)
        if reason:
            raise PluginError(f"{kind} plugin {getattr(cls, 'name', cls)!r}: {reason}")
        self._discover()[(kind, cls.name)] = PluginInfo(cls.name, kind, "register()", "-", "loaded", "", cls)
        self._instances.pop((kind, cls.name), None)

    def get(self, kind: str, name: str) -> Any:
        """An instance of the named plugin (created once)."""
        infos = self._discover()
        if (kind, name) not in infos:
            known = sorted(n for (k, n) in infos if k == kind)
            skipped = [i for i in self._skipped if i.kind == kind and i.name == name]
            why = f" (it was skipped: {skipped[0].reason})" if skipped else ""
            raise PluginError(f"no {kind} plugin named {name!r}{why}; available: {', '.join(known) or 'none'}")
        if (kind, name) not in self._instances:
            try:
                self._instances[(kind, name)] = infos[(kind, name)].cls()
            except Exception as exc:
                raise PluginError(f"{kind} plugin {name!r} failed to start: {type(exc).__name__}: {exc}") from exc
        return self._instances[(kind, name)]

    def infos(self) -> list[PluginInfo]:
        """Every plugin seen, loaded and skipped, sorted by kind and name."""
        infos = list(self._discover().values()) + self._skipped
        return sorted(infos, key=lambda i: (i.kind, i.name, i.status != "loaded", i.origin))


registry = Registry()


def get_perception(name: str) -> PerceptionPlugin:
    return registry.get("perception", name)


def get_executor(name: str) -> Executor:
    return registry.get("executor", name)


def register(cls: Any, kind: str) -> None:
    registry.register(cls, kind)


def list_plugins() -> list[PluginInfo]:
    return registry.infos()
