"""The benchmark script runs (tiny sizes) and its parsers agree with NLTK; no timing asserted."""
import importlib.util
from pathlib import Path

import pytest

pytest.importorskip("nltk")
BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_macfg.py"


@pytest.mark.slow
def test_benchmark_runs_and_agrees_with_nltk(capsys):
    spec = importlib.util.spec_from_file_location("bench_macfg", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["--sentences", "3", "--triplets", "2000", "--repeat", "1", "--cli-sentences", "3",
                       "--cli-observations", "300", "--peer-sentences", "2"]) == 0
    out = capsys.readouterr().out
    assert "same trees and probabilities: True" in out
    assert "mirror commands FILE --json" in out and "mirror trees FILE, 300 observations" in out
    assert "ratio peer/ours" in out and "full history kept" in out and "live stream" in out
    rows = [line.split("\t") for line in out.splitlines() if line.startswith("TABLE26\t")]
    assert [r[1] for r in rows] == ["mirror commands --json, 3 sentences, per sentence",
                                    "mirror trees on-line MACFG, 300 observations"]
    assert all(len(r) == 7 for r in rows) and rows[0][6].startswith(">= 50x: ") and rows[1][6].startswith(">= 30000 obs/s: ")
    assert rows[0][2].startswith("nltk ViterbiParser ") and rows[0][4].endswith("x") and float(rows[0][5]) > 0


@pytest.mark.slow
def test_benchmark_baseline_runs_the_cli_rows_with_another_tree(capsys, tmp_path):
    spec = importlib.util.spec_from_file_location("bench_macfg", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    root = str(BENCH.parents[1])   # this tree as its own baseline
    assert bench.main(["--cli-only", "--repeat", "1", "--cli-sentences", "3", "--cli-observations", "200",
                       "--peer-sentences", "2", "--baseline", root]) == 0
    out = capsys.readouterr().out
    assert out.count(f"before ({root})") == 2 and out.count("TABLE26\t") == 2
    with pytest.raises(SystemExit):
        bench.main(["--cli-only", "--baseline", str(tmp_path)])
