"""Test-wide set-up: make the test-only plugin distribution in tests/plugins/site discoverable
(in this process and in the subprocesses tests start); ``load_benchmark``, the one way a test imports a
script of ``benchmarks/``."""
import importlib
import os
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

SITE = str(Path(__file__).resolve().parent / "plugins" / "site")
if SITE not in sys.path:
    sys.path.insert(0, SITE)
os.environ["PYTHONPATH"] = os.pathsep.join([SITE] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])


@pytest.fixture
def load_benchmark(monkeypatch):
    """``load_benchmark("bench_real")``: ``benchmarks/bench_real.py`` imported afresh as module ``bench_real``,
    with ``benchmarks/`` on ``sys.path`` for the scripts it imports beside it; every module loaded so is
    dropped from ``sys.modules`` after the test (a test's monkeypatching never reaches the next one)."""
    loaded: list[str] = []

    def load(name: str):
        monkeypatch.syspath_prepend(str(BENCHMARKS))
        sys.modules.pop(name, None)
        loaded.append(name)
        return importlib.import_module(name)

    yield load
    for name in loaded:
        sys.modules.pop(name, None)
