"""Benchmark of reasoner.ccg against nltk.ccg's chart parser: the same lexicon (NLTK
notation, with semantics, loaded by both), the same sentences of 3 to 30 tokens, the same rule
set (NLTK's DefaultRuleSet: application, composition, substitution, type raising).

    .venv/bin/python benchmarks/bench_ccg.py [--repeat 3] [--max-length 30] [--rules nltk]

What is timed, per sentence (best of ``--repeat``, both in this process, interleaved):
- ours: ``parse(lexicon, tokens, k=10)``: the packed chart with every meaning β-normalised and
  type checked, inside and Viterbi scores, P(L | M) of the 10 best meanings and their best
  derivations. Grammar-level category caches stay warm (as when parsing a corpus); meanings are
  never cached across calls.
- NLTK chart: ``CCGChartParser.parse(tokens)``, which fills its chart eagerly: categories only,
  no semantics, no probabilities (the ratio column is NLTK chart / ours).
- NLTK + meaning: the chart plus the first derivation tree with its semantics (NLTK builds all
  trees of the first root edge to give it, which grows exponentially); measured while it stays
  under ``--tree-cap`` seconds and up to ``--tree-max-length`` tokens, then skipped.
- ours, syntax only: the same lexicon without its semantics (categories and probabilities only,
  like NLTK's chart), for a like-for-like view of the chart itself.
Peak memory: a separate, untimed run of each (tracemalloc; NLTK's chart only).
"""
from __future__ import annotations

import argparse
import re
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nltk.ccg import chart as nltk_chart  # noqa: E402
from nltk.ccg import lexicon as nltk_lexicon  # noqa: E402

from reasoner.ccg import Lexicon, parse  # noqa: E402

# The MANIAC actions with their Table 6.1 meanings; a chain of triplets joined by 'before'
# ("a before b before c" = before(a, before(b, c))), and 'sharp'-style modifiers of objects.
ACTIONS = {
    "cut": r"\y x.(cut(x,y) -> divided(y))",
    "chop": r"\y x.(chop(x,y) -> divided(y))",
    "stir": r"\y x.stir(x,y)",
    "push": r"\y x.(push(x,y) -> moved(y))",
    "hide": r"\y x.(hide(x,y) -> (contained(x,y) & moved(x)))",
    "uncover": r"\y x.(uncover(x,y) -> (appear(y) & moved(x)))",
}
OBJECTS = ["knife", "cucumber", "spoon", "bowl", "hand", "box", "bucket", "ball", "cup", "apple"]
MODIFIERS = ["big", "red", "wet"]


def lexicon_text() -> str:
    lines = [":- Seq, AP, NP"]
    for verb, sem in ACTIONS.items():
        lines.append(f"{verb} => (AP\\NP)/NP {{{sem}}}")
        lines.append(f"{verb} => (Seq\\NP)/NP {{{sem}}}")   # the last action of a chain
    for obj in OBJECTS:
        lines.append(f"{obj} => NP {{{obj}}}")
    for mod in MODIFIERS:
        lines.append(f"{mod} => NP/NP {{\\x.{mod}(x)}}")
    lines.append("before => (Seq\\AP)/Seq {\\g f.before(f,g)}")
    return "\n".join(lines) + "\n"


def sentence(length: int) -> list[str]:
    """A chain of ``(length + 1) // 4`` triplets joined by 'before', with modifiers added in
    front of objects to reach exactly ``length`` tokens (deterministic)."""
    triplets = max(1, (length + 1) // 4)
    extra = length - (4 * triplets - 1)
    verbs, out = list(ACTIONS), []
    slots = 2 * triplets
    per_slot = [extra // slots + (1 if i < extra % slots else 0) for i in range(slots)]
    for t in range(triplets):
        if t:
            out.append("before")
        subj, obj = OBJECTS[(2 * t) % len(OBJECTS)], OBJECTS[(2 * t + 1) % len(OBJECTS)]
        out += MODIFIERS[:per_slot[2 * t]] + [subj, verbs[t % len(verbs)]]
        out += MODIFIERS[:per_slot[2 * t + 1]] + [obj]
    assert len(out) == length, (length, len(out))
    return out


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def peak_kib(fn) -> float:
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1024


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--min-length", type=int, default=3)
    ap.add_argument("--max-length", type=int, default=30)
    ap.add_argument("--step", type=int, default=3)
    ap.add_argument("--tree-cap", type=float, default=2.0,
                    help="stop timing NLTK's first tree once it takes longer than this (s)")
    ap.add_argument("--tree-max-length", type=int, default=15,
                    help="never time NLTK's first tree beyond this many tokens (it is exponential)")
    args = ap.parse_args(argv)

    text = lexicon_text()
    ours = Lexicon.from_text(text, notation="nltk")
    ours_syntax = Lexicon.from_text(re.sub(r"\s*\{[^}]*\}", "", text), notation="nltk")
    theirs = nltk_lexicon.fromstring(text, True)
    parser = nltk_chart.CCGChartParser(theirs, nltk_chart.DefaultRuleSet, max_time=None)

    print("reasoner.ccg vs nltk.ccg.chart.CCGChartParser — DefaultRuleSet, same lexicon "
          f"({len(ours.entries)} entries), best of {args.repeat}")
    print(f"{'tokens':>6} {'ours s':>9} {'nltk s':>9} {'ratio':>7} {'nltk+sem s':>11} {'ratio':>8} "
          f"{'syn s':>8} {'ratio':>7} {'ours KiB':>9} {'nltk KiB':>9}  best meaning (P)")
    lengths = list(range(args.min_length, args.max_length + 1, args.step))
    if lengths[-1] != args.max_length:
        lengths.append(args.max_length)
    worst, tree_ok = None, True
    for n in lengths:
        toks = sentence(n)
        result = {}

        def run_ours():
            result["p"] = parse(ours, toks, k=10)

        def run_nltk_chart():
            parser.parse(toks)

        def run_nltk_first():
            first = next(iter(parser.parse(toks)), None)
            result["n"] = first.label()[0].semantics() if first is not None else None

        def run_ours_syntax():
            parse(ours_syntax, toks, k=10)

        run_ours()  # the grammar-level caches (categories) are warm from here on
        run_ours_syntax()
        t_ours = best_of(run_ours, args.repeat)
        t_syn = best_of(run_ours_syntax, args.repeat)
        t_nltk = best_of(run_nltk_chart, args.repeat)
        t_first = None
        if tree_ok and n <= args.tree_max_length:
            t_first = best_of(run_nltk_first, 1)
            tree_ok = t_first < args.tree_cap
        m_ours = peak_kib(run_ours)
        m_nltk = peak_kib(run_nltk_chart)
        best = result["p"][0]
        ratio = t_nltk / t_ours
        worst = ratio if worst is None else min(worst, ratio)
        first = (f"{t_first:>11.4f} {t_first / t_ours:>7.1f}x" if t_first is not None
                 else f"{'skipped':>11} {'':>8}")
        sem = str(best.semantics)
        shown = sem if len(sem) <= 50 else sem[:47] + "..."
        print(f"{n:>6} {t_ours:>9.4f} {t_nltk:>9.4f} {ratio:>6.2f}x {first} {t_syn:>8.4f} "
              f"{t_nltk / t_syn:>6.2f}x {m_ours:>9.0f} {m_nltk:>9.0f}  {shown} "
              f"({best.probability:.3g})", flush=True)
        if t_first is not None and result.get("n") is not None:
            from reasoner import logic
            from reasoner.ccg import semantics as S
            mine = {S.key(p.semantics) for p in result["p"]}
            if S.key(S.normalize(logic.parse(str(result["n"])))) not in mine:
                print(f"       NLTK's first meaning is not among ours: {result['n']}")
    print(f"slowest ratio, NLTK chart (no semantics) / ours: {worst:.2f}x  (target >= 10x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
