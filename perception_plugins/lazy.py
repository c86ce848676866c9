"""Lazy package exports (PEP 562): a plugin package names what it offers without importing its
heavy submodules (torch, OpenCV, scikit-learn) until a name is used, so registering a plugin's
``mirror`` subcommands or listing plugins stays cheap.

    __getattr__, __dir__ = lazy_exports(__name__, {"HandDetector": ".detect", ...})
"""
from __future__ import annotations

import importlib
import sys
from collections.abc import Callable

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``exports`` maps a public name to the submodule
    (relative, e.g. ``".detect"``) that defines it; the submodule is imported on first access and
    the value cached in the package."""
    def __getattr__(name: str) -> object:
        where = exports.get(name)
        if where is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(where, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(exports))

    return __getattr__, __dir__
