"""The plugin registry: perception frontends and executors found through entry points.

Groups: ``mirror.perception`` and ``mirror.executors`` (``importlib.metadata``). Discovery reads
the entry-point metadata only and is cached per registry; a plugin's module (torch, OpenCV, ...)
is imported when that plugin is first used, so the host starts fast. A plugin that fails to
import, lacks the protocol or declares an incompatible ``api_version`` is *skipped* (when it is
first used, or by ``infos(load=True)``) with a warning naming it and the reason, and the host
keeps working; set ``MIRROR_STRICT_PLUGINS=1`` to make that an error (for plugin developers).

Duplicate names: the first entry point in (distribution name, entry-point value) order wins and
the others are reported as skipped ("duplicate of ..."), except the same entry point of the same
distribution found twice (a stale ``*.egg-info`` beside the installed metadata), which is one
plugin; a plugin added with ``register()`` replaces a discovered one of the same name, with a
warning (tests use this to inject plugins).
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Iterator, Protocol, runtime_checkable

from .errors import PluginError
from .observations import Command, ExecutionReport, Plan

API_VERSION = 1
GROUPS = {"perception": "mirror.perception", "executor": "mirror.executors"}

__all__ = ["API_VERSION", "PerceptionPlugin", "Executor", "PluginInfo", "Registry", "registry",
           "get_perception", "get_executor", "register", "list_plugins", "command_problem"]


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
    status: str            # "loaded", "available" (not imported yet) or "skipped"
    reason: str = ""
    cls: Any = field(default=None, compare=False, repr=False)


def command_problem(command: Command) -> str | None:
    """Why no executor can perform ``command`` although it parsed, or None: an action (not a
    Grasp/Ungrasp, whose ``(hand, object)`` the data model checks) takes ``(tool, patient)``.
    The one check of a command's arity every executor makes (``log``, ``baxter``)."""
    if command.action not in ("Grasp", "Ungrasp") and len(command.args) != 2:
        n = len(command.args)
        return f"{command.action} takes (tool, patient), got {n} argument{'' if n == 1 else 's'}"
    return None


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
    """Plugins of both kinds. Discovery reads entry-point metadata only; a plugin's module is
    imported (and its class checked) when that plugin is first used, or when ``infos(load=True)``
    asks for every one (``mirror plugins --check``)."""

    def __init__(self) -> None:
        self._entries: dict[tuple[str, str], _Entry] | None = None
        self._loaded: dict[tuple[str, str], PluginInfo] = {}
        self._skipped: list[PluginInfo] = []
        self._instances: dict[tuple[str, str], Any] = {}

    def _problem(self, info: PluginInfo, warn: bool = True) -> None:
        if _strict():
            raise PluginError(f"{info.kind} plugin {info.name!r} ({info.origin}): {info.reason}")
        if warn:
            warnings.warn(f"mirror: {info.kind} plugin {info.name!r} skipped: {info.reason}", RuntimeWarning,
                          stacklevel=4)
        self._skipped.append(info)

    def _discover(self) -> dict[tuple[str, str], _Entry]:
        """The entry points of both groups by (kind, name); nothing is imported."""
        if self._entries is not None:
            return self._entries
        found: dict[tuple[str, str], _Entry] = {}
        for kind, group in GROUPS.items():
            eps = metadata.entry_points(group=group)
            ordered = sorted(eps, key=lambda e: ((e.dist.name if e.dist else ""), e.value, e.name))
            for ep in ordered:
                dist = ep.dist.name if ep.dist else "?"
                version = ep.dist.version if ep.dist else "?"
                entry = _Entry(ep.name, kind, f"{dist}:{ep.value}", version, ep)
                if (kind, ep.name) in found:
                    first = found[(kind, ep.name)]
                    if first.origin == entry.origin:
                        # the same distribution found twice (a stale mirror.egg-info in a checkout
                        # on sys.path beside the editable install): one plugin, no conflict
                        continue
                    self._problem(entry.info("skipped", f"{entry.origin} is a duplicate of {first.origin} "
                                                        "(first in distribution order wins)"))
                    continue
                found[(kind, ep.name)] = entry
        self._entries = found
        return found

    def _load(self, key: tuple[str, str], warn: bool = True) -> PluginInfo | None:
        """Import and check one discovered plugin (once); None when it had to be skipped (with a
        warning unless ``warn`` is false: the caller's error says why)."""
        if key in self._loaded:
            return self._loaded[key]
        entry = self._discover()[key]
        try:
            cls = entry.ep.load()
        except Exception as exc:  # any failure inside a plugin's import is the plugin's
            reason = f"failed to import: {type(exc).__name__}: {exc}"
        else:
            reason = _check(cls, entry.kind)
        del self._discover()[key]
        if reason:
            self._problem(entry.info("skipped", reason), warn)
            return None
        info = entry.info("loaded", "", cls)
        self._loaded[key] = info
        return info

    def register(self, cls: Any, kind: str) -> None:
        """Add (or replace) a plugin by hand, checked like a discovered one."""
        if kind not in GROUPS:
            raise PluginError(f"unknown plugin kind {kind!r} (known: {', '.join(GROUPS)})")
        reason = _check(cls, kind)
        if reason:
            raise PluginError(f"{kind} plugin {getattr(cls, 'name', cls)!r}: {reason}")
        key = (kind, cls.name)
        before = self._discover().get(key) or self._loaded.get(key)
        if before is not None and before.origin != "register()":
            warnings.warn(f"mirror: {kind} plugin {cls.name!r} added by register() replaces the installed "
                          f"one ({before.origin})", RuntimeWarning, stacklevel=3)
        self._discover().pop(key, None)
        self._loaded[(kind, cls.name)] = PluginInfo(cls.name, kind, "register()", "-", "loaded", "", cls)
        self._instances.pop((kind, cls.name), None)

    def names(self, kind: str) -> list[str]:
        """The usable (loaded or not yet imported) plugins of ``kind``, sorted."""
        keys = set(self._discover()) | set(self._loaded)
        return sorted(n for (k, n) in keys if k == kind)

    def get(self, kind: str, name: str) -> Any:
        """An instance of the named plugin (imported and created once)."""
        key = (kind, name)
        if key in self._discover():
            self._load(key, warn=False)   # a plugin that cannot load is said once, by the error below
        if key not in self._loaded:
            skipped = [i for i in self._skipped if i.kind == kind and i.name == name]
            why = f" (it was skipped: {skipped[-1].reason})" if skipped else ""
            # the CLI's wording of suggestions (imported on this error only), for a misspelt name
            from .cli import did_you_mean

            close = "" if skipped else did_you_mean(name, self.names(kind))
            raise PluginError(f"no {kind} plugin named {name!r}{why}{f' ({close})' if close else ''}; "
                              f"available: {', '.join(self.names(kind)) or 'none'}")
        if key not in self._instances:
            try:
                self._instances[key] = self._loaded[key].cls()
            except Exception as exc:
                raise PluginError(f"{kind} plugin {name!r} failed to start: {type(exc).__name__}: {exc}") from exc
        return self._instances[key]

    def infos(self, load: bool = False) -> list[PluginInfo]:
        """Every plugin seen, sorted by kind and name: "loaded" (imported and checked),
        "available" (found in the metadata, not imported yet) or "skipped" (with the reason).
        ``load=True`` imports and checks every plugin first."""
        if load:
            for key in sorted(self._discover()):
                self._load(key)
        infos = ([e.info("available") for e in self._discover().values()] + list(self._loaded.values())
                 + self._skipped)
        return sorted(infos, key=lambda i: (i.kind, i.name, i.status == "skipped", i.origin))


@dataclass(frozen=True)
class _Entry:
    """One entry point of a plugin group, not imported."""
    name: str
    kind: str
    origin: str
    version: str
    ep: metadata.EntryPoint = field(compare=False, repr=False)

    def info(self, status: str, reason: str = "", cls: Any = None) -> PluginInfo:
        return PluginInfo(self.name, self.kind, self.origin, self.version, status, reason, cls)


registry = Registry()


def get_perception(name: str) -> PerceptionPlugin:
    return registry.get("perception", name)


def get_executor(name: str) -> Executor:
    return registry.get("executor", name)


def register(cls: Any, kind: str) -> None:
    registry.register(cls, kind)


def list_plugins(load: bool = False) -> list[PluginInfo]:
    """The plugin table; ``load=True`` imports and checks every plugin (slow: torch, OpenCV)."""
    return registry.infos(load)
