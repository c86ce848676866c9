"""Perception plugins for the batch tests: one that kills its worker process on its first
attempt at a clip (a marker file records the attempt), one that always fails."""
from __future__ import annotations

import os
from pathlib import Path

from reasoner.errors import PerceptionError


class KillOnce:
    name = "kill_once"
    api_version = 1

    def observe(self, source, marker_dir: str = "", **options):
        marker = Path(marker_dir) / (Path(source).name + ".attempted")
        if not marker.exists():
            marker.write_text("1")
            os._exit(17)  # the worker dies mid-task, as a crash or an OOM kill would
        from perception_plugins.replay import ReplayPlugin
        yield from ReplayPlugin().observe(source, **options)


class AlwaysFails:
    name = "always_fails"
    api_version = 1

    def observe(self, source, **options):
        raise PerceptionError(f"cannot see anything in {Path(source).name}")
        yield  # pragma: no cover
