"""Benchmark of reasoner.logic against nltk.sem.logic: parsing and β-normalisation on the same
generated families, measured in one run.

    .venv/bin/python benchmarks/bench_logic.py [--repeat 3] [--quick] [--profile DIR]

First the rows of issue 26, parsing *and* normalising from text on both sides (ours ``parse`` +
``normalize``, NLTK ``Expression.fromstring`` + ``simplify()``), the goal ≥ 10x:
- chain:  a chain of 60 applications ``(\\x.ff(x))((\\x.ff(x))(…(obj)))``;
- wide:   8 terms ``(\\x.(p0(x) & … & p149(x)))(obj)`` of 150 conjuncts each (distinct names);
- church: Church numerals, 6 × 6 (``mult`` applied to the numerals six and six).
``--profile DIR`` saves a cProfile of our side of each row there (``logic_<row>.prof``, and
``logic_<row>.txt``: the functions by own time); ``benchmarks/profiles/`` keeps the Church row's.

Where the Church row's time goes (issue 26: >= 10x by instructions, 9.4-9.6x by CPU time on this
loaded machine). The timings on the shared 2-core machine swing by 2x with the load, so the work is
counted in machine instructions beside them (``valgrind --tool=cachegrind``, one process, 1,000
calls less 0 calls, PYTHONHASHSEED=0; CPython 3.11.7). One ``normalize(parse(text))`` of the
71-character text costs 523k instructions (952k two rounds ago, 608k before this one); NLTK's
``fromstring`` + ``simplify()`` 5.69M: 10.9x. By CPU time the ratio is lower (9.4x at load 13):
ours retires fewer instructions per cycle than NLTK's (parse alone 31 us + normalise alone 38 us,
but 84 us the two in turn, for 2% more instructions), so 10x by time needs about 475k. The 523k:

- parse, 200k: the tokenising regex 35k (11 tokens, ``(``, ``\\M N F.``, ``M(N(F)))``, …; the
  coverage check is the split's own output, the text between matches empty); the 17 nodes of the
  term 49k (2.9k a node, made and freed: the object, its four fields, the hash of its children's
  hashes, its class; the same for every node of the library); the reader's loop over the tokens,
  its operator stack and the binders ~116k. The numeral's body ``F(F(F(F(F(F(x))))))`` is made
  once: a chain closed within its token is shared within the parse, as flat predications are.
- normalise, 309k: the 38 nodes of the normal form ``\\F x.F(…(F(x))…)`` (36 applications) 110k;
  the free names of the input 31k (one walk, needed so that no read-back binder captures a free
  variable: the renaming rule of ``normal.py``); the machine itself ~168k (15 β-steps, 8
  weak-head reductions, 8 closures, 10 copies of an environment, the pending applications of the
  neutral chains ``F(F(…))``).
- the calls and freeing the input and the normal form, ~14k.

This round: the fast normaliser's weak-head loop is inlined and stops where a β-step leaves an
application and no arguments, so a numeral's body under a read-back ``F`` is normalised in place as
a neutral chain (before, the unwinding made a closure for ``F(…(x))`` and forced it at once: -38k);
the reader's coverage check by ``re.split`` (was ten ``str.count`` calls, -13k) and no closures made
per parse (-6k); closed chains shared within a parse (-22k); a chain's repeated head walked without
look-ups (-4k), a predication read before found first (-3k). Measured and not kept: ``env.copy()``
for ``dict(env)``, ``list(map(...))`` for the λ head's leaves (+9k), the free names asked name by
name (two walks cost what one does), hashes by integer arithmetic (no cheaper than a tuple's hash in
CPython). What is left is Python bytecode doing the algorithm's steps and the nodes themselves (160k
of the 523k); the two levers left are outside this file's reach: a node's hash computed when first
asked rather than at construction (-~50k here, but every consumer that hashes its terms, the CCG
chart's interning of meanings, would pay a walk per node instead, 2-4x the eager cost), or the
nodes/the machine in C. Nothing is cached from one call to the next except what the library always
keeps: the compiled regex and the reader's table of leaves (one immutable ``Var``/``Const`` per
name).

Families (size n):
- deep:  n nested redexes ``(\\x.ff(x))((\\x.ff(x))(…(a)))``, normal form ``ff(ff(…(a)))``;
- wide:  ``(\\x.(p0(x) & p1(x) & … & pn(x)))(a)``, a redex around an n-way conjunction;
- args:  ``(\\x1 … xn.gg(x1,…,xn))(c1,…,cn)``, an n-argument λ applied to n arguments.
Parsing times both parsers on the same text. NLTK's parser refuses nesting deeper than its
MAX_PARSE_DEPTH (200 in this NLTK), so for the normalisation rows both terms are built directly
from constructors, the same structure on both sides; normalisation is ours ``normalize`` vs
NLTK's ``simplify()``. Time is process CPU time per call, best of ``--repeat`` samples (a
sample: as many calls as fill 2 ms, so the clock's own cost is divided out); peak memory (ours,
then NLTK's) is measured in a separate untimed run with tracemalloc. A failing NLTK run (e.g.
RecursionError at Python's default limit) is shown as such.
"""
from __future__ import annotations

import argparse
import gc
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nltk.sem import logic as nl  # noqa: E402

from reasoner.logic import App, And, Const, Lam, Var, alpha_equivalent, normalize, parse  # noqa: E402


def text_of(family: str, n: int) -> str:
    if family == "deep":
        return r"(\x.ff(x))(" * n + "obj" + ")" * n
    if family == "wide":
        return r"(\x.(" + " & ".join(f"pr{i}(x)" for i in range(n)) + "))(obj)"
    xs = [f"x{i}" for i in range(n)]
    return "(\\" + " ".join(xs) + ".gg(" + ",".join(xs) + "))(" + ",".join(f"cc{i}" for i in range(n)) + ")"


def ours_term(family: str, n: int):
    x, a = Var("x"), Const("obj")
    if family == "deep":
        t = a
        f = Lam(x, App(Const("ff"), x))
        for _ in range(n):
            t = App(f, t)
        return t
    if family == "wide":
        body = App(Const("pr0"), x)
        for i in range(1, n):
            body = And(body, App(Const(f"pr{i}"), x))
        return App(Lam(x, body), a)
    xs = [Var(f"x{i}") for i in range(n)]
    body = Const("gg")
    for v in xs:
        body = App(body, v)
    for v in reversed(xs):
        body = Lam(v, body)
    for i in range(n):
        body = App(body, Const(f"cc{i}"))
    return body


def nltk_term(family: str, n: int):
    V = nl.Variable
    x = V("x")
    xe = nl.VariableExpression(x)
    a = nl.ConstantExpression(V("obj"))
    if family == "deep":
        t = a
        f = nl.LambdaExpression(x, nl.ApplicationExpression(nl.ConstantExpression(V("ff")), xe))
        for _ in range(n):
            t = nl.ApplicationExpression(f, t)
        return t
    if family == "wide":
        body = nl.ApplicationExpression(nl.ConstantExpression(V("pr0")), xe)
        for i in range(1, n):
            body = nl.AndExpression(body, nl.ApplicationExpression(nl.ConstantExpression(V(f"pr{i}")), xe))
        return nl.ApplicationExpression(nl.LambdaExpression(x, body), a)
    xs = [V(f"x{i}") for i in range(n)]
    body = nl.ConstantExpression(V("gg"))
    for v in xs:
        body = nl.ApplicationExpression(body, nl.VariableExpression(v))
    for v in reversed(xs):
        body = nl.LambdaExpression(v, body)
    for i in range(n):
        body = nl.ApplicationExpression(body, nl.ConstantExpression(V(f"cc{i}")))
    return body


#: a sample runs the work this long at least (as many calls as fill it; one call when a call is
#: longer): reading the process clock is a system call (~1-5 µs here, against a Church row of
#: ~0.1 ms), so a sample of one short call would be mostly clock; a batch of calls divides it out.
SAMPLE_S = 0.002


def timed(fn, repeat: int):
    """(the best of ``repeat`` samples of process CPU time per call of ``fn``, None), or (None, the
    error's name) when a call fails. Every call does the whole work afresh (nothing of one call is
    kept for the next); a sample is a batch of calls filling ``SAMPLE_S``."""
    try:
        t0 = time.process_time()
        fn()
        once = time.process_time() - t0
    except (RecursionError, nl.LogicalExpressionException) as exc:
        return None, type(exc).__name__
    calls = max(1, int(SAMPLE_S / once)) if once > 0 else 1000
    best = once if calls == 1 else None   # a long call: its first run is a sample
    for _ in range(repeat - (calls == 1)):
        t0 = time.process_time()
        for _ in range(calls):
            fn()
        dt = (time.process_time() - t0) / calls
        best = dt if best is None else min(best, dt)
    return best, None


def peak_mib(fn) -> float | None:
    tracemalloc.start()
    try:
        fn()
    except (RecursionError, nl.LogicalExpressionException):
        return None
    finally:
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    return peak / 2 ** 20


def check(family: str, n: int) -> None:
    """Both sides must compute the same normal form (checked on the small sizes)."""
    ours = normalize(ours_term(family, n))
    theirs = parse(str(nltk_term(family, n).simplify()))
    if not alpha_equivalent(ours, theirs):
        raise SystemExit(f"normal forms differ for {family} {n}: {ours} vs {theirs}")


def _church(n: int) -> str:
    return "(\\F x." + "F(" * n + "x" + ")" * n + ")"


# the rows of issue 26's table these are (its TABLE26 lines name them so)
TABLE26_WORK = {
    "chain of 60 applications": "λ parse + β-normalise, chain of 60 applications",
    "8 x 150-conjunct wide terms": "λ parse + normalise, 8 × 150-conjunct wide terms",
    "Church numerals 6 x 6": "λ parse + normalise, Church numerals 6 × 6",
}

ISSUE_ROWS = {
    "chain of 60 applications": [r"(\x.ff(x))(" * 60 + "obj" + ")" * 60],
    "8 x 150-conjunct wide terms": [r"(\x.(" + " & ".join(f"pr{i}_{k}(x)" for i in range(150)) + f"))(obj{k})"
                                    for k in range(8)],
    "Church numerals 6 x 6": [r"(\M N F.M(N(F)))(" + _church(6) + "," + _church(6) + ")"],
}


def issue_rows(repeat: int, profile_dir: str | None) -> None:
    """Parse + normalise from text, ours and NLTK's, alternating in one run (CPU time, best of)."""
    # best of at least 20 samples; a sample is a batch of calls (>= 2 ms), so the cyclic collector's
    # runs (every 700 allocations) fall in every sample, in proportion to each side's allocations
    runs = max(repeat, 20)
    print(f"parse + normalise from text (process CPU ms per call, best of {runs} samples of >= "
          f"{SAMPLE_S * 1e3:.0f} ms, garbage collector on; goal >= 10x)")
    head = (f"{'work':<30} {'ours ms':>9} {'(parse':>8} {'normal)':>8} {'nltk ms':>9} {'ratio':>7} "
            f"{'peak KiB ours/nltk':>19}  goal")
    print(head)
    print("-" * len(head))
    table = []
    for name, texts in ISSUE_ROWS.items():
        gc.collect()  # each row starts with no garbage of the previous (either side's)
        for t in texts:   # the same normal form on both sides
            theirs = nl.Expression.fromstring(t).simplify()
            if not alpha_equivalent(normalize(parse(t)), parse(str(theirs))):
                raise SystemExit(f"normal forms differ for {name}")
        ours_t, _ = timed(lambda: [normalize(parse(t)) for t in texts], runs)
        parse_t, _ = timed(lambda: [parse(t) for t in texts], runs)
        terms = [parse(t) for t in texts]
        norm_t, _ = timed(lambda: [normalize(t) for t in terms], runs)
        theirs_t, _ = timed(lambda: [nl.Expression.fromstring(t).simplify() for t in texts], runs)
        ratio = theirs_t / ours_t
        ours_m = peak_mib(lambda: [normalize(parse(t)) for t in texts]) * 1024
        theirs_m = peak_mib(lambda: [nl.Expression.fromstring(t).simplify() for t in texts]) * 1024
        print(f"{name:<30} {ours_t * 1e3:>9.3f} {parse_t * 1e3:>8.3f} {norm_t * 1e3:>8.3f} "
              f"{theirs_t * 1e3:>9.3f} {ratio:>6.1f}x {f'{ours_m:.0f} / {theirs_m:.0f}':>19}  "
              f"{'met' if ratio >= 10 else 'not met'} (>= 10x)", flush=True)
        table.append(f"TABLE26\t{TABLE26_WORK[name]}\tnltk.sem.logic {theirs_t * 1e3:.3f} ms\t{ours_t * 1e3:.3f} ms\t"
                     f"{ratio:.1f}x\t{ours_m / 1024:.3f} (nltk {theirs_m / 1024:.3f})\t"
                     f">= 10x: {'met' if ratio >= 10 else 'not met'}")
        if profile_dir:
            import cProfile
            Path(profile_dir).mkdir(parents=True, exist_ok=True)
            slug = name.split()[0].lower()
            out = Path(profile_dir) / f"logic_{slug}.prof"
            cProfile.runctx("for _ in range(200): [normalize(parse(t)) for t in texts]", globals(),
                            {"texts": texts}, str(out))
            import io
            import pstats
            text = io.StringIO()
            pstats.Stats(str(out), stream=text).strip_dirs().sort_stats("tottime").print_stats(30)
            out.with_suffix(".txt").write_text(f"200 x parse + normalise, {name}\n{text.getvalue()}",
                                               encoding="utf-8")
    print("\n".join(table))   # the rows of issue 26's table (collected by run_all.py)
    print()


def rows(repeat: int, quick: bool):
    parse_sizes = [25, 50, 100, 190] if quick else [25, 50, 100, 190, 1000, 10000]
    norm_sizes = [25, 100, 250] if quick else [25, 100, 250, 500, 1000, 10000]
    for family in ("deep", "wide", "args"):
        for n in (10, 25):
            check(family, n)
        for n in parse_sizes:
            text = text_of(family, n)
            ours_t, _ = timed(lambda: parse(text), repeat)
            theirs_t, err = timed(lambda: nl.Expression.fromstring(text), repeat)
            yield (f"{family}/parse", n, ours_t, theirs_t, err, peak_mib(lambda: parse(text)),
                   peak_mib(lambda: nl.Expression.fromstring(text)) if err is None else None)
        for n in norm_sizes:
            ot, nt = ours_term(family, n), nltk_term(family, n)
            ours_t, _ = timed(lambda: normalize(ot), repeat)
            theirs_t, err = timed(lambda: nt.simplify(), repeat if n <= 1000 else 1)
            yield (f"{family}/normalize", n, ours_t, theirs_t, err, peak_mib(lambda: normalize(ot)),
                   peak_mib(lambda: nt.simplify()) if err is None else None)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--issue-only", action="store_true", help="only the issue-26 rows")
    ap.add_argument("--profile", metavar="DIR", help="save a cProfile of our side of each issue-26 row")
    args = ap.parse_args(argv)
    issue_rows(args.repeat, args.profile)
    if args.issue_only:
        return 0
    print("reasoner.logic vs nltk.sem.logic (process CPU seconds, best of "
          f"{args.repeat}; peak MiB by tracemalloc, ours / nltk)")
    head = f"{'family':<16} {'size':>6} {'ours (s)':>10} {'nltk (s)':>16} {'ratio':>8} {'peak MiB':>15}"
    print(head)
    print("-" * len(head))
    for family, n, ours_t, theirs_t, err, our_mem, their_mem in rows(args.repeat, args.quick):
        theirs = f"{theirs_t:.5f}" if theirs_t is not None else f"fails: {err}"
        ratio = f"{theirs_t / ours_t:.1f}x" if theirs_t is not None and ours_t else "-"
        mem = f"{our_mem:.2f} / " + (f"{their_mem:.2f}" if their_mem is not None else "-")
        print(f"{family:<16} {n:>6} {ours_t:>10.5f} {theirs:>16} {ratio:>8} {mem:>15}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
