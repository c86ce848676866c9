"""Batch observation: one task per clip, one result file per clip, an index, resumable.

A clip's *key* is the SHA-256 of its bytes, the plugin, its options and the deduction flag, so a
result is found again whatever the clip's path. ``observe_clip`` is a pure function of the clip
(no times, no paths of the run in its result), so a batch gives the same files as observing each
clip alone, on any backend. The driver alone writes files (atomically): a task that is retried
after a failure or a killed worker cannot leave half a result or a duplicate.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from ..errors import MirrorError, ValidationError
from ..fileio import atomic_write

__all__ = ["ClipTask", "ClipOutcome", "BatchReport", "clip_key", "observe_clip", "run_batch",
           "read_result", "RESULT_VERSION"]

RESULT_VERSION = 1
INDEX = "index.json"


@dataclass(frozen=True)
class ClipTask:
    """What one worker needs: the clip, the plugin (entry-point name or ``module:Class``)."""
    key: str
    source: str
    plugin: str
    options: tuple[tuple[str, str], ...] = ()
    deduce: bool = False


@dataclass(frozen=True)
class ClipOutcome:
    key: str
    sources: tuple[str, ...]
    status: str                 # done | skipped | failed
    attempts: int = 0
    error: str | None = None
    seconds: float = 0.0


@dataclass(frozen=True)
class BatchReport:
    out: Path
    backend: str
    outcomes: tuple[ClipOutcome, ...]
    seconds: float

    @property
    def failed(self) -> tuple[ClipOutcome, ...]:
        return tuple(o for o in self.outcomes if o.status == "failed")

    def count(self, status: str) -> int:
        return sum(o.status == status for o in self.outcomes)


def clip_key(source, plugin: str, options: dict | None = None, deduce: bool = False) -> str:
    """SHA-256 of the clip's bytes and of what is done to it."""
    path = Path(source)
    try:
        h = hashlib.sha256()
        with path.open("rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise ValidationError(f"cannot read clip: {exc.strerror}", source=str(source)) from None
    h.update(json.dumps([RESULT_VERSION, plugin, sorted((options or {}).items()), bool(deduce)]).encode())
    return h.hexdigest()


def _plugin(spec: str):
    if ":" in spec:
        module, _, name = spec.partition(":")
        try:
            return getattr(importlib.import_module(module), name)()
        except (ImportError, AttributeError) as exc:
            raise ValidationError(f"cannot load plugin {spec!r}: {exc}") from None
    from .. import plugins
    return plugins.get_perception(spec)


def observe_clip(task: ClipTask) -> dict:
    """Perceive one clip (and, with ``deduce``, parse, interpret and deduce): a JSON-able dict."""
    observations = list(_plugin(task.plugin).observe(task.source, **dict(task.options)))
    result = {"mirror_batch": RESULT_VERSION, "key": task.key, "plugin": task.plugin,
              "options": dict(task.options),
              "observations": [json.loads(o.model_dump_json()) for o in observations]}
    if task.deduce:
        result["episode"] = _mind().observe(observations).to_json()
    return result


_MINDS: list = []


def _mind():
    """The worker's default ``Mind`` (lexicon and axiom base built once per process; each
    ``observe`` starts a fresh world, so results do not depend on what the worker saw before)."""
    if not _MINDS:
        from ..mind import Mind
        _MINDS.append(Mind())
    return _MINDS[0]


def read_result(path) -> dict | None:
    """A finished result file, or None when absent or not a complete result."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("mirror_batch") == RESULT_VERSION else None


def result_path(out: Path, key: str) -> Path:
    return out / "results" / f"{key}.json"


def run_batch(plugin: str, sources: Sequence, out, backend: str = "local", address: str | None = None,
              deduce: bool = False, retries: int = 2, workers: int | None = None,
              options: dict | None = None, progress: Callable[[str], None] | None = None,
              treebank: str | None = None) -> BatchReport:
    """Observe every clip of ``sources`` into ``out`` (``results/<key>.json`` + ``index.json``).

    Clips whose result exists are skipped; a failed task (an exception or a dead worker) is
    retried up to ``retries`` times, then reported with its error. ``treebank``: a SQLite path
    or PostgreSQL DSN the results are stored into (see :mod:`.treebank_db`)."""
    from .backends import make_backend
    if retries < 0:
        raise ValidationError(f"--retries must be >= 0, got {retries}")
    if not sources:
        raise ValidationError("no clips given")
    out = Path(out)
    opts = {str(k): str(v) for k, v in (options or {}).items()}
    t0 = time.perf_counter()
    by_key: dict[str, list[str]] = {}
    for s in sources:
        by_key.setdefault(clip_key(s, plugin, opts, deduce), []).append(str(s))
    (out / "results").mkdir(parents=True, exist_ok=True)
    say = progress or (lambda msg: None)
    outcomes: dict[str, ClipOutcome] = {}
    todo: list[ClipTask] = []
    for key, srcs in by_key.items():
        if read_result(result_path(out, key)) is not None:
            outcomes[key] = ClipOutcome(key, tuple(srcs), "skipped")
        else:
            todo.append(ClipTask(key, srcs[0], plugin, tuple(sorted(opts.items())), deduce))
    total = len(by_key)
    say(f"batch: {total} clips, {total - len(todo)} already done, {len(todo)} to observe ({backend})")
    started: dict[str, float] = {}
    done = [total - len(todo)]

    def finished(task: ClipTask, result: dict | None, error: str | None, attempts: int) -> None:
        done[0] += 1
        secs = time.perf_counter() - started.get(task.key, t0)
        if result is not None:
            atomic_write(result_path(out, task.key), json.dumps(result, sort_keys=True) + "\n")
            outcomes[task.key] = ClipOutcome(task.key, tuple(by_key[task.key]), "done", attempts, None, secs)
            say(f"[{done[0]}/{total}] done {task.source}" + (f" (attempt {attempts})" if attempts > 1 else ""))
        else:
            outcomes[task.key] = ClipOutcome(task.key, tuple(by_key[task.key]), "failed", attempts, error, secs)
            say(f"[{done[0]}/{total}] FAILED {task.source}: {error}")

    if todo:
        for task in todo:
            started[task.key] = time.perf_counter()
        runner = make_backend(backend, address=address, workers=workers)
        try:
            runner.run(todo, retries, finished, lambda task, n, err: say(
                f"retrying {task.source} (attempt {n + 1} of {retries + 1}): {err}"))
        finally:
            runner.close()
    ordered = tuple(outcomes[k] for k in by_key)
    index = {"mirror_batch_index": RESULT_VERSION, "plugin": plugin, "options": opts, "deduce": deduce,
             "clips": [{"key": o.key, "sources": list(o.sources), "status": o.status,
                        "attempts": o.attempts, "error": o.error,
                        "result": str(result_path(out, o.key).relative_to(out)) if o.status != "failed" else None}
                       for o in ordered]}
    atomic_write(out / INDEX, json.dumps(index, indent=1, sort_keys=True) + "\n")
    if treebank is not None:
        from .treebank_db import open_treebank
        with open_treebank(treebank) as db:
            for o in ordered:
                if o.status != "failed":
                    db.add_result(read_result(result_path(out, o.key)), source=o.sources[0])
    return BatchReport(out, backend, ordered, time.perf_counter() - t0)
