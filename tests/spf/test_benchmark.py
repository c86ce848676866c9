"""The GeoQuery benchmark end to end on one fold (skipped when the GPL data is absent)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "geoquery"

# Floors set from measurements of --quick on this machine (first P 0.314, R 0.275, train 17 s,
# test 2 s; with the type-shifting rules P 0.342, R 0.325, train 16 s, test 6 s; idle 2-core
# machine); well below them means the learner broke.
FLOOR_RECALL = 0.15
FLOOR_PRECISION = 0.15


@pytest.mark.slow
@pytest.mark.skipif(not (DATA / "geo.types").exists(),
                    reason=f"GeoQuery data (GPL, not in the repository) absent at {DATA}")
def test_quick_benchmark_figures():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "geoquery.py"), "--quick",
                          "--json", "--data", str(DATA)], capture_output=True, text=True,
                         timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    fig = json.loads(out.stdout)
    assert set(fig) == {"precision", "recall", "f1", "train_s", "test_s"}
    assert fig["recall"] >= FLOOR_RECALL and fig["precision"] >= FLOOR_PRECISION, fig
    assert 0 < fig["f1"] <= 1 and fig["train_s"] > 0


def test_benchmark_reports_missing_data(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "geoquery.py"), "--data",
                          str(tmp_path)], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert out.returncode == 2 and "not found" in out.stderr and out.stdout == ""
