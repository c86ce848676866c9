"""GeoQuery (Geo880) benchmark: train on folds 0–9 (600), test on test.ccg (280).

    .venv/bin/python benchmarks/geoquery.py [--data DIR] [--json] [--quick] [--only LEARNER]
                                            [--profile FILE]

Prints precision (correct / parsed), recall (correct / all), F1, training and test time for
the inverse-λ learner and the ZC05 template-GENLEX baseline, the published figures, and the
most frequent error kinds. ``--json`` prints one object for the main (inverse-λ) learner.
``--quick``: train on the first 40 pairs of fold 0, test on the first 40 of fold 1, one epoch
(for CI). The main learner's GENLEX is inverse-λ, with inverse-λ and the ZC05 templates
together where inverse-λ alone reaches no correct parse (``reasoner.ccg.learner.train`` with
``update="perceptron"``: ``reasoner.ccg.online``; ``reasoner.spf`` reads the data);
``--only factored`` runs the experimental factored-lexicon learner instead. The data (GPL) is
read from ``../shared/geoquery`` relative to the repository root unless ``--data`` is given.
``--profile FILE`` saves a cProfile (``pstats``) of the main learner's training to FILE.

The main learner's row of issue 26's table is printed last, tab-separated, for ``make bench``
(``benchmarks/run_all.py`` collects it); its goal (≤ 120 s, the closing figures of the GeoQuery
work: :data:`CLOSING`) is judged on the full run, 600 pairs × 3 epochs::

    TABLE26<TAB>work<TAB>peer and its time<TAB>ours<TAB>ratio<TAB>peak MiB<TAB>goal
"""
from __future__ import annotations

import argparse
import cProfile
import json
import resource
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from dataclasses import replace

from reasoner.ccg.learner import LearnConfig, train
from reasoner.ccg.lexicon import Lexicon
from reasoner.ccg.online import RULES, Settings, evaluate
from reasoner.spf import TypeHierarchy, load_examples, load_lexicon
from reasoner.spf.errors_kinds import error_kind

QUICK = 40   # --quick: the first 40 pairs of fold 0 to train, of fold 1 to test
PUBLISHED = [("Zettlemoyer & Collins 2005", 79.3, 96.25), ("Zettlemoyer & Collins 2007", 86.1, 91.6),
             ("Kwiatkowski et al. 2010 (UBL)", 87.9, None),
             ("Kwiatkowski et al. 2011 (FUBL)", 88.6, None)]
#: The inverse-λ learner's test figures (P, R, F1 in %) after 600 pairs × 3 epochs when the
#: GeoQuery work closed: the goal of issue 26 is the same figures in ≤ GOAL_S seconds.
CLOSING = (80.6, 80.0, 80.3)
GOAL_S = 120.0


def load(data: Path, quick: bool):
    h = TypeHierarchy.load(data / "geo.types")
    skipped = []
    seed = []
    for name, origin in (("seed.lex", "seed"), ("np-list.lex", "np")):
        r = load_lexicon(data / name, h)
        skipped += r.problems
        seed += [replace(e, provenance=origin) for e in r.items]
    folds = [0] if quick else range(10)
    train_ex = []
    for k in folds:
        r = load_examples(data / f"fold{k}.ccg", h)
        skipped += r.problems
        train_ex += r.items
    r = load_examples(data / ("fold1.ccg" if quick else "test.ccg"), h)
    skipped += r.problems
    test_ex = list(r.items)
    if quick:
        train_ex, test_ex = train_ex[:QUICK], test_ex[:QUICK]
    return h, seed, train_ex, test_ex, skipped


def learn_config(settings: Settings, h) -> LearnConfig:
    """The one learner's settings for a benchmark learner (``Mind.learn(**fields)`` takes the
    same)."""
    return LearnConfig(update="perceptron", epochs=settings.epochs, online=settings,
                       hierarchy=h, generalize=None)


def seed_lexicon(seed) -> Lexicon:
    """The seed and NP entries as the beam chart's lexicon."""
    return Lexicon(rules=RULES).with_entries(*seed)


def run(name, settings, h, seed, train_ex, test_ex, verbose, budget=None, profile=None):
    """Train with the one learner (``reasoner.ccg.learner.train``, perceptron update) and test:
    ``(model, test result, training seconds, training CPU seconds)``; ``profile``: a file to
    save a cProfile of the training to."""
    prof = cProfile.Profile() if profile else None
    t0, c0 = time.perf_counter(), time.process_time()
    if prof is not None:
        prof.enable()
    result = train(train_ex, seed_lexicon(seed), learn_config(settings, h), budget_s=budget,
                   progress=(lambda st: print(f"  [{name}] {st}", file=sys.stderr, flush=True))
                   if verbose else None)
    if prof is not None:
        prof.disable()
        prof.dump_stats(profile)
    train_s, train_cpu = time.perf_counter() - t0, time.process_time() - c0
    model = result.model
    res = evaluate(model, test_ex)
    return model, res, train_s, train_cpu


def table_row(n_pairs: int, epochs: int, res, train_s: float, train_cpu: float,
              peak_mib: float) -> str:
    """Issue 26's row for the main learner's training (goal judged on 600 pairs × 3 epochs)."""
    figs = (round(100 * res.precision, 1), round(100 * res.recall, 1), round(100 * res.f1, 1))
    work = f"GeoQuery training {n_pairs} pairs x {epochs} epoch{'s' * (epochs != 1)}"
    if (n_pairs, epochs) == (600, 3):
        same = figs == CLOSING
        verdict = "met" if same and train_s <= GOAL_S else "not met"
        goal = (f"<= {GOAL_S:.0f} s, same figures: {verdict} (P/R/F1 {figs[0]}/{figs[1]}/{figs[2]}"
                f"{'' if same else f', closing {CLOSING[0]}/{CLOSING[1]}/{CLOSING[2]}'})")
    else:
        goal = f"<= {GOAL_S:.0f} s, same figures (judged on 600 pairs x 3 epochs)"
    return (f"TABLE26\t{work}\t-\t{train_s:.1f} s (CPU {train_cpu:.1f} s)\t-\t{peak_mib:.0f}\t"
            f"{goal}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(ROOT.parent / "shared" / "geoquery"))
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", choices=["inverse", "template", "factored"], default=None,
                    help="run one learner (factored: the factored-lexicon learner, not run "
                         "by default)")
    ap.add_argument("--epochs", type=int, default=None)
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--budget", type=float, default=None,
                    help="stop training after this many seconds (the report says where)")
    ap.add_argument("--limit", type=int, default=0, help="use only the first N train/test pairs")
    ap.add_argument("--save", default=None, help="write the full report (text) to this file too")
    ap.add_argument("--profile", default=None, metavar="FILE",
                    help="save a cProfile (pstats) of the main learner's training to FILE")
    args = ap.parse_args(argv)
    data = Path(args.data)
    if not (data / "geo.types").exists():
        print(f"GeoQuery data not found at {data} (give --data DIR)", file=sys.stderr)
        return 2
    h, seed, train_ex, test_ex, skipped = load(data, args.quick)
    epochs = args.epochs or (1 if args.quick else 3)
    if args.limit:
        train_ex, test_ex = train_ex[:args.limit], test_ex[:args.limit]
    learners = [("inverse", Settings(genlex="inverse+template", epochs=epochs)),
                ("template", Settings(genlex="template", epochs=epochs))]
    if args.only == "factored":
        learners = [("factored", Settings(genlex="factored", epochs=epochs, cooc_weight=4.0))]
    elif args.only:
        learners = [lr for lr in learners if lr[0] == args.only]
    if args.json:
        learners = learners[:1]
    out, peaks = {}, {}
    for k, (name, st) in enumerate(learners):
        out[name] = run(name, st, h, seed, train_ex, test_ex, args.verbose, args.budget,
                        args.profile if k == 0 else None)
        peaks[name] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if args.json:
        _, res, train_s, _ = out[learners[0][0]]
        print(json.dumps({"precision": round(res.precision, 4), "recall": round(res.recall, 4),
                          "f1": round(res.f1, 4), "train_s": round(train_s, 1),
                          "test_s": round(res.seconds, 1)}))
        return 0
    report = _report(out, peaks, train_ex, test_ex, seed, skipped)
    if learners[0][0] == "inverse":
        _, res, train_s, train_cpu = out["inverse"]
        report.append(table_row(len(train_ex), epochs, res, train_s, train_cpu, peaks["inverse"]))
    text = "\n".join(report) + "\n"
    print(text, end="")
    if args.save:
        from reasoner.fileio import atomic_write
        atomic_write(args.save, text)
    return 0


def _report(out, peaks, train_ex, test_ex, seed, skipped) -> list[str]:
    """The text report: figures per learner, the published ones, training logs, error kinds."""
    say = []
    say.append(f"GeoQuery: {len(train_ex)} training, {len(test_ex)} test sentences; "
               f"{len(seed)} seed+NP entries; {len(skipped)} malformed records skipped")
    for p in skipped:
        say.append(f"  skipped {p}")
    say.append(f"{'learner':<38}{'P':>7}{'R':>7}{'F1':>7}{'train s':>9}{'test s':>8}{'lexicon':>9}")
    for name, (model, res, train_s, _) in out.items():
        label = {"inverse": "ours: inverse-λ (+template) GENLEX",
                 "template": "ours: ZC05 template GENLEX",
                 "factored": "ours: factored lexicon (experimental)"}[name]
        say.append(f"{label:<38}{100 * res.precision:7.1f}{100 * res.recall:7.1f}"
                   f"{100 * res.f1:7.1f}{train_s:9.1f}{res.seconds:8.1f}"
                   f"{len(model.lexicon.entries):9d}")
    for label, r, p in PUBLISHED:
        ps = f"{p:7.1f}" if p else f"{'-':>7}"
        say.append(f"{label:<38}{ps}{r:7.1f}")
    for name, (model, res, _, _) in out.items():
        log = [{k: v for k, v in s.items() if k != "unreachable_at"} for s in model.log]
        say.append(f"training log ({name}; unreachable: pairs no GENLEX candidate set could parse"
                   f" to the target): {log}")
    say.append(f"peak RSS {max(peaks.values()):.0f} MiB")
    for name, (model, res, _, _) in out.items():
        kinds = Counter(error_kind(ex, it, model.lexicon) for ex, it in res.errors)
        say.append(f"most frequent error kinds ({name}, {len(res.errors)} errors):")
        for kind, k in kinds.most_common(10):
            say.append(f"  {k:4d}  {kind}")
    return say


if __name__ == "__main__":
    sys.exit(main())
