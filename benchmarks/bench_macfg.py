"""Benchmark of reasoner.macfg: the Viterbi parser against NLTK's ViterbiParser (the thesis's
parser) on the same random visual sentences, and the on-line parser's throughput on a long
generated triplet stream (no peer: NLTK has no on-line MACFG parser).

    .venv/bin/python benchmarks/bench_macfg.py [--sentences 300] [--triplets 100000] [--seed 0]

Prints our time, the peer's time, their ratio and peak memory (tracemalloc) for the Viterbi
parser; triplets per second, per-window cost and peak RSS for the on-line parser.
"""
from __future__ import annotations

import argparse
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


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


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
    t_ours = best_of(run_ours, repeat)
    t_nltk = best_of(run_nltk_parse_only, repeat)
    t_nltk_full = best_of(run_nltk_with_grammar, 1)
    m_ours, m_nltk = peak_kib(run_ours), peak_kib(run_nltk_parse_only)
    print(f"Viterbi parse of {n} random visual sentences (48 objects, 6 grasps, 10 actions; seed {seed}; "
          f"best of {repeat})")
    print(f"  ours (reasoner.macfg.ViterbiParser)      {t_ours * 1e3:9.1f} ms  {t_ours / n * 1e6:8.1f} us/sentence  "
          f"peak {m_ours:8.0f} KiB")
    print(f"  peer (nltk.ViterbiParser, parse only)    {t_nltk * 1e3:9.1f} ms  {t_nltk / n * 1e6:8.1f} us/sentence  "
          f"peak {m_nltk:8.0f} KiB")
    print(f"  peer (nltk, building the sentence PCFG)  {t_nltk_full * 1e3:9.1f} ms  {t_nltk_full / n * 1e6:8.1f} us/sentence")
    print(f"  ratio peer/ours: {t_nltk / t_ours:.1f}x (parse only), {t_nltk_full / t_ours:.1f}x (with grammar); "
          f"same trees and probabilities: {agree}")


def _feed_windows(parser, triplets, n: int, window: int) -> list[float]:
    """Seconds per observation in consecutive windows of ``window`` observations."""
    it, out = iter(triplets), []
    for start in range(0, n, window):
        size = min(window, n - start)
        t0 = time.perf_counter()
        for _ in range(size):
            parser.feed(next(it))
        out.append((time.perf_counter() - t0) / size)
    return out


def bench_online(n: int, seed: int, window: int = 10_000) -> None:
    print(f"On-line MACFG parser on a generated stream of {n} triplets (simulate_episode, seed {seed}); no peer")
    runs = [("whole stream in memory, full history kept (the default)",
             OnlineParser(), simulate_episode(n, seed=seed)),
            ("live stream: triplets generated one by one, max_history=1000",
             OnlineParser(max_history=1000), iter_episode(n, seed=seed))]
    for what, parser, triplets in runs:
        rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        windows = _feed_windows(parser, triplets, n, window)
        rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        total = sum(windows) * window
        rate = n / total
        first, last = statistics.mean(windows[:2]), statistics.mean(windows[-2:])
        print(f"  {what}:")
        print(f"    {rate:,.0f} triplets/s = {rate / 30:,.0f}x the 30 observations/s of perception; "
              f"per-observation cost by window of {window}: " + " ".join(f"{w * 1e6:.0f}" for w in windows) + " us")
        print(f"    last/first windows {last / first:.2f} (flat = 1); median window {statistics.median(windows) * 1e6:.1f} us; "
              f"max forest {max(len(s.forest) for s in parser.history)} trees; peak RSS growth {(rss1 - rss0) / 1024:.0f} MiB")
        del parser, triplets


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
