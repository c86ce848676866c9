import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
# worker processes (pool or Ray) import the test plugins by module name
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))
os.environ["PYTHONPATH"] = os.pathsep.join([str(HERE)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])

SEQUENCES = ROOT / "corpora" / "sequences"


@pytest.fixture
def clips(tmp_path):
    """Three triplet clips (copies of shipped sequences)."""
    out = []
    for name in ("eggplant.txt", "bread.txt", "sandwich.txt"):
        p = tmp_path / "clips" / name
        p.parent.mkdir(exist_ok=True)
        p.write_bytes((SEQUENCES / name).read_bytes())
        out.append(p)
    return out
