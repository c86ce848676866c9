"""Where clip tasks run: ``local`` (``concurrent.futures`` processes) or ``ray`` (a Ray cluster).

Both take the same list of tasks and report each one once through ``finished(task, result,
error, attempts)``; failures (an exception in the task, a worker process that died) are retried
by the driver up to ``retries`` times. Ray is imported only by the Ray backend.
"""
from __future__ import annotations

import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ..errors import MirrorError, ValidationError
from .observe import observe_clip

__all__ = ["make_backend", "LocalBackend", "RayBackend", "BACKENDS"]

BACKENDS = ("local", "ray")


def _describe(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def _worker_init() -> None:
    """One thread of numeric libraries per worker process, as Ray gives its one-CPU tasks
    (otherwise W workers × all cores threads oversubscribe the machine)."""
    import sys
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    torch = sys.modules.get("torch")  # inherited from the parent by fork; never imported here
    if torch is not None:
        torch.set_num_threads(1)


class LocalBackend:
    """A process pool on this machine; a broken pool (a worker killed) is rebuilt and every
    task it held is resubmitted (each counted as one attempt)."""
    name = "local"

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1
        self.pool = None

    def run(self, tasks, retries, finished, retrying) -> None:
        attempts = {t.key: 0 for t in tasks}
        pending = list(tasks)
        while pending:
            self.pool = ProcessPoolExecutor(max_workers=min(self.workers, len(pending)), initializer=_worker_init)
            futures = {}
            for t in pending:
                attempts[t.key] += 1
                futures[self.pool.submit(observe_clip, t)] = t
            pending = []
            while futures:
                ready, _ = wait(futures, return_when=FIRST_COMPLETED)
                for fut in ready:
                    task = futures.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool as exc:
                        err = "worker process died (" + _describe(exc) + ")"
                    except Exception as exc:  # the clip's own failure: report it, go on
                        err = _describe(exc)
                    else:
                        finished(task, result, None, attempts[task.key])
                        continue
                    if attempts[task.key] <= retries:
                        retrying(task, attempts[task.key], err)
                        if isinstance(self.pool, ProcessPoolExecutor) and _broken(self.pool):
                            pending.append(task)
                        else:
                            attempts[task.key] += 1
                            futures[self.pool.submit(observe_clip, task)] = task
                    else:
                        finished(task, None, err, attempts[task.key])
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=False, cancel_futures=True)


def _broken(pool: ProcessPoolExecutor) -> bool:
    return bool(getattr(pool, "_broken", False))


class RayBackend:
    """Ray tasks (one per clip, ``max_retries=0``: the driver retries, so attempts are counted
    the same way as locally). Connects to ``address`` or to the Ray already started in this
    process, else starts a local one with ``workers`` CPUs."""
    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            import ray
        except ImportError:
            raise MirrorError("the ray backend needs Ray: pip install 'mirror[distributed]'") from None
        self.ray = ray
        self.owned = False
        if not ray.is_initialized():
            kw = {"address": address} if address else {"num_cpus": workers or os.cpu_count() or 1}
            try:
                ray.init(log_to_driver=False, include_dashboard=False, **kw)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise MirrorError(f"cannot connect to Ray at {address or 'a new local cluster'}: {exc}") from None
            self.owned = True
        self.remote = ray.remote(max_retries=0)(observe_clip)

    def run(self, tasks, retries, finished, retrying) -> None:
        ray = self.ray
        attempts = {t.key: 1 for t in tasks}
        refs = {self.remote.remote(t): t for t in tasks}
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                task = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayTaskError as exc:
                    err = _describe(exc.cause) if getattr(exc, "cause", None) is not None else _describe(exc)
                except ray.exceptions.RayError as exc:  # worker died, node lost, object lost
                    err = "worker process died (" + _describe(exc) + ")"
                else:
                    finished(task, result, None, attempts[task.key])
                    continue
                if attempts[task.key] <= retries:
                    retrying(task, attempts[task.key], err)
                    attempts[task.key] += 1
                    refs[self.remote.remote(task)] = task
                else:
                    finished(task, None, err, attempts[task.key])

    def close(self) -> None:
        if self.owned:
            self.ray.shutdown()


def make_backend(name: str, address: str | None = None, workers: int | None = None):
    if name == "local":
        if address:
            raise ValidationError("--address is for the ray backend")
        return LocalBackend(workers)
    if name == "ray":
        return RayBackend(address, workers)
    raise ValidationError(f"unknown backend {name!r} (known: {', '.join(BACKENDS)})")
