"""Test-wide set-up: make the test-only plugin distribution in tests/plugins/site discoverable
(in this process and in the subprocesses tests start)."""
import os
import sys
from pathlib import Path

SITE = str(Path(__file__).resolve().parent / "plugins" / "site")
if SITE not in sys.path:
    sys.path.insert(0, SITE)
os.environ["PYTHONPATH"] = os.pathsep.join([SITE] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
