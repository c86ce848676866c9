"""Benchmark of reasoner.macfg: the Viterbi parser against NLTK's ViterbiParser (the thesis's
parser) on the same random visual sentences, and the on-line parser's throughput on a long
generated triplet stream (no peer: NLTK has no on-line MACFG parser).

    .venv/bin/python benchmarks/bench_macfg.py [--sentences 300] [--triplets 100000] [--seed 0]

Prints our time, the peer's time, their ratio and peak memory (tracemalloc) for the Viterbi
parser; triplets per second, per-window cost and peak RSS for the on-line parser.
"""
from __future__ import annotations

import argparse
import gc
import itertools
import random
import resource
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import nltk  # noqa: E402

from reasoner.macfg import OnlineParser, ViterbiParser, nltk_equivalent, random_visual_sentence, simulate_episode  # noqa: E402
from reasoner.macfg.generate import iter_episode  # noqa: E402
from reasoner.macfg.viterbi import from_nltk_tree  # noqa: E402


def peak_kib(fn) -> float:
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1024


def best_of(fn, repeat: int) -> tuple[float, float]:
    """Best wall-clock and best CPU (process) time of ``repeat`` runs: CPU time is the steadier
    figure on a shared machine, wall-clock the one a user waits."""
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus)


def bench_viterbi(n: int, seed: int, repeat: int) -> None:
    rng = random.Random(seed)
    sentences = [random_visual_sentence(rng) for _ in range(n)]
    ours = ViterbiParser()
    prepared = [nltk_equivalent(vs) for vs in sentences]

    def run_ours():
        return [ours.parse(vs)[0] for vs in sentences]

    def run_nltk_parse_only():
        return [next(nltk.ViterbiParser(g).parse(toks)) for g, toks in prepared]

    def run_nltk_with_grammar():
        out = []
        for vs in sentences:
            g, toks = nltk_equivalent(vs)
            out.append(next(nltk.ViterbiParser(g).parse(toks)))
        return out

    a, b = run_ours(), run_nltk_parse_only()
    agree = all(from_nltk_tree(t) == p.tree and abs(t.prob() - p.probability) <= 1e-9 * p.probability
                for p, t in zip(a, b))
    (t_ours, c_ours), (t_nltk, c_nltk) = best_of(run_ours, repeat), best_of(run_nltk_parse_only, repeat)
    t_full, c_full = best_of(run_nltk_with_grammar, 1)
    m_ours, m_nltk = peak_kib(run_ours), peak_kib(run_nltk_parse_only)
    print(f"Viterbi parse of {n} random visual sentences (48 objects, 6 grasps, 10 actions; seed {seed}; "
          f"best of {repeat}; wall-clock / CPU time)")
    for name, wall, cpu, mem in (("ours (reasoner.macfg.ViterbiParser)", t_ours, c_ours, m_ours),
                                 ("peer (nltk.ViterbiParser, parse only)", t_nltk, c_nltk, m_nltk),
                                 ("peer (nltk, building the sentence PCFG)", t_full, c_full, None)):
        print(f"  {name:42s} {wall * 1e3:8.1f} / {cpu * 1e3:8.1f} ms  {wall / n * 1e6:8.1f} / {cpu / n * 1e6:8.1f} us/sentence"
              + (f"  peak {mem:6.0f} KiB" if mem is not None else ""))
    print(f"  ratio peer/ours, wall-clock: {t_nltk / t_ours:.1f}x (parse only), {t_full / t_ours:.1f}x (with grammar); "
          f"CPU: {c_nltk / c_ours:.1f}x, {c_full / c_ours:.1f}x; same trees and probabilities: {agree}")


def _feed_windows(parser, chunks) -> tuple[list[float], list[float], float, float]:
    """Wall-clock and CPU seconds per observation for each window fed, and the two totals."""
    walls, cpus, wall, cpu = [], [], 0.0, 0.0
    for chunk in chunks:
        t0, c0 = time.perf_counter(), time.process_time()
        for t in chunk:
            parser.feed(t)
        w, c = time.perf_counter() - t0, time.process_time() - c0
        walls.append(w / len(chunk))
        cpus.append(c / len(chunk))
        wall, cpu = wall + w, cpu + c
    return walls, cpus, wall, cpu


def _chunked(iterator, size: int):
    """Lists of ``size`` items, each made before it is fed (generation stays out of the timing)."""
    while True:
        chunk = list(itertools.islice(iterator, size))
        if not chunk:
            return
        yield chunk


def bench_online(n: int, seed: int, window: int = 10_000) -> None:
    print(f"On-line MACFG parser on a generated stream of {n} triplets (simulate_episode, seed {seed}); no peer")

    def default_run():
        stream = simulate_episode(n, seed=seed)
        return OnlineParser(), [stream[i:i + window] for i in range(0, n, window)]

    def live_run():
        return OnlineParser(max_history=1000), _chunked(iter_episode(n, seed=seed), window)

    for what, make in (("live stream: generated window by window, max_history=1000", live_run),
                       ("whole stream in memory, full history kept (the default)", default_run)):
        parser, chunks = make()  # the previous run's parser and stream are garbage by now
        gc.collect()
        rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        walls, cpus, wall, cpu = _feed_windows(parser, chunks)
        rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        rate, cpu_rate = n / wall, n / cpu
        first, last = statistics.mean(cpus[:2]), statistics.mean(cpus[-2:])
        print(f"  {what}:")
        print(f"    wall-clock {rate:,.0f} triplets/s = {rate / 30:,.0f}x the 30 observations/s of perception; "
              f"CPU {cpu_rate:,.0f} triplets/s = {cpu_rate / 30:,.0f}x")
        print(f"    CPU cost per observation by window of {window}: " + " ".join(f"{c * 1e6:.0f}" for c in cpus)
              + f" us; last/first {last / first:.2f} (flat = 1)")
        print(f"    max forest {max(len(s.forest) for s in parser.history)} trees; history kept "
              f"{len(parser.history)} steps; peak RSS growth {(rss1 - rss0) / 1024:.0f} MiB")
        del parser, chunks


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sentences", type=int, default=300)
    ap.add_argument("--triplets", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    bench_viterbi(args.sentences, args.seed, args.repeat)
    bench_online(args.triplets, args.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
