"""Benchmark of reasoner.macfg: the Viterbi parser against NLTK's ViterbiParser (the thesis's
parser) on the same random visual sentences, and the on-line parser's throughput on a long
generated triplet stream (no peer: NLTK has no on-line MACFG parser).

    .venv/bin/python benchmarks/bench_macfg.py [--sentences 300] [--triplets 100000] [--seed 0]
        [--cli-sentences 4000] [--cli-observations 100002] [--million] [--quick] [--profile DIR]
        [--baseline DIR] [--cli-only] [--rss 10000,100000,1000000]

Prints our time, the peer's time, their ratio and peak memory (tracemalloc) for the Viterbi
parser; triplets per second, per-window cost and peak RSS for the on-line parser.

The end-to-end rows of issue 26 run the installed CLI as a user would, JSON in and out, each in
its own process (CPU time and peak RSS of that process from ``wait4``):
- ``mirror commands FILE --json`` on 4,000 random visual sentences, per sentence with start-up
  excluded (the run on 4,000 minus a run on one sentence), against NLTK's ViterbiParser on the
  same sentences in this process (its per-sentence PCFG built, and parse only);
- ``mirror trees FILE`` on 100,002 generated observations (observations/s, start-up included),
  and with ``--million`` on 10^6 as well: the same rate and a bounded RSS show a flat cost.
``--rss SIZES`` (comma-separated line counts) reports the peak RSS of ``mirror commands FILE --json``
and ``mirror trees FILE`` on inputs of those lengths (visual sentences over a small vocabulary,
4 objects, 3 actions, 3 grasps, about 0.4 KiB a line, so that 10^6 lines is a 0.4 GB file; the
text bound is raised for the runs so the longest file is read): a flat peak shows the input
streamed, one growing with the file shows it held whole.
``--profile DIR`` saves a cProfile of each CLI run (in-process) as ``macfg_<command>.prof``.
``--baseline DIR`` runs the CLI rows a second time with the ``reasoner`` package of DIR (a copy of
an earlier commit: ``git archive COMMIT reasoner | tar -x -C DIR``), in the same run, for figures
before and after a change against the same peer.

The rows of issue 26's table are printed last, one line each, tab-separated, for ``make bench``
(``benchmarks/run_all.py`` collects them)::

    TABLE26<TAB>work<TAB>peer and its time<TAB>ours<TAB>ratio<TAB>peak MiB<TAB>goal
"""
from __future__ import annotations

import argparse
import gc
import itertools
import os
import random
import resource
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import nltk

from reasoner.macfg import (
    OnlineParser,
    ViterbiParser,
    nltk_equivalent,
    random_visual_sentence,
    simulate_episode,
)
from reasoner.macfg.generate import Vocabulary, default_vocabulary, iter_episode
from reasoner.macfg.viterbi import from_nltk_tree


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


# the CLI as `mirror` runs it, reporting its own peak RSS at exit: VmHWM belongs to the process's
# own address space (ru_maxrss would count the benchmark's pages: Linux carries a parent's peak
# into a child across fork/spawn and exec)
_CHILD = """import atexit, sys
def _hwm():
    try:
        with open('/proc/self/status') as f:
            sys.stderr.write(''.join('@' + l for l in f if l.startswith('VmHWM')))
    except OSError:
        pass
atexit.register(_hwm)
from reasoner.cli import main
sys.argv[0] = 'mirror'
sys.exit(main(sys.argv[1:]))
"""
MIRROR = [sys.executable, "-c", _CHILD]


def _mirror(root: str | None) -> list[str]:
    """The command line of a ``mirror`` process, its ``reasoner`` package from ``root`` if given."""
    if root is None:
        return MIRROR
    return [sys.executable, "-c", f"import sys; sys.path.insert(0, {str(Path(root).resolve())!r})\n" + _CHILD]


def run_cli(args: list[str], root: str | None = None, env: dict | None = None) -> tuple[float, float, int]:
    """CPU seconds (user + sys), wall seconds and peak RSS (KiB) of one ``mirror`` process; its
    stdout goes to /dev/null. Started with posix_spawn and reaped with wait4 for its own usage."""
    with tempfile.TemporaryFile() as err:
        actions = [(os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
                   (os.POSIX_SPAWN_DUP2, err.fileno(), 2)]
        t0 = time.perf_counter()
        pid = os.posix_spawn(sys.executable, _mirror(root) + args, {**os.environ, **(env or {})},
                             file_actions=actions)
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - t0
        code = os.waitstatus_to_exitcode(status)
        err.seek(0)
        text = err.read().decode()
        if code != 0:
            raise SystemExit(f"mirror {' '.join(args)} failed ({code}): {text}")
    hwm = [int(line.split()[1]) for line in text.splitlines() if line.startswith("@VmHWM")]
    return usage.ru_utime + usage.ru_stime, wall, hwm[0] if hwm else usage.ru_maxrss


def profile_cli(args: list[str], path: Path) -> None:
    import contextlib
    import cProfile
    import io

    from reasoner.cli import main as mirror_main
    with contextlib.redirect_stdout(io.StringIO()):
        cProfile.runctx("mirror_main(args)", {"mirror_main": mirror_main, "args": args}, {}, str(path))


def write_sentences(path: Path, n: int, seed: int) -> list:
    rng = random.Random(seed)
    sentences = [random_visual_sentence(rng) for _ in range(n)]
    with open(path, "w", encoding="utf-8") as f:
        f.writelines(vs.model_dump_json(exclude={"type"}) + "\n" for vs in sentences)
    return sentences


def _per_sentence(tmp: Path, n: int, runs: int, root: str | None) -> tuple[float, float, int]:
    """Our CPU seconds per sentence of ``mirror commands FILE --json`` with start-up excluded (the
    best of ``runs`` on n sentences minus the best of ``runs`` on one, alternating: the difference
    of two process times, so one slow run of either moves it by its whole delay), the start-up,
    and the peak RSS (KiB) of the n-sentence runs."""
    big, one = [], []
    for _ in range(runs):
        big.append(run_cli(["commands", str(tmp / "vs.jsonl"), "--json"], root))
        one.append(run_cli(["commands", str(tmp / "one.jsonl"), "--json"], root))
    start = min(o[0] for o in one)
    return (min(r[0] for r in big) - start) / (n - 1), start, max(r[2] for r in big)


def _trees_rate(tmp: Path, n: int, seed: int, root: str | None) -> tuple[float, float, float, float, int]:
    """``mirror trees FILE`` on n generated observations (best CPU of 2): observations/s with and
    without start-up, wall-clock observations/s, CPU us per observation, peak RSS (KiB)."""
    path = tmp / f"trip{n}.txt"
    if not path.exists():
        with open(path, "w", encoding="utf-8") as f:
            f.writelines(f"{t.subject} {t.action} {t.patient}\n" for t in iter_episode(n, seed=seed))
    start = min(run_cli(["trees", str(tmp / "trip1.txt")], root)[0] for _ in range(2))
    cpu, wall, rss = min((run_cli(["trees", str(path)], root) for _ in range(2)), key=lambda r: r[0])
    return n / cpu, n / (cpu - start), n / wall, (cpu - start) / n * 1e6, rss


def bench_cli(n_sentences: int, n_obs: int, million: bool, seed: int, peer_sentences: int,
              profile_dir: str | None, baseline: str | None = None, runs: int = 3) -> list[str]:
    """The end-to-end rows; returns issue 26's table rows (TABLE26 lines) for them."""
    print(f"End to end through the CLI (one process per run; CPU = user + sys of that process; "
          f"load {os.getloadavg()[0]:.1f} at start)")
    table = []
    roots = [(None, "ours")] + ([(baseline, f"before ({baseline})")] if baseline else [])
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        sentences = write_sentences(tmp / "vs.jsonl", n_sentences, seed)
        write_sentences(tmp / "one.jsonl", 1, seed)
        # the peer on the first sentences, in this process: its PCFG built per sentence, and
        # parse only (best of runs, as ours)
        subset = sentences[:peer_sentences]
        t_full = best_of(lambda: [next(nltk.ViterbiParser(nltk_equivalent(vs)[0]).parse(nltk_equivalent(vs)[1]))
                                  for vs in subset], runs)[1] / len(subset)
        prepared = [nltk_equivalent(vs) for vs in subset]
        t_parse = best_of(lambda: [next(nltk.ViterbiParser(g).parse(toks)) for g, toks in prepared], runs)[1] / len(subset)
        print(f"  mirror commands FILE --json, {n_sentences} visual sentences (48 objects, 10 actions, 6 grasps):")
        print(f"    peer nltk.ViterbiParser on {len(subset)} of them: {t_full * 1e3:.2f} ms/sentence building the "
              f"sentence PCFG, {t_parse * 1e3:.2f} ms parse only (CPU, best of {runs})")
        for root, who in roots:
            ours, start, rss = _per_sentence(tmp, n_sentences, runs, root)
            ratio = t_full / ours
            print(f"    {who}: {ours * 1e3:.3f} ms/sentence CPU (start-up {start:.2f} s excluded), peak RSS "
                  f"{rss / 1024:.0f} MiB; ratio {ratio:.1f}x (with the PCFG), {t_parse / ours:.1f}x (parse only); "
                  f"goal >= 50x: {'met' if ratio >= 50 else 'not met'}", flush=True)
            if root is None:
                table.append(f"TABLE26\tmirror commands --json, {n_sentences} sentences, per sentence\t"
                             f"nltk ViterbiParser {t_full * 1e3:.2f} ms (its PCFG built; parse only "
                             f"{t_parse * 1e3:.2f} ms)\t{ours * 1e3:.3f} ms\t{ratio:.1f}x\t{rss / 1024:.0f}\t"
                             f">= 50x: {'met' if ratio >= 50 else 'not met'}")
        sizes = [n_obs] + ([1_000_000] if million else [])
        (tmp / "trip1.txt").write_text("LeftHand Grasp Knife\n", encoding="utf-8")
        for root, who in roots:
            for n in sizes:
                rate, rate_run, rate_wall, us, rss = _trees_rate(tmp, n, seed, root)
                verdict = ("met" if rate >= 30_000 else "met without start-up" if rate_run >= 30_000 else "not met")
                print(f"  mirror trees FILE, {n:,} observations (penn out), {who}: {rate:,.0f} obs/s CPU with "
                      f"start-up, {rate_run:,.0f} without; {rate_wall:,.0f} obs/s wall; {us:.1f} us/observation; "
                      f"peak RSS {rss / 1024:.0f} MiB; goal >= 30,000 obs/s: {verdict}", flush=True)
                if root is None:
                    table.append(f"TABLE26\tmirror trees on-line MACFG, {n} observations\t—\t{rate:,.0f} obs/s "
                                 f"({us:.1f} us/observation after start-up)\t—\t{rss / 1024:.0f}\t"
                                 f">= 30000 obs/s: {verdict}")
        if profile_dir:
            out = Path(profile_dir)
            out.mkdir(parents=True, exist_ok=True)
            profile_cli(["commands", str(tmp / "vs.jsonl"), "--json"], out / "macfg_commands.prof")
            profile_cli(["trees", str(tmp / f"trip{n_obs}.txt")], out / "macfg_trees.prof")
            print(f"  profiles saved in {out}/macfg_commands.prof, macfg_trees.prof")
    print()
    return table


def bench_rss(sizes: list[int], seed: int, baseline: str | None) -> list[str]:
    """Peak RSS of ``mirror commands FILE --json`` and ``mirror trees FILE`` by input length."""
    v = default_vocabulary()
    small = Vocabulary(v.objects[:4], v.actions[:3], v.grasps[:3])
    roots = [(None, "ours")] + ([(baseline, "before")] if baseline else [])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        rng = random.Random(seed)
        for n in sizes:
            with open(tmp / f"vs{n}.jsonl", "w", encoding="utf-8") as f:
                for start in range(0, n, 10_000):
                    f.writelines(random_visual_sentence(rng, small).model_dump_json(exclude={"type"}) + "\n"
                                 for _ in range(min(10_000, n - start)))
            with open(tmp / f"trip{n}.txt", "w", encoding="utf-8") as f:
                f.writelines(f"{t.subject} {t.action} {t.patient}\n" for t in iter_episode(n, seed=seed))
        biggest = max((tmp / name).stat().st_size for name in os.listdir(tmp))
        env = {"MIRROR_MAX_TEXT_BYTES": str(max(biggest + 1, 64 << 20))}
        print(f"Peak RSS by input length (VmHWM of the mirror process; text bound raised to {int(env['MIRROR_MAX_TEXT_BYTES']):,} "
              f"bytes; load {os.getloadavg()[0]:.1f} at start)")
        for command, name in (("commands", "vs{}.jsonl"), ("trees", "trip{}.txt")):
            for root, who in roots:
                cells = []
                for n in sizes:
                    path = tmp / name.format(n)
                    argv = [command, str(path)] + (["--json"] if command == "commands" else [])
                    cpu, _, rss = run_cli(argv, root, env)
                    cells.append(f"{n:,} lines ({path.stat().st_size / 2**20:,.0f} MiB): {rss / 1024:,.0f} MiB "
                                 f"({cpu / n * 1e6:.1f} us/line CPU)")
                    rows.append(f"RSS\t{command}\t{who}\t{n}\t{path.stat().st_size}\t{rss}\t{cpu:.2f}")
                print(f"  mirror {command}, {who}: " + "; ".join(cells), flush=True)
    print(f"  load {os.getloadavg()[0]:.1f} at end")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sentences", type=int, default=300)
    ap.add_argument("--triplets", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cli-sentences", type=int, default=4000)
    ap.add_argument("--cli-observations", type=int, default=100_002)
    ap.add_argument("--peer-sentences", type=int, default=200, help="sentences NLTK parses for its per-sentence cost")
    ap.add_argument("--million", action="store_true", help="also run mirror trees on 10^6 observations")
    ap.add_argument("--quick", action="store_true", help="smaller CLI runs")
    ap.add_argument("--profile", metavar="DIR", help="save cProfiles of the CLI runs")
    ap.add_argument("--baseline", metavar="DIR", help="also run the CLI rows with DIR's reasoner package (before)")
    ap.add_argument("--cli-only", action="store_true", help="only the end-to-end CLI rows")
    ap.add_argument("--rss", metavar="SIZES", help="only the peak RSS rows, at these line counts (e.g. 10000,100000)")
    args = ap.parse_args(argv)
    if args.quick:
        args.cli_sentences, args.cli_observations, args.peer_sentences = 1000, 30_000, 60
    if args.baseline and not (Path(args.baseline) / "reasoner" / "__init__.py").is_file():
        ap.error(f"--baseline {args.baseline}: no reasoner package there")
    if args.rss:
        print("\n".join(bench_rss([int(n) for n in args.rss.split(",")], args.seed, args.baseline)))
        return 0
    table = bench_cli(args.cli_sentences, args.cli_observations, args.million, args.seed, args.peer_sentences,
                      args.profile, args.baseline, args.repeat)
    if not args.cli_only:
        bench_viterbi(args.sentences, args.seed, args.repeat)
        bench_online(args.triplets, args.seed)
    print("\n".join(table))   # the rows of issue 26's table (collected by run_all.py)
    return 0


if __name__ == "__main__":
    sys.exit(main())
