"""The lab pipeline's consequence stream on a second core (issue 23 item 5).

The consequence stream (tracker, measurer, decider: about two thirds of the lab's work per
frame) and the object views it feeds run in a child process (``python -m
perception_plugins.pipelines.worker``, started before the models load so its imports overlap
theirs; no torch there). The lab sends each working-resolution frame before it tracks the
hands of that frame and takes the frame's consequences after, so the two run at once and the
lab sees every frame's consequences exactly where the in-process stream gives them: the
triplets are the same. Requests and replies alternate over the child's stdin and a private
copy of its stdout (pickled), so at most one frame is in flight: memory stays bounded.

``Consequences`` (in this process) and ``ConsequenceWorker`` (the child) have one interface:
``submit(t, image)``, ``collect()`` → ``Settled(consequences, names, churn, border, border_load, lineage)``,
``finish()`` → the same for the end of the video, ``track_of(queries)`` (the tracked object
under a grasped region, ``ObjectViews.track_of``), ``delay``, ``cpu`` (the child's CPU seconds so
far), ``rss_mb`` (its peak resident memory) and ``close()``; ``names`` maps each tracked id of
the consequences to ``object_names``' (name, probability); ``churn`` and ``border`` are the
tracker's churn when each consequence was settled and whether one of its segments touched the
frame's border, as ``stream_consequences`` records them, so the lab's calibration caps a
consequence as ``mirror observe consequences`` does (``calibrate.calibrated``).
"""
from __future__ import annotations

import os
import pickle
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import NamedTuple

from reasoner.errors import PerceptionError

__all__ = ["ConsequenceWorker", "Consequences", "Settled", "core_idle", "named", "worker_helps"]


def core_idle() -> bool:
    """Whether this machine has a core to spare: two or more, and the 1-minute load average at
    least one below their number. Only then does a second thread or process shorten the wall
    time; on a busy machine it adds hand-over costs (measured on the 2-core machine at load 15:
    the reader thread costs sam2_03_blocks 14 % more CPU, the worker ~20 %)."""
    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float(cores)
    return cores >= 2 and load <= cores - 1


def worker_helps(frames: int | None, min_frames: int = 60) -> bool:
    """Whether a second process is worth starting: a core idle (``core_idle``) and a video of
    ``min_frames`` or more (or of unknown length), long enough to repay its start-up."""
    return core_idle() and (frames is None or frames >= min_frames)


class Settled(NamedTuple):
    """Consequences settled at one step, the names of their objects (tracked id -> (name, P)),
    per consequence the tracker's churn then, whether it touched the frame's border and the
    border load then (``OnlineDecider.border_load``), and the lineage of their objects (id ->
    the earlier track it continues, ``ObjectViews.lineage``; ``names`` has those tracks too)."""
    found: list
    names: dict
    churn: list
    border: list
    border_load: list
    lineage: dict


def named(found, views, models, calibration, stream=None) -> Settled:
    """The consequences ``found`` (just settled by ``stream``, whose churn and border flags they
    get) and ``object_names`` of the objects they involve (from the views collected so far);
    nothing is named when nothing was found."""
    from .confidence import object_names
    found = list(found)
    if not found:
        return Settled([], {}, [], [], [], {})
    churn = [stream.churn if stream is not None else None for _ in found]
    border = [stream.decider.touches_border(c) if stream is not None else None for c in found]
    load = [stream.decider.border_load if stream is not None else None for _ in found]
    ids = {o for c in found for o in c.objects}
    links = views.lineage(models)
    lineage = {o: links[o] for o in sorted(ids) if o in links}
    return Settled(found, object_names(views, models, calibration, ids=ids | set(lineage.values())),
                   churn, border, load, lineage)


class Consequences:
    """A ``ConsequenceStream`` in this process, feeding an ``ObjectViews``."""

    def __init__(self, stream, models, calibration):
        from .confidence import ObjectViews
        self.stream, self.models, self.cal = stream, models, calibration
        self.views = ObjectViews()
        stream.on_frame = self.views
        self.delay = stream.delay
        self.cpu = self.rss_mb = 0.0
        self._pending = None

    def submit(self, t: int, image) -> None:
        self._pending = (t, image)

    def collect(self) -> Settled:
        from ..video import Frame
        t, image = self._pending
        self._pending = None
        return named(self.stream.step(Frame(t, image)), self.views, self.models, self.cal, self.stream)

    def finish(self) -> Settled:
        return named(self.stream.finish(), self.views, self.models, self.cal, self.stream)

    def track_of(self, queries):
        """``ObjectViews.track_of`` of the views kept here."""
        return self.views.track_of(queries)

    def close(self) -> None:
        pass


class ConsequenceWorker:
    """``Consequences`` in a child process: ``ConsequenceWorker(work)`` starts it (the models and
    calibration follow with ``configure``, once loaded)."""

    def __init__(self, work: tuple[int, int]):
        env = os.environ.copy()
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
        self.proc = subprocess.Popen([sys.executable, "-m", "perception_plugins.pipelines.worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     env=env)
        self.cpu, self.rss_mb, self.delay = 0.0, 0.0, None
        self._send(("start", tuple(work)))

    def configure(self, models, calibration) -> None:
        """Send the colour kNN and the naming calibration; returns once the child's stream is built."""
        from types import SimpleNamespace
        self._send(("models", SimpleNamespace(objects=models.objects), calibration))
        self.delay = self._reply()          # the stream's delay, from "start"
        self._reply()                       # "models" taken

    def submit(self, t: int, image) -> None:
        self._send(("step", t, image))

    def collect(self) -> Settled:
        return Settled(*self._reply())

    def finish(self) -> Settled:
        self._send(("finish",))
        return Settled(*self._reply())

    def track_of(self, queries):
        """``ObjectViews.track_of`` in the child (between a ``collect`` and the next ``submit``)."""
        self._send(("track", list(queries)))
        return self._reply()

    def close(self) -> None:
        """Stop the child (at once: its state is of no further use)."""
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
            except OSError:
                pass
            try:
                self.proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:
                pass

    def _send(self, msg) -> None:
        try:
            pickle.dump(msg, self.proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._died()

    def _reply(self):
        try:
            kind, payload, (self.cpu, self.rss_mb) = pickle.load(self.proc.stdout)
        except (EOFError, OSError, pickle.UnpicklingError):
            self._died()
        if kind == "error":
            raise PerceptionError(f"lab: the consequence stream failed: {payload}")
        return payload

    def _died(self):
        code = self.proc.poll()
        raise PerceptionError(f"lab: the consequence worker process stopped (exit code {code})")


def _serve(inp, out) -> None:
    """The child's loop: requests from ``inp``, one reply each on ``out``."""
    from ..consequences.pipeline import ConsequenceStream, single_threaded

    def reply(kind, payload):
        usage = (time.process_time(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        pickle.dump((kind, payload, usage), out, protocol=pickle.HIGHEST_PROTOCOL)
        out.flush()

    local = None
    with single_threaded():
        while True:
            try:
                msg = pickle.load(inp)
            except EOFError:
                return
            try:
                if msg[0] == "start":
                    stream = ConsequenceStream(msg[1])
                    reply("ok", stream.delay)
                elif msg[0] == "models":
                    local = Consequences(stream, msg[1], msg[2])
                    reply("ok", None)
                elif msg[0] == "step":
                    local.submit(msg[1], msg[2])
                    reply("ok", tuple(local.collect()))
                elif msg[0] == "track":
                    reply("ok", local.track_of(msg[1]))
                elif msg[0] == "finish":         # "track" may still follow: a grasp decided at the end
                    reply("ok", tuple(local.finish()))
            except Exception as exc:  # noqa: BLE001 — reported to the parent, which raises it as a PerceptionError
                reply("error", f"{type(exc).__name__}: {exc}")
                return


def main() -> int:
    out = os.fdopen(os.dup(1), "wb")     # replies on a private copy of stdout; stray prints go to stderr
    os.dup2(2, 1)
    _serve(sys.stdin.buffer, out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
