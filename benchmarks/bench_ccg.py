"""Benchmark of reasoner.ccg against nltk.ccg's chart parser: the same lexicon (NLTK
notation, with semantics, loaded by both), the same sentences of 3 to 30 tokens, the same rule
set (NLTK's DefaultRuleSet: application, composition, substitution, type raising).

    .venv/bin/python benchmarks/bench_ccg.py [--repeat 20] [--max-length 30] [--quick]
                                             [--profile DIR]

What is timed, per sentence (process CPU time, best of ``--repeat``, both in this process,
interleaved; CPU time because the machine is shared: wall-clock under load mostly measures the
scheduler):
- ours: ``parse(lexicon, tokens, k=10)``: the packed chart in normal form with every meaning
  of an item that reaches a root β-normalised and well typed, inside and Viterbi scores,
  P(L | M) of the 10 best meanings and their best derivations. The headline ("ours ms") is
  *cold*: ``reasoner.ccg.chart.clear_caches()`` empties every memo a parse fills and later
  parses use (category codes and combinations, type raising, each entry's facts, the
  category-level memos of ``combinators``/``category``) before each timed parse, outside the
  timed region, so a repeated sentence gets nothing from its earlier parses. What survives is
  one fact of the lexicon alone, computed on its first parse: whether one typing fits all its
  entries (then no combination can be ill-typed and none is type checked, see
  ``reasoner.ccg.typecheck.consistent``). "warm ms" is the same parse with those memos kept
  from the previous parses of the sentence, as when parsing a corpus (labelled so; not the
  headline). No meaning a parse builds is kept for the next in either.
- NLTK chart: ``CCGChartParser.parse(tokens)``, which fills its chart eagerly: categories only,
  no semantics, no probabilities. The ratio column is NLTK chart / ours: ours *with* meanings
  against NLTK *without* them (issue 26's row).
- NLTK + meaning: the chart plus the first derivation tree with its semantics (NLTK builds all
  trees of the first root edge to give it, which grows exponentially); measured once while it
  stays under ``--tree-cap`` seconds and up to ``--tree-max-length`` tokens, then skipped.
- ours, syntax only: the same lexicon without its semantics (categories and probabilities only,
  like NLTK's chart; such a chart keeps every derivation), for a like-for-like view of the chart
  (cold, as the headline).
Peak memory: a separate, untimed run of each (tracemalloc).

The last line is issue 26's table row (``TABLE26``, tab-separated: work, the peer and its time,
ours, the ratio, our peak MiB, the goal), at the length with the worst ratio.
``--profile DIR`` writes ``DIR/ccg_parse_<n>.prof`` (cProfile of ``--profile-runs`` cold parses
of the longest sentence and of the shortest; read with ``python -m pstats``) and a text summary
``DIR/ccg_parse.txt``.
"""
from __future__ import annotations

import argparse
import re
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nltk.ccg import chart as nltk_chart
from nltk.ccg import lexicon as nltk_lexicon

from reasoner.ccg import Lexicon, parse
from reasoner.ccg.chart import clear_caches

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
GOAL = 10.0
WORK = "CCG chart with meanings, lengths {lo}-{hi}"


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


def best_of(fn, repeat: int, before=None) -> float:
    """The least process CPU time of ``repeat`` calls (seconds); ``before()`` runs before each
    call, untimed."""
    times = []
    for _ in range(repeat):
        if before is not None:
            before()
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def peak_kib(fn) -> float:
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1024


def profile(ours, lengths, runs: int, out_dir: str) -> None:
    """cProfile of ``runs`` cold parses (as the headline) of the shortest and the longest sentence, saved in
    ``out_dir`` (``ccg_parse_<n>.prof``) with a text summary (``ccg_parse.txt``)."""
    import cProfile
    import io
    import pstats
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    report = io.StringIO()
    for n in sorted({lengths[0], lengths[-1]}):
        toks = sentence(n)
        path = folder / f"ccg_parse_{n}.prof"
        cProfile.runctx("for _ in range(runs):\n    clear_caches()\n    parse(ours, toks, k=10)",
                        globals(), {"ours": ours, "toks": toks, "runs": runs}, str(path))
        report.write(f"== {runs} parses of {n} tokens ({path.name}), by own time\n")
        pstats.Stats(str(path), stream=report).sort_stats("tottime").print_stats(25)
        report.write("== the same, by cumulative time\n")
        pstats.Stats(str(path), stream=report).sort_stats("cumulative").print_stats(25)
    report.write(phases(ours, lengths))
    (folder / "ccg_parse.txt").write_text(report.getvalue(), encoding="utf-8")
    print(f"profiles written to {folder}/ (ccg_parse_<n>.prof, ccg_parse.txt)")


def phases(ours, lengths, repeat: int = 200) -> str:
    """Where a cold parse's time goes, per pass (process CPU time, best of ``repeat``, memos
    cleared before each): the category pass with its set-up (lexical look-up, the category
    tables filled cold), the meaning pass, scoring (inside, Viterbi, the 10 best meanings with
    their derivations), and the whole ``parse``; at the shortest and the longest length."""
    return "".join(_phases_of(ours, n, repeat) for n in sorted({lengths[0], lengths[-1]}))


def _phases_of(ours, n: int, repeat: int) -> str:
    from reasoner.ccg import chart as C
    from reasoner.ccg import pccg
    toks, rules = tuple(sentence(n)), ours.rules

    def categories():
        return C._Categories(ours, toks, rules, C.MAX_ITEMS, None).run()

    syn = categories()
    typed = C._typed_once(ours, C._Categories(ours, toks, rules, C.MAX_ITEMS, None).entries)

    def meanings():
        return C._Meanings(syn, ours, rules, C.MAX_ITEMS, C.MAX_NODES, not typed).run(True)

    chart = meanings()
    times = {"categories (cold tables)": best_of(categories, repeat, clear_caches),
             "meanings": best_of(meanings, repeat, clear_caches),
             "scoring (pccg.parses)": best_of(lambda: pccg.parses(chart, 10), repeat),
             "whole parse (cold)": best_of(lambda: parse(ours, toks, k=10), repeat, clear_caches)}
    head = (f"== phases of a cold parse of {n} tokens: {len(syn.items)} category items, "
            f"{len(chart.items)} meaning items (type checked: {not typed})")
    lines = [head]
    lines += [f"  {k:28s} {v * 1e6:9.1f} us" for k, v in times.items()]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--min-length", type=int, default=3)
    ap.add_argument("--max-length", type=int, default=30)
    ap.add_argument("--step", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="lengths 3 to 15, best of 5")
    ap.add_argument("--tree-cap", type=float, default=1.0,
                    help="stop timing NLTK's first tree once it takes longer than this (s)")
    ap.add_argument("--tree-max-length", type=int, default=12,
                    help="never time NLTK's first tree beyond this many tokens (it is exponential)")
    ap.add_argument("--profile", metavar="DIR", help="save cProfile output of our parses here")
    ap.add_argument("--profile-runs", type=int, default=50)
    args = ap.parse_args(argv)
    if args.quick:
        args.max_length, args.repeat = min(args.max_length, 15), min(args.repeat, 5)

    text = lexicon_text()
    ours = Lexicon.from_text(text, notation="nltk")
    ours_syntax = Lexicon.from_text(re.sub(r"\s*\{[^}]*\}", "", text), notation="nltk")
    theirs = nltk_lexicon.fromstring(text, True)
    parser = nltk_chart.CCGChartParser(theirs, nltk_chart.DefaultRuleSet, max_time=None)

    print("reasoner.ccg vs nltk.ccg.chart.CCGChartParser — DefaultRuleSet, same lexicon "
          f"({len(ours.entries)} entries); process CPU time, best of {args.repeat}")
    print("ours ms: cold (every memo a parse fills emptied before each timed parse); "
          "warm ms: those memos kept (labelled, not the headline)")
    print(f"{'tokens':>6} {'nltk ms':>9} {'ours ms':>9} {'ratio':>7} {'warm ms':>9} {'ratio':>7} "
          f"{'nltk+sem ms':>12} {'ratio':>8} "
          f"{'syn ms':>8} {'ratio':>7} {'ours KiB':>9} {'nltk KiB':>9}  best meaning (P, derivations)")
    lengths = list(range(args.min_length, args.max_length + 1, args.step))
    if lengths[-1] != args.max_length:
        lengths.append(args.max_length)
    worst, tree_ok, peak_ours = None, True, 0.0
    for n in lengths:
        toks = sentence(n)
        result = {}

        def run_ours(toks=toks, result=result):
            result["p"] = parse(ours, toks, k=10)

        def run_nltk_chart(toks=toks):
            parser.parse(toks)

        def run_nltk_first(toks=toks, result=result):
            first = next(iter(parser.parse(toks)), None)
            result["n"] = first.label()[0].semantics() if first is not None else None

        def run_ours_syntax(toks=toks):
            parse(ours_syntax, toks, k=10)

        run_ours()  # the grammar-level caches (categories) are warm from here on
        run_ours_syntax()
        t_nltk = best_of(run_nltk_chart, args.repeat)
        t_ours = best_of(run_ours, args.repeat, clear_caches)
        t_warm = best_of(run_ours, args.repeat)
        t_syn = best_of(run_ours_syntax, args.repeat, clear_caches)
        t_first = None
        if tree_ok and n <= args.tree_max_length:
            t_first = best_of(run_nltk_first, 1)
            tree_ok = t_first < args.tree_cap
        clear_caches()
        m_ours = peak_kib(run_ours)
        m_nltk = peak_kib(run_nltk_chart)
        peak_ours = max(peak_ours, m_ours)
        best = result["p"][0]
        ratio = t_nltk / t_ours
        if worst is None or ratio < worst[0]:
            worst = (ratio, n, t_nltk, t_ours)
        first = (f"{t_first * 1e3:>12.2f} {t_first / t_ours:>7.1f}x" if t_first is not None
                 else f"{'skipped':>12} {'':>8}")
        sem = str(best.semantics)
        shown = sem if len(sem) <= 44 else sem[:41] + "..."
        print(f"{n:>6} {t_nltk * 1e3:>9.3f} {t_ours * 1e3:>9.3f} {ratio:>6.2f}x "
              f"{t_warm * 1e3:>9.3f} {t_nltk / t_warm:>6.2f}x {first} "
              f"{t_syn * 1e3:>8.3f} {t_nltk / t_syn:>6.2f}x {m_ours:>9.0f} {m_nltk:>9.0f}  {shown} "
              f"({best.probability:.3g}, {best.derivation_count})", flush=True)
        if t_first is not None and result.get("n") is not None:
            from reasoner import logic
            from reasoner.ccg import semantics as S
            mine = {S.key(p.semantics) for p in result["p"]}
            if S.key(S.normalize(logic.parse(str(result["n"])))) not in mine:
                print(f"       NLTK's first meaning is not among ours: {result['n']}")
    ratio, n, t_nltk, t_ours = worst
    met = "met" if ratio >= GOAL else "not met"
    print(f"slowest ratio, NLTK chart (no semantics) / ours (with meanings, cold): {ratio:.2f}x at {n} "
          f"tokens (goal >= {GOAL:g}x at every length: {met})")
    if args.profile:
        profile(ours, lengths, args.profile_runs, args.profile)
    work = WORK.format(lo=lengths[0], hi=lengths[-1])
    print(f"TABLE26\t{work}\tNLTK CCGChartParser (no meanings) {t_nltk * 1e3:.3f} ms at {n} tokens\t"
          f"{t_ours * 1e3:.3f} ms (cold)\t{ratio:.2f}x (worst length, {n} tokens)\t{peak_ours / 1024:.2f}\t"
          f">= {GOAL:g}x at every length: {met}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
