"""Distributed lexicon learning: each epoch's parsing (the expectations of every training
example) spread over processes or Ray workers, the lexicon and weights broadcast per epoch.

The learner (:func:`reasoner.ccg.learner.train` with a ``map_fn``) computes every example's
gradient from the weights at the epoch's start and applies them one example at a time in the
epoch's shuffled order. Workers only compute gradients, each a deterministic function of
(lexicon, weights, example); the floating-point sums (θ_f += η(g − λθ_f), the log-likelihood)
are done by the driver in that fixed order, so the learned lexicon is identical bit for bit on
one process, a process pool or Ray, whatever the chunking. A worker keeps the charts of the
last lexicon it saw (keyed by a digest of the lexicon text), so charts are rebuilt only when
pruning changes the lexicon.
"""
from __future__ import annotations

import hashlib
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..errors import MirrorError

__all__ = ["EpochMap", "learn_batch", "gradient_chunk"]

_MODEL: dict = {}


def gradient_chunk(lexicon, digest: str, weights: list, jobs) -> list:
    """A worker's share of one epoch: for each (tokens, meaning) job, ``(log P, [(entry index,
    gradient)])`` or None. The lexicon travels pickled (``digest`` names it, so a worker keeps
    its charts while the lexicon stays the same) and the weights as a list aligned with its
    entries."""
    from ..ccg.learner import ChartModel, example_gradient
    got = _MODEL.get(digest)
    if got is None:
        _MODEL.clear()
        got = _MODEL[digest] = (ChartModel(lexicon), {e: i for i, e in enumerate(lexicon.entries)})
    model, index = got
    theta = {e: weights[i] for e, i in index.items()}
    out = []
    for tokens, target in jobs:
        g = example_gradient(model, tokens, target, theta)
        out.append(None if g is None else (g[0], [(index[f], v) for f, v in g[1].items()]))
    return out


def _chunks(jobs, n: int) -> list:
    size = -(-len(jobs) // n) if jobs else 1
    return [jobs[i:i + size] for i in range(0, len(jobs), size)]


class EpochMap:
    """A ``map_fn`` for ``train``: ``serial`` (this process), ``local`` (a process pool) or
    ``ray``; use as a context manager. ``seconds`` holds each epoch's parsing time."""

    def __init__(self, backend: str = "local", workers: int | None = None, address: str | None = None):
        self.backend, self.workers = backend, workers or os.cpu_count() or 1
        self.seconds: list[float] = []
        self.pool = self.ray = None
        self.owned = False
        if backend == "local":
            self.pool = ProcessPoolExecutor(self.workers)
        elif backend == "ray":
            try:
                import ray
            except ImportError:
                raise MirrorError("the ray backend needs Ray: pip install 'mirror[distributed]'") from None
            self.ray = ray
            if not ray.is_initialized():
                kw = {"address": address} if address else {"num_cpus": self.workers}
                ray.init(log_to_driver=False, include_dashboard=False, **kw)
                self.owned = True
            self.remote = ray.remote(max_retries=3)(gradient_chunk)
        elif backend != "serial":
            raise MirrorError(f"unknown learning backend {backend!r} (serial, local, ray)")

    def __call__(self, lexicon, theta, jobs) -> list:
        t0 = time.perf_counter()
        text = lexicon.to_text()
        digest = hashlib.sha256(text.encode()).hexdigest()
        entries = lexicon.entries
        weights = [theta.get(e, 0.0) for e in entries]
        chunks = _chunks(list(jobs), self.workers)
        if self.backend == "serial":
            parts = [gradient_chunk(lexicon, digest, weights, c) for c in chunks]
        elif self.backend == "local":
            n = len(chunks)
            parts = list(self.pool.map(gradient_chunk, [lexicon] * n, [digest] * n, [weights] * n, chunks))
        else:
            lex_ref, weights_ref = self.ray.put(lexicon), self.ray.put(weights)   # broadcast once per epoch
            parts = self.ray.get([self.remote.remote(lex_ref, digest, weights_ref, c) for c in chunks])
        self.seconds.append(time.perf_counter() - t0)
        return [None if g is None else (g[0], {entries[i]: v for i, v in g[1]})
                for part in parts for g in part]

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()
        if self.owned:
            self.ray.shutdown()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def learn_batch(examples, seed_lexicon=None, output=None, backend: str = "local", address=None,
                epochs: int = 10, seed: int = 0, workers=None, progress=None, **settings):
    """Train with each epoch's parsing on ``backend``; write the lexicon to ``output`` (atomic).
    Returns the ``LearnResult`` and each epoch's parsing seconds."""
    from ..ccg import Lexicon
    from ..ccg.learner import LearnConfig, train
    from ..ccg.training import read_examples
    from ..fileio import atomic_write, check_writable
    from ..mind import ROOT
    if output is not None:
        check_writable(output)   # an unwritable path fails now, not after training
    if isinstance(examples, (str, Path)):
        examples = read_examples(examples)
    if seed_lexicon is None or isinstance(seed_lexicon, (str, Path)):
        seed_lexicon = Lexicon.load(seed_lexicon or ROOT / "corpora" / "maniac" / "seed-syntax.ccg")
    say = progress or (lambda m: None)
    with EpochMap(backend, workers, address) as fn:
        result = train(examples, seed_lexicon, LearnConfig(epochs=epochs, seed=seed, **settings),
                       progress=lambda st: say(f"epoch {st.epoch}: log-likelihood {st.log_likelihood:.4f}, "
                                               f"accuracy {st.accuracy:.3f}, parsing {fn.seconds[-1]:.2f} s"),
                       map_fn=fn)
        seconds = list(fn.seconds)
    if output is not None:
        atomic_write(output, result.lexicon.to_text())
    return result, seconds
