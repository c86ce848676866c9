"""Batch observation, distributed learning and the tree bank at scale (issue 15).

Prints, for each part, our time (Ray), the baseline's (local ``concurrent.futures`` processes,
or a Python scan for the tree bank), the ratio and peak memory (ru_maxrss of this process and of
its finished children). Sections: ``observe`` (N generated triplet clips through ``replay`` with
deduction), ``lab`` (a few generated kitchen videos through the ``lab`` pipeline), ``learn``
(epoch parsing time, serial / processes / Ray), ``treebank`` (query times over 10⁵ episodes).

    .venv/bin/python benchmarks/bench_batch.py [--clips 100] [--lab-clips 4] [--episodes 100000]
"""
from __future__ import annotations

import argparse
import json
import random
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def peak_mb() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, kids) / 1024


def triplet_clips(d: Path, n: int) -> list[Path]:
    from reasoner.macfg.generate import simulate_episode
    out = []
    for seed in range(n):
        p = d / f"clip{seed:04d}.txt"
        p.write_text("".join(f"{t.subject} {t.action} {t.patient}\n" for t in simulate_episode(10, seed=seed)))
        out.append(p)
    return out


ORDER = ["local", "ray"]


def run_both(plugin, clips, d: Path, workers: int, deduce: bool) -> dict:
    from reasoner.batch import run_batch
    times = {}
    for backend in ORDER:
        t0 = time.perf_counter()
        rep = run_batch(plugin, clips, d / backend, backend=backend, workers=workers, deduce=deduce)
        times[backend] = time.perf_counter() - t0
        times[backend + "_failed"] = sorted((o.sources[0], o.error) for o in rep.failed)
    same = sorted(p.read_text() for p in (d / "local" / "results").glob("*.json")) == \
        sorted(p.read_text() for p in (d / "ray" / "results").glob("*.json"))
    # clips the lexicon cannot interpret fail the same way on both backends (reported, not results)
    return {**times, "identical": same and times["local_failed"] == times["ray_failed"]}


def per_clip_cost(plugin, clips, deduce: bool) -> tuple[float, float]:
    """(first clip incl. one-time set-up, mean of the others) seconds in this process."""
    from reasoner.batch import ClipTask, clip_key, observe_clip
    ts = []
    for c in clips:
        t0 = time.perf_counter()
        try:
            observe_clip(ClipTask(clip_key(c, plugin, {}, deduce), str(c), plugin, (), deduce))
        except Exception:
            pass  # a clip the lexicon cannot interpret costs its time too
        ts.append(time.perf_counter() - t0)
    return ts[0], sum(ts[1:]) / max(1, len(ts) - 1)


def report_observe(name, n, workers, r, first, per):
    print(f"{name}: {n} clips ({len(r['local_failed'])} failed, e.g. {r['local_failed'][:1]}), {workers} workers; local {r['local']:.1f} s ({60 * n / r['local']:.1f} clips/min), "
          f"ray {r['ray']:.1f} s ({60 * n / r['ray']:.1f} clips/min), ray/local {r['ray'] / r['local']:.2f}, "
          f"identical results: {r['identical']}; peak {peak_mb():.0f} MB")
    print(f"  per-clip cost in one process: first {first:.2f} s (incl. set-up), then {per:.3f} s; "
          f"model T(N, W) = S + N*c/W with c = {per:.3f} s -> {60 * workers / per if per else 0:.0f} clips/min "
          f"on {workers} cores once set-up S is paid, W/c more per added core")


def bench_observe(n: int, workers: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        clips = triplet_clips(d, n)
        r = run_both("replay", clips, d, workers, deduce=True)
        first, per = per_clip_cost("replay", clips[:6], True)
        report_observe("observe replay+deduce", n, workers, r, first, per)


def bench_lab(n: int, workers: int) -> None:
    from perception_plugins.synth import render_kitchen_episode
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        clips = []
        for seed in range(n):
            p = d / f"kitchen{seed}.avi"
            render_kitchen_episode(p, seed=seed, width=160, height=120, frames=60)
            clips.append(p)
        r = run_both("lab", clips, d, workers, deduce=False)
        first, per = per_clip_cost("lab", clips[:2], False)
        report_observe("observe lab (160x120, 60 frames)", n, workers, r, first, per)


def bench_learn(workers: int, n_examples: int, epochs: int) -> None:
    from reasoner.batch.learn import learn_batch
    from reasoner.ccg import Lexicon
    from reasoner.ccg.training import read_examples
    examples = read_examples(ROOT / "corpora" / "maniac" / "train.jsonl")[:n_examples]
    seed = Lexicon.load(ROOT / "corpora" / "maniac" / "seed-syntax.ccg")
    texts, secs = {}, {}
    for backend in ("serial", "local", "ray"):
        res, s = learn_batch(examples, seed, backend=backend, epochs=epochs, workers=workers)
        texts[backend], secs[backend] = res.lexicon.to_text(), s
    fmt = lambda s: ", ".join(f"{x:.2f}" for x in s)
    print(f"learn: {len(examples)} examples, {epochs} epochs, {workers} workers; epoch parsing seconds "
          f"serial [{fmt(secs['serial'])}], local [{fmt(secs['local'])}], ray [{fmt(secs['ray'])}]; "
          f"ray/local (mean) {sum(secs['ray']) / sum(secs['local']):.2f}; identical lexicons: "
          f"{texts['serial'] == texts['local'] == texts['ray']}; peak {peak_mb():.0f} MB")


def bench_treebank(n: int, distinct: int) -> None:
    from reasoner.batch import ClipTask, TreeBankDB, observe_clip
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        clips = triplet_clips(d, distinct)
        t0 = time.perf_counter()
        real = []
        for i, c in enumerate(clips):
            try:
                real.append(observe_clip(ClipTask(f"k{i}", str(c), "replay", (), True)))
            except Exception:
                pass  # not interpretable by the lexicon: not stored
        distinct = len(real)
        t_obs = time.perf_counter() - t0
        rng = random.Random(0)
        results = [dict(real[rng.randrange(distinct)], key=f"episode{i:06d}") for i in range(n)]
        db_path = d / "tb.sqlite"
        t0 = time.perf_counter()
        with TreeBankDB(db_path) as db:
            for i in range(0, n, 5000):
                db.add_many([(r, None) for r in results[i:i + 5000]])
            t_ins = time.perf_counter() - t0
            counts = {t: db.count(t) for t in ("episodes", "triplets", "trees", "facts")}
            print(f"treebank: {n} episodes ({distinct} distinct deduced results, {t_obs:.1f} s to deduce), "
                  f"insert {t_ins:.1f} s, rows {counts}, file {db_path.stat().st_size / 2**20:.0f} MB")
            questions = {
                "exists x. divided(x)": lambda: {r["key"] for r in results
                                                 if any(f.startswith("divided(") for f in r["episode"]["final"])},
                "which episodes contain Cut": lambda: {r["key"] for r in results
                                                       if any(o.get("action") == "Cut" for o in r["observations"])},
                "what action usually follows Grasp of a knife": lambda: _follows_scan(results),
            }
            for q, scan in questions.items():
                t0 = time.perf_counter()
                ans = db.query(q, limit=None)
                t_q = time.perf_counter() - t0
                t0 = time.perf_counter()
                peer = scan()
                t_p = time.perf_counter() - t0
                agree = {r[0] for r in ans.rows} == peer if not q.startswith("what") else \
                    {r[0]: r[1] for r in ans.rows} == peer
                print(f"  {q!r}: ours {1000 * t_q:.1f} ms ({len(ans.rows)} rows), Python scan {1000 * t_p:.1f} ms, "
                      f"ratio {t_q / t_p:.2f}, agree {agree}; peak {peak_mb():.0f} MB")


def _follows_scan(results) -> dict:
    counts: dict = {}
    for r in results:
        trip = [o for o in r["observations"] if o.get("type") == "triplet"]
        for a, b in zip(trip, trip[1:]):
            if a["action"].lower() == "grasp" and a["patient"].lower() == "knife":
                counts[b["action"]] = counts.get(b["action"], 0) + 1
    return counts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", type=int, default=100)
    ap.add_argument("--lab-clips", type=int, default=4)
    ap.add_argument("--episodes", type=int, default=100_000)
    ap.add_argument("--distinct", type=int, default=200)
    ap.add_argument("--learn-examples", type=int, default=120)
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", choices=("observe", "lab", "learn", "treebank"), action="append")
    ap.add_argument("--ray-first", action="store_true", help="run the Ray backend before the local one")
    args = ap.parse_args(argv)
    if args.ray_first:
        ORDER.reverse()
    only = set(args.only or ("observe", "lab", "learn", "treebank"))
    if "observe" in only:
        bench_observe(args.clips, args.workers)
    if "lab" in only:
        bench_lab(args.lab_clips, args.workers)
    if "learn" in only:
        bench_learn(args.workers, args.learn_examples, args.epochs)
    if "treebank" in only:
        bench_treebank(args.episodes, args.distinct)
    return 0


if __name__ == "__main__":
    sys.exit(main())
