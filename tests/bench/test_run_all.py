"""``make bench`` (benchmarks/run_all.py, issue 26's done-when): each benchmark's output is echoed
and its ``TABLE<n>`` rows collected; at the end every table is printed once more, aligned, with the
benchmark that measured each row and the load at the start and the end of the run. The
benchmarks here are fake scripts in a temporary folder (``--dir``)."""
from __future__ import annotations

import importlib.util
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("run_all", ROOT / "benchmarks" / "run_all.py")
run_all = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_all)


def _bench(folder: Path, name: str, body: str) -> None:
    (folder / f"bench_{name}.py").write_text(textwrap.dedent(body), encoding="utf-8")


def test_rows_of_every_benchmark_are_collected_and_aligned(tmp_path, capsys):
    folder = tmp_path / "benchmarks"
    folder.mkdir()
    _bench(folder, "alpha", r'''
        print("alpha's own table")
        print("TABLE26\tλ parse, chain of 60\tnltk.sem.logic 5.006 ms\t0.423 ms\t11.8x\t0.021\t>= 10x: met")
        print("TABLE24\tcoverage\t88/90")
        print("not a row: TABLE26 in the middle of a line")
    ''')
    _bench(folder, "beta", r'''
        import sys
        print("TABLE26\tmirror commands FILE --json, 4,000 sentences\tNLTK 35.4 ms\t1.47 ms\t24x\t61.0\t>= 50x: not met")
        sys.exit(3)
    ''')
    _bench(folder, "gamma", '''
        import sys
        print("to stderr only", file=sys.stderr)
    ''')
    assert run_all.main(["--dir", str(folder)]) == 1     # beta failed, its rows still count
    out = capsys.readouterr().out
    assert "alpha's own table" in out and "not a row: TABLE26 in the middle" in out   # echoed
    assert "=== bench_beta: FAILED (exit 3)" in out
    tail = out[out.index("== TABLE26"):]
    lines = tail.splitlines()
    assert lines[0].startswith("== TABLE26: issue 26's table, 2 rows")
    head, rule, first, second = lines[1:5]
    assert head.split()[:2] == ["work", "peer"] and head.rstrip().endswith("benchmark")
    assert set(rule.replace(" ", "")) == {"-"}
    assert first.startswith("λ parse, chain of 60") and first.rstrip().endswith("bench_alpha")
    assert second.startswith("mirror commands FILE --json") and second.rstrip().endswith("bench_beta")
    # aligned: every column starts at the same place in the header and both rows
    for column, a, b in (("ours", "0.423 ms", "1.47 ms"), ("goal", ">= 10x: met", ">= 50x: not met")):
        assert head.index(column) == first.index(a) == second.index(b)
    assert "== TABLE24: issue 24's table, 1 row measured" in tail
    assert any(line.startswith("coverage") and line.split()[-2:] == ["88/90", "bench_alpha"] for line in lines)
    assert tail.index("== TABLE26") < tail.index("== TABLE24") < tail.index("load at start:") < tail.index("load at end:")
    assert "load average" in tail.split("load at start:")[1]


def test_a_row_with_more_fields_than_agreed_gets_numbered_columns():
    tables: dict = {}
    run_all.collect("TABLE24\tcoverage\t88/90\textra\n", "learn", tables)
    run_all.collect("TABLE99\ta\tb\n", "other", tables)
    run_all.collect("TABLE24 no tab\n", "learn", tables)
    assert tables == {"TABLE24": [("coverage", "88/90", "extra", "learn")], "TABLE99": [("a", "b", "other")]}
    text = run_all.format_tables(tables)
    assert text.index("== TABLE99") < text.index("== TABLE24")
    rows = text.splitlines()
    assert rows[1].split() == ["field", "1", "field", "2", "benchmark"]
    assert rows[-3].split() == ["figure", "value", "field", "3", "benchmark"]
    assert rows[-1].split() == ["coverage", "88/90", "extra", "learn"]


def test_no_rows_no_tables(tmp_path, capsys):
    folder = tmp_path / "benchmarks"
    folder.mkdir()
    _bench(folder, "plain", 'print("no table here")\n')
    assert run_all.main(["--dir", str(folder), "--only", "plain"]) == 0
    out = capsys.readouterr().out
    assert "no table here" in out and "== TABLE" not in out and "load at end:" in out
