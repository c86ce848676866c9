"""The on-line learner's epoch loop on two processes, with the serial loop's results.

The perceptron is order-dependent: example *k*'s step reads the lexicon and weights every
step before it left. But most steps leave them as they were (the parse was right; or no GENLEX
candidate set reached the target), so a second process can run later steps *speculatively*,
assuming the steps still running elsewhere change nothing, and a result is used only when that
assumption held. Every result is thus computed on exactly the state the serial loop would have
given it, and the results are committed in the serial order: the log, lexicon and weights are
the serial loop's, byte for byte (the worker is forked, so it has the same hash seed and state).

:func:`run_speculative` drives it. The caller gives

* ``compute(index)`` — the step's record, read from the process's current state (in the main
  process the committed state; in the worker its replica); it must leave the state as it was;
* ``changed(record)`` — does committing it change the state?
* ``commit(epoch, position, index, record)`` — apply it to the main process's state (in order);
* ``apply(record)`` / ``undo(token)`` — the worker's replica: apply a record, giving a token that
  undoes it (records are applied and undone in step order);
* ``end_epoch(epoch, None)`` after each epoch's last commit.

Protocol (main process M, worker W, steps numbered over all epochs):

* M commits step *c* when its record is known; it computes the lowest step nobody holds, on
  the committed state, when every step before it is either known to change nothing or running
  on W (assumed to change nothing);
* W gets the next steps beyond everything held (up to :data:`DEPTH` queued) whenever M holds no
  uncommitted change; it computes each on its replica and applies its own changes at once;
* a change W finds invalidates M's results after it that assumed it changed nothing; a change
  of M's, when committed, invalidates every W result after it (W rolls its replica back to the
  committed state, applies M's record and skips the jobs queued before it).

Without ``os.fork`` (or when the worker fails), the loop runs serially in the main process.
"""
from __future__ import annotations

import os
import traceback
from collections import deque

__all__ = ["DEPTH", "RECENT", "UNSEEN", "run_speculative"]

#: Most jobs queued on the worker at once.
DEPTH = 32
#: An example not seen yet is expected to change nothing when at most a share UNSEEN of the
#: last RECENT steps did.
RECENT = 8
UNSEEN = 0.25


def run_speculative(n: int, epochs: int, *, compute, changed, commit, apply, undo,
                    end_epoch) -> dict:
    """Run ``epochs`` passes over examples ``0 … n-1`` (see the module docstring); returns
    counts of the work done (``main``, ``worker`` steps computed, ``wasted`` worker results
    discarded, ``recomputed`` main results discarded)."""
    total = n * epochs
    counts = {"main": 0, "worker": 0, "wasted": 0, "recomputed": 0}
    if total == 0:
        return counts
    conn, proc = _start_worker(compute, changed, apply, undo, n)
    known: dict = {}     # step -> (record, None: W's | frozenset of W steps M assumed unchanged)
    # per example: did its last committed step change the state? (unseen: as the recent steps
    # did, mostly). Steps are run past only where this says they will not.
    seen = [None] * n
    recent: deque = deque(maxlen=RECENT)

    class _Likely:
        def __getitem__(self, i):
            v = seen[i]
            if v is None:
                return len(recent) < RECENT or sum(recent) > UNSEEN * RECENT
            return v

    likely = _Likely()
    queued: deque = deque()   # W's jobs, in order: [step, generation]
    gen = 0
    c = 0

    def lost_worker():
        nonlocal conn, proc
        for k in [k for k, v in known.items() if v[1] is None]:
            del known[k]
        queued.clear()
        _stop(conn, proc)
        conn = proc = None

    def handle(msg):
        kind = msg[0]
        if kind == "error":
            lost_worker()
            return
        step = queued.popleft()
        if kind == "skip" or step[1] != gen:
            counts["wasted"] += kind == "done"
            return
        rec = msg[2]
        counts["worker"] += 1
        known[step[0]] = (rec, None)
        if changed(rec):
            for k in [k for k, v in known.items() if v[1] is not None and step[0] in v[1]]:
                del known[k]
                counts["recomputed"] += 1

    def send(msg):
        try:
            conn.send(msg)
        except (OSError, EOFError):
            lost_worker()

    try:
        while c < total:
            while conn is not None and _poll(conn):
                msg = _recv(conn)
                if msg is None:
                    lost_worker()
                    break
                handle(msg)
            while c in known:
                rec, assumed = known.pop(c)
                seen[c % n] = changed(rec)
                recent.append(seen[c % n])
                epoch, pos = divmod(c, n)
                commit(epoch, pos, pos, rec)
                if pos == n - 1:
                    end_epoch(epoch, None)
                if assumed is not None and changed(rec) and conn is not None:
                    gen += 1           # every W result after c assumed c changed nothing
                    for k in [k for k, v in known.items() if v[1] is None]:
                        counts["wasted"] += 1
                        del known[k]
                    send(("rollback", c, gen))
                    if conn is not None:
                        send(("apply", c, rec))
                c += 1
            if c >= total:
                break
            live = [s for s, g in queued if g == gen]
            f = c                  # the lowest step nobody holds: M's, when M may compute it
            while f in known or f in live:
                f += 1
            mine = f < total and not any(changed(known[k][0]) for k in range(c, f)
                                         if k in known) \
                and not any(likely[k % n] for k in live if k < f)
            if conn is not None and not any(v[1] is not None and changed(v[0]) for v in known.values()):
                while len(queued) < DEPTH:
                    j = max([c - 1, *known, *live, f if mine else -1]) + 1
                    # only a step expected to change nothing, past steps expected to change
                    # nothing (M's included): M keeps the steps expected to change the state
                    if j >= total or not all(k in known or not likely[k % n]
                                             for k in range(c, j + 1)):
                        break
                    send(("job", j, gen, c - 1))
                    if conn is None:
                        break
                    queued.append([j, gen])
                    live.append(j)
            if mine:
                rec = compute(f % n)
                counts["main"] += 1
                known[f] = (rec, frozenset(s for s in live if s < f))
                continue
            if conn is None:          # (cannot happen: with no worker, f == c is always free)
                raise RuntimeError("speculative loop stalled")
            msg = _recv(conn)
            if msg is None:
                lost_worker()
            else:
                handle(msg)
    finally:
        if conn is not None:
            _stop(conn, proc)
    return counts


def _poll(conn) -> bool:
    return conn.poll()


def _recv(conn):
    return conn.recv()


class _Inbox:
    """The main process's end of the pipe, drained by a reader thread into a queue, so the
    worker never waits on a full pipe while the main process computes a long step."""

    def __init__(self, conn):
        import threading
        self.conn, self.queue, self.closed = conn, deque(), False
        self.ready = threading.Condition()
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        while True:
            try:
                msg = self.conn.recv()
            except (OSError, EOFError):
                msg = None
            with self.ready:
                if msg is None:
                    self.closed = True
                else:
                    self.queue.append(msg)
                self.ready.notify()
            if msg is None:
                return

    def poll(self) -> bool:
        return bool(self.queue)

    def recv(self):
        """The next message, or None once the worker's end is closed."""
        with self.ready:
            while not self.queue and not self.closed:
                self.ready.wait()
            return self.queue.popleft() if self.queue else None

    def send(self, msg):
        self.conn.send(msg)

    def close(self):
        self.conn.close()
        self.thread.join(timeout=5)


def _start_worker(compute, changed, apply, undo, n):
    """Fork the worker; (connection, process), or (None, None) where fork is unavailable."""
    if not hasattr(os, "fork"):
        return None, None
    import multiprocessing as mp
    ctx = mp.get_context("fork")
    mine, theirs = ctx.Pipe()
    proc = ctx.Process(target=_worker, args=(theirs, compute, changed, apply, undo, n),
                       daemon=True)
    try:
        proc.start()
    except OSError:
        return None, None
    theirs.close()
    return _Inbox(mine), proc


def _stop(conn, proc) -> None:
    try:
        conn.send(("stop",))
    except (OSError, EOFError):
        pass
    proc.join(timeout=5)
    if proc.is_alive():
        proc.terminate()
        proc.join()
    conn.close()


def _worker(conn, compute, changed, apply, undo, n) -> None:
    """The worker's loop: jobs computed on the replica, its own changes applied at once; a
    rollback undoes every record after the committed step it names."""
    applied: deque = deque()   # (step, undo token), in step order
    inbox: deque = deque()
    gen = 0
    try:
        while True:
            while conn.poll():
                inbox.append(conn.recv())
            msg = inbox.popleft() if inbox else conn.recv()
            kind = msg[0]
            if kind == "stop":
                return
            if kind == "rollback":
                _, after, gen = msg
                while applied and applied[-1][0] > after:
                    undo(applied.pop()[1])
                applied.clear()    # everything up to ``after`` is committed
            elif kind == "apply":
                applied.append((msg[1], apply(msg[2])))
            elif kind == "job":
                _, step, job_gen, committed = msg
                while applied and applied[0][0] <= committed:
                    applied.popleft()
                if job_gen != gen or any(m[0] == "rollback" for m in inbox):
                    conn.send(("skip", step))
                    continue
                rec = compute(step % n)
                conn.send(("done", step, rec))
                if changed(rec):
                    applied.append((step, apply(rec)))
    except Exception:   # noqa: BLE001 - the main process goes on alone
        try:
            conn.send(("error", traceback.format_exc()))
        except (OSError, EOFError):
            pass
