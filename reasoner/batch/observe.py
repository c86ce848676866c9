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
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from ..errors import MirrorError, ValidationError
from ..fileio import atomic_write, read_text, regular_file
from ..streams import load_json

__all__ = ["ClipTask", "ClipOutcome", "BatchReport", "clip_key", "observe_clip", "run_batch",
           "read_result", "read_index", "RESULT_VERSION"]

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
        regular_file(path)   # a FIFO or /dev/zero would be hashed for ever
    except MirrorError as exc:
        raise ValidationError(f"cannot read clip: {exc.message}", source=str(source)) from None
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
    if not Path(path).is_file():
        return None
    try:
        data = load_json(read_text(path), str(path))
    except MirrorError:
        return None
    return data if isinstance(data, dict) and data.get("mirror_batch") == RESULT_VERSION else None


_STATUSES = ("done", "skipped", "failed")


def read_index(out, missing_ok: bool = False) -> dict | None:
    """The batch output directory ``out``'s ``index.json``, checked (a ``ValidationError`` naming
    the clip and what is wrong); None when absent and ``missing_ok``."""
    if not Path(out).is_dir():
        raise ValidationError("not a batch output directory (no such folder)", source=str(out))
    path = Path(out) / INDEX
    if missing_ok and not path.exists() and not path.is_symlink():
        return None
    try:
        index = json.loads(read_text(path))
    except MirrorError as exc:
        raise ValidationError(f"not a batch output directory: {exc.message}", source=str(path)) from None
    except (ValueError, RecursionError) as exc:
        raise ValidationError(f"not valid JSON: {exc}", source=str(path)) from None
    if not isinstance(index, dict):
        raise ValidationError(f"a batch index is a JSON object, got {type(index).__name__}", source=str(path))
    clips = index.get("clips")
    if not isinstance(clips, list):
        raise ValidationError(f'"clips" must be a list, got {type(clips).__name__}', source=str(path))
    for i, clip in enumerate(clips):
        where = f"clip {i + 1}"
        if not isinstance(clip, dict):
            raise ValidationError(f"{where} is a {type(clip).__name__}, expected an object", source=str(path))
        key, sources, result = clip.get("key"), clip.get("sources"), clip.get("result")
        if not isinstance(key, str) or not key:
            raise ValidationError(f'{where} has no "key"', source=str(path))
        where = f"clip {i + 1} ({key[:12]})"
        if not isinstance(sources, list) or not sources or not all(isinstance(s, str) for s in sources):
            raise ValidationError(f'{where}: "sources" must be a non-empty list of paths', source=str(path))
        if clip.get("status") not in _STATUSES:
            raise ValidationError(f'{where}: "status" must be one of {", ".join(_STATUSES)}', source=str(path))
        if result is not None and (not isinstance(result, str) or Path(result).is_absolute()
                                   or ".." in Path(result).parts):
            raise ValidationError(f'{where}: "result" must be a path inside the directory or null',
                                  source=str(path))
    return index


def result_path(out: Path, key: str) -> Path:
    return out / "results" / f"{key}.json"


def run_batch(plugin: str, sources: Sequence, out, backend: str = "local", address: str | None = None,
              deduce: bool = False, retries: int = 2, workers: int | None = None,
              options: dict | None = None, progress: Callable[[str], None] | None = None,
              treebank: str | None = None) -> BatchReport:
    """Observe every clip of ``sources`` into ``out`` (``results/<key>.json`` + ``index.json``).

    Clips whose result exists are skipped; a failed task (an exception or a dead worker) is
    retried up to ``retries`` times, then reported with its error. An ``index.json`` already in
    ``out`` (an earlier run, same plugin, options and deduction flag) is merged with this run's
    clips, so no earlier result is orphaned. ``treebank``: a SQLite path or PostgreSQL DSN the
    results are stored into (see :mod:`.treebank_db`)."""
    from .backends import make_backend
    if retries < 0:
        raise ValidationError(f"--retries must be >= 0, got {retries}")
    if not sources:
        raise ValidationError("no clips given")
    out = Path(out)
    opts = {str(k): str(v) for k, v in (options or {}).items()}
    t0 = time.perf_counter()
    previous = read_index(out, missing_ok=True) if out.exists() else None
    if previous is not None:
        before = (previous.get("plugin"), previous.get("options", {}), bool(previous.get("deduce")))
        if before != (plugin, opts, bool(deduce)):
            raise ValidationError(f"holds an earlier batch of plugin {before[0]!r}, options {before[1]}, deduce "
                                  f"{str(before[2]).lower()}; this run is plugin {plugin!r}, options {opts}, deduce "
                                  f"{str(bool(deduce)).lower()}: use another --out", source=str(out / INDEX))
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
    clips = {c["key"]: c for c in previous["clips"]} if previous is not None else {}  # earlier runs first
    for o in ordered:
        clips[o.key] = {"key": o.key, "sources": list(o.sources), "status": o.status, "attempts": o.attempts,
                        "error": o.error,
                        "result": str(result_path(out, o.key).relative_to(out)) if o.status != "failed" else None}
    index = {"mirror_batch_index": RESULT_VERSION, "plugin": plugin, "options": opts, "deduce": deduce,
             "clips": list(clips.values())}
    atomic_write(out / INDEX, json.dumps(index, indent=1, sort_keys=True) + "\n")
    if treebank is not None:
        from .treebank_db import open_treebank
        with open_treebank(treebank) as db:
            for o in ordered:
                if o.status != "failed":
                    db.add_result(read_result(result_path(out, o.key)), source=o.sources[0])
    return BatchReport(out, backend, ordered, time.perf_counter() - t0)
