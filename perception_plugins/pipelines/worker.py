"""The lab pipeline's consequence stream on a second core (issue 23 item 5).

The consequence stream (tracker, measurer, decider: about three quarters of the lab's work per
frame) runs in a child process (``python -m perception_plugins.pipelines.worker``, started
before the models load; no torch, scikit-learn or colour kNN there: its start-up is its imports
of the stream alone). The lab sends each working-resolution frame before it tracks the hands
of that frame (the tracker finds its own hand regions: ``tracking.skin.skin_hands``), and
takes the frame's consequences after, so the two run at once and the
lab sees every frame's consequences exactly where the in-process stream gives them: the
triplets are the same. With the consequences the child sends what the lab keeps of each tracked
object in that frame (``sightings``: id, place, colour histogram, mask packed to bits); the
lab's ``ObjectViews`` and the naming (colour kNN, calibration) stay in this process, which has
the models loaded already. Requests and replies alternate over the child's stdin and a private
copy of its stdout (pickled), so at most one frame is in flight: memory stays bounded.

``Consequences`` (the stream in this process) and ``ConsequenceWorker`` (in the child) have one
interface: ``submit(t, image)``, ``collect()`` → ``Settled(consequences, names, churn,
border, border_load, lineage)``, ``finish()`` → the same for the end of the video,
``track_of(queries)`` (the tracked object under a grasped region, ``ObjectViews.track_of``),
``delay``, ``cpu`` (the child's CPU seconds so far), ``rss_mb`` (its peak resident memory) and
``close()``; ``names`` maps each tracked id of the consequences to ``object_names``' (name,
probability); ``churn`` and ``border`` are the tracker's churn when each consequence was settled
and whether one of its segments touched the frame's border, as ``stream_consequences`` records
them, so the lab's calibration caps a consequence as ``mirror observe consequences`` does
(``calibrate.calibrated``).
"""
from __future__ import annotations

import os
import pickle
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

from reasoner.errors import PerceptionError

__all__ = ["ConsequenceWorker", "Consequences", "Settled", "Sighting", "Sightings", "core_idle", "named", "settle",
           "sightings", "stream_flags", "unpack_sightings", "worker_helps"]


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


def stream_flags(found, stream) -> tuple[list, list, list]:
    """Per consequence just settled by ``stream``: the tracker's churn then, whether one of its
    segments touched the frame's border, and the border load then (None each without a stream)."""
    churn = [stream.churn if stream is not None else None for _ in found]
    border = [stream.decider.touches_border(c) if stream is not None else None for c in found]
    load = [stream.decider.border_load if stream is not None else None for _ in found]
    return churn, border, load


def settle(found, flags, views, models, calibration) -> Settled:
    """The consequences ``found`` with their ``stream_flags`` and ``object_names`` of the objects
    they involve (and of the tracks those continue) from the views collected so far; nothing is
    named when nothing was found."""
    from .confidence import object_names
    found = list(found)
    if not found:
        return Settled([], {}, [], [], [], {})
    churn, border, load = flags
    ids = {o for c in found for o in c.objects}
    links = views.lineage(models)
    lineage = {o: links[o] for o in sorted(ids) if o in links}
    return Settled(found, object_names(views, models, calibration, ids=ids | set(lineage.values())),
                   churn, border, load, lineage)


def named(found, views, models, calibration, stream=None) -> Settled:
    """The consequences ``found`` (just settled by ``stream``, whose churn and border flags they
    get) and ``object_names`` of the objects they involve (``settle``)."""
    found = list(found)
    return settle(found, stream_flags(found, stream), views, models, calibration)


class Sighting(NamedTuple):
    """What ``ObjectViews`` reads of one tracked object in one frame (``TrackedObject``'s fields of
    those names): ``hist`` only where the views keep it (even frames, a segment seen: float32),
    ``segment_hist`` only whether there was a segment (True or None), ``mask`` None when missing."""
    id: str
    missing: bool
    centroid: tuple
    bbox: tuple
    area: float
    segment_hist: bool | None
    hist: Any
    mask: Any


class Sightings(NamedTuple):
    """A ``TrackFrame`` as ``ObjectViews`` reads it: its ``index`` and its objects' ``Sighting``."""
    index: int
    objects: tuple


def sightings(tf) -> tuple:
    """``tf`` (a ``TrackFrame``) as the child sends it: (index, per object (id, missing, centroid,
    bbox, area, segment seen, hist or None, mask packed to bits or None), mask shape)."""
    import numpy as np
    keep = tf.index % 2 == 0
    shape = None
    objects = []
    for o in tf.objects:
        seen = o.segment_hist is not None
        mask = None
        if not o.missing:
            shape = o.mask.shape
            mask = np.packbits(o.mask, axis=None)
        hist = np.asarray(o.hist, np.float32) if keep and seen and not o.missing else None
        objects.append((o.id, bool(o.missing), tuple(o.centroid), tuple(o.bbox), o.area, seen, hist, mask))
    return tf.index, tuple(objects), shape


def unpack_sightings(packed) -> Sightings:
    """The ``Sightings`` of what ``sightings`` sent (masks unpacked to H×W bool)."""
    import numpy as np
    index, objects, shape = packed
    n = shape[0] * shape[1] if shape is not None else 0
    out = []
    for oid, missing, centroid, bbox, area, seen, hist, mask in objects:
        if mask is not None:
            mask = np.unpackbits(mask, count=n).reshape(shape).astype(bool)
        out.append(Sighting(oid, missing, centroid, bbox, area, True if seen else None, hist, mask))
    return Sightings(index, tuple(out))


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
    """``Consequences`` with the stream in a child process: ``ConsequenceWorker(work)`` starts it
    (the models and calibration follow with ``configure``, once loaded; they stay here, with
    the ``ObjectViews`` the child's sightings feed)."""

    def __init__(self, work: tuple[int, int]):
        env = os.environ.copy()
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
        self.proc = subprocess.Popen([sys.executable, "-m", "perception_plugins.pipelines.worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     env=env)
        self.cpu, self.rss_mb, self.delay = 0.0, 0.0, None
        self.views = self.models = self.cal = None
        self._send(("start", tuple(work)))

    def configure(self, models, calibration) -> None:
        """Keep the colour kNN and the naming calibration; returns once the child's stream is built."""
        from .confidence import ObjectViews
        self.models, self.cal, self.views = models, calibration, ObjectViews()
        self.delay = self._reply()          # the stream's delay, from "start"

    def submit(self, t: int, image) -> None:
        self._send(("step", t, image))

    def collect(self) -> Settled:
        return self._settled(*self._reply())

    def finish(self) -> Settled:
        self._send(("finish",))
        return self._settled(*self._reply())

    def _settled(self, found, flags, packed) -> Settled:
        if packed is not None:
            self.views(unpack_sightings(packed))
        return settle(found, flags, self.views, self.models, self.cal)

    def track_of(self, queries):
        """``ObjectViews.track_of`` of the views kept here (fed by the child's sightings)."""
        return self.views.track_of(queries)

    def close(self) -> None:
        """Stop the child (at once: its state is of no further use). Both pipes are closed first:
        the child ends at its next read (end of input) or its next reply (a broken pipe), also
        when this process was stopped while a frame was in flight; it is killed after 2 s."""
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:
                pass
        if self.proc.poll() is None:
            try:
                self.proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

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
    """The child's loop: requests from ``inp``, one reply each on ``out``: a step's reply is the
    consequences it settled, their ``stream_flags`` and the frame's ``sightings``."""
    from ..consequences.pipeline import ConsequenceStream, single_threaded
    from ..video import Frame

    def reply(kind, payload):
        usage = (time.process_time(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        pickle.dump((kind, payload, usage), out, protocol=pickle.HIGHEST_PROTOCOL)
        out.flush()

    seen = []

    def record(tf, image=None):
        seen.append(sightings(tf))

    with single_threaded():
        while True:
            try:
                msg = pickle.load(inp)
            except EOFError:
                return
            try:
                if msg[0] == "start":
                    stream = ConsequenceStream(msg[1], on_frame=record)
                    reply("ok", stream.delay)
                elif msg[0] == "step":
                    found = stream.step(Frame(msg[1], msg[2]))
                    reply("ok", (found, stream_flags(found, stream), seen.pop() if seen else None))
                elif msg[0] == "finish":
                    found = stream.finish()
                    reply("ok", (found, stream_flags(found, stream), seen.pop() if seen else None))
            except Exception as exc:  # noqa: BLE001 — reported to the parent, which raises it as a PerceptionError
                reply("error", f"{type(exc).__name__}: {exc}")
                return


def main() -> int:
    # Ctrl-C and SIGTERM reach the whole process group (a terminal, ``timeout``): the parent stops
    # this child itself (``ConsequenceWorker.close``), after it has printed what it found
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    out = os.fdopen(os.dup(1), "wb")     # replies on a private copy of stdout; stray prints go to stderr
    os.dup2(2, 1)
    _serve(sys.stdin.buffer, out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
