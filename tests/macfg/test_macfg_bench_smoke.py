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
