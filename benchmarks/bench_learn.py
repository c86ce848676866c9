"""Benchmark of the lexicon learner (``reasoner.ccg.learner``): training time against corpus size,
and learning curves.

    python benchmarks/bench_learn.py                    # scale: 120, 1,000, 10,000 pairs; curves
    python benchmarks/bench_learn.py --sizes 120 1000 10000 100000 --epochs 3
    python benchmarks/bench_learn.py --curves-only

Scale: each size runs in its own process (peak RSS from ``resource``); pairs come from
``corpora/maniac/make_corpora.generated_pairs`` (Table 6.1 patterns, objects drawn per action).
Reported: wall and CPU seconds of ``train`` (GENLEX + SGD epochs), their split, peak memory,
and the growth exponent b of time ≈ a·N^b (least squares on log–log). There is no peer: NLTK
has a CCG parser but no lexicon learner, so no ratio is printed.

Curves: trained (``learner.train``, the one learner) on the first k ∈ {1, 2, 4, 8, 15} versions
of each action of ``corpora/maniac/train.jsonl``; coverage, exact match and logical equivalence
on the held-out ``test_chains.jsonl`` (90 triplets, 21 with verbs training never shows, read
through the learned lexicon's ``generalize wordnet`` as ``mirror evaluate`` reads them), and
exact match on the training versions not used (none for k = 15); then the same learner with
``update="perceptron"`` on all 120 pairs. The MANIAC figures of issue 24 (k = 15: test_chains
coverage, exact, equivalence; the curve; the perceptron's test_chains figures) end the output
as lines ``TABLE24<TAB>figure<TAB>value``.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
CORPUS = ROOT / "corpora" / "maniac"


def _generator():
    spec = importlib.util.spec_from_file_location("make_corpora", CORPUS / "make_corpora.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def one(n: int, epochs: int, workers: int) -> dict:
    from reasoner.ccg import Lexicon
    from reasoner.ccg.learner import LearnConfig, train
    from reasoner.ccg.training import parse_examples
    rows = _generator().generated_pairs(n)
    examples = parse_examples("".join(json.dumps(r) + "\n" for r in rows), f"<generated {n}>")
    seed = Lexicon.load(CORPUS / "seed-syntax.ccg")
    marks = []
    w0, c0 = time.perf_counter(), time.process_time()
    res = train(examples, seed, LearnConfig(epochs=epochs, workers=workers),
                progress=lambda st: marks.append((time.perf_counter() - w0, time.process_time() - c0)))
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    first = marks[0] if marks else (wall, cpu)
    return {"n": n, "epochs": epochs, "wall_s": wall, "cpu_s": cpu,
            "first_epoch_wall_s": first[0], "later_epochs_wall_s": wall - first[0],
            "first_epoch_cpu_s": first[1], "later_epochs_cpu_s": cpu - first[1],
            "distinct": len({e.tokens for e in examples}),
            "entries": len(res.lexicon.entries) - len(seed.entries), "proposed": res.proposed,
            "final_accuracy": res.epochs[-1].accuracy if res.epochs else None,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def exponent(points) -> float:
    xs = [math.log(p[0]) for p in points]
    ys = [math.log(p[1]) for p in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def scale(sizes, epochs, workers) -> None:
    print(f"training time vs corpus size ({epochs} epochs, {workers} worker(s); no peer learner exists)")
    print(f"{'pairs':>8} {'distinct':>8} {'wall s':>9} {'cpu s':>9} {'cpu ep.1':>9} {'cpu rest':>9} "
          f"{'entries':>7} {'acc':>5} {'peak MB':>8}")
    rows = []
    for n in sizes:
        proc = subprocess.run([sys.executable, __file__, "--one", str(n), "--epochs", str(epochs),
                               "--workers", str(workers)], capture_output=True, text=True)
        if proc.returncode != 0:
            print(f"{n:>8} failed: {proc.stderr.strip().splitlines()[-1:]}")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        rows.append(r)
        print(f"{r['n']:>8} {r['distinct']:>8} {r['wall_s']:>9.2f} {r['cpu_s']:>9.2f} "
              f"{r['first_epoch_cpu_s']:>9.2f} {r['later_epochs_cpu_s']:>9.2f} {r['entries']:>7} "
              f"{r['final_accuracy']:>5.2f} {r['peak_rss_mb']:>8.1f}", flush=True)
    if len(rows) >= 2:
        print(f"growth exponent (cpu time ~ N^b): b = {exponent([(r['n'], r['cpu_s']) for r in rows]):.2f}; "
              f"wall: b = {exponent([(r['n'], r['wall_s']) for r in rows]):.2f}")
        big = [r for r in rows if r["n"] >= 1000]
        if len(big) >= 2:
            print(f"  over N >= 1000: cpu b = {exponent([(r['n'], r['cpu_s']) for r in big]):.2f}")
        if epochs >= 2:
            print(f"  epochs 2..{epochs} (SGD over the pruned lexicon): cpu b = "
                  f"{exponent([(r['n'], r['later_epochs_cpu_s']) for r in rows]):.2f}")
        print("  (GENLEX and the first, unpruned charts are paid once per distinct pair; the "
              "generator has at most 249 distinct triplets)")


def curves() -> None:
    from reasoner.ccg import Lexicon
    from reasoner.ccg.evaluation import evaluate, summary
    from reasoner.ccg.learner import LearnConfig, train
    from reasoner.ccg.training import read_examples
    seed = Lexicon.load(CORPUS / "seed-syntax.ccg")
    data = read_examples(CORPUS / "train.jsonl")
    test = read_examples(CORPUS / "test_chains.jsonl")
    print("learning curve (learner.train, the one learner: SGD update, 10 epochs; held-out = "
          "test_chains.jsonl, 90 triplets, parsed as 'mirror evaluate' parses them, unseen "
          "verbs by the learned lexicon's 'generalize wordnet'; unused = the training versions "
          "not trained on)")
    print(f"{'versions':>8} {'pairs':>5} {'coverage':>9} {'exact':>9} {'equiv.':>9} "
          f"{'general.':>9} {'unused':>12} {'train s':>8}")
    table = []
    for k in (1, 2, 4, 8, 15):
        used = [e for e in data if int(e.id.rsplit("-", 1)[1]) <= k]
        rest = [e for e in data if int(e.id.rsplit("-", 1)[1]) > k]
        t0 = time.perf_counter()
        lex = train(used, seed, LearnConfig(epochs=10)).lexicon
        dt = time.perf_counter() - t0
        held = summary(evaluate(lex, test))
        un = summary(evaluate(lex, rest)) if rest else None
        un_s = f"{un['exact']}/{un['examples']}" if un else "-"
        n = held["examples"]
        print(f"{k:>8} {len(used):>5} {held['parsed']:>5}/{n:<3} {held['exact']:>5}/{n:<3} "
              f"{held['equivalent']:>5}/{n:<3} {held['generalised_examples']:>5}/{n:<3} "
              f"{un_s:>12} {dt:>8.1f}", flush=True)
        table.append((f"learning curve held-out exact, {k} version(s) ({len(used)} pairs)",
                      f"{held['exact']}/{n}"))
        if un is not None:
            table.append((f"learning curve unused training exact, {k} version(s)",
                          f"{un['exact']}/{un['examples']}"))
        if k == 15:
            table[:0] = [("test_chains coverage", f"{held['parsed']}/{n}"),
                         ("test_chains exact match", f"{held['exact']}/{n}"),
                         ("test_chains logical equivalence", f"{held['equivalent']}/{n}"),
                         ("test_chains with generalised entries",
                          f"{held['generalised_examples']}/{n} ({held['generalised_exact']} exact)")]
    t0 = time.perf_counter()      # the same learner with the perceptron update, all 120 pairs
    lex = train(data, seed, LearnConfig(epochs=10, update="perceptron")).lexicon
    dt = time.perf_counter() - t0
    held = summary(evaluate(lex, test))
    n = held["examples"]
    print(f"perceptron update (120 pairs, 10 epochs, {dt:.1f} s): coverage {held['parsed']}/{n}, "
          f"exact {held['exact']}/{n}, equivalence {held['equivalent']}/{n}, generalised "
          f"{held['generalised_examples']}/{n}", flush=True)
    table += [("test_chains coverage, perceptron update", f"{held['parsed']}/{n}"),
              ("test_chains exact match, perceptron update", f"{held['exact']}/{n}"),
              ("test_chains logical equivalence, perceptron update", f"{held['equivalent']}/{n}")]
    for figure, value in table:     # the issue-24 table: one line per figure
        print(f"TABLE24\t{figure}\t{value}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[120, 1000, 10000])
    ap.add_argument("--epochs", type=int, default=3)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--one", type=int)
    ap.add_argument("--curves-only", action="store_true")
    ap.add_argument("--scale-only", action="store_true")
    a = ap.parse_args()
    if a.one is not None:
        print(json.dumps(one(a.one, a.epochs, a.workers)))
        return
    if not a.curves_only:
        scale(a.sizes, a.epochs, a.workers)
    if not a.scale_only:
        curves()


if __name__ == "__main__":
    main()
