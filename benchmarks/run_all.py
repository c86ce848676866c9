"""``make bench``: run every ``benchmarks/bench_*.py`` in turn (bench_startup: start-up time of the
reasoner-only commands against the 0.5 s goal, among them), each printing its own table of
our time, the peer's time, the ratio and peak memory.

    python benchmarks/run_all.py [--only NAME ...] [--quick]

``--quick`` is passed to the benchmarks that accept it (smaller sizes). The GeoQuery benchmark
(``geoquery.py``) is run with ``--quick`` when ``../shared/geoquery`` is present. Exit status is
the number of benchmarks that failed.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def accepts_quick(path: Path) -> bool:
    return "--quick" in path.read_text(encoding="utf-8")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="benchmark names (e.g. logic ccg)")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    scripts = sorted(HERE.glob("bench_*.py"))
    geo = HERE / "geoquery.py"
    if geo.exists():
        scripts.append(geo)
    if args.only:
        scripts = [s for s in scripts if s.stem.removeprefix("bench_") in args.only]
    failed = []
    for script in scripts:
        cmd = [sys.executable, str(script)]
        if script == geo:
            data = HERE.parent.parent / "shared" / "geoquery"
            if not data.exists():
                print(f"\n=== {script.stem}: skipped ({data} not present)")
                continue
            cmd += ["--data", str(data), "--quick"]
        elif args.quick and accepts_quick(script):
            cmd.append("--quick")
        print(f"\n=== {script.stem} ({' '.join(cmd[2:]) or 'full'})", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call(cmd, cwd=HERE.parent)
        print(f"=== {script.stem}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t0:.1f} s", flush=True)
        if rc:
            failed.append(script.stem)
    if failed:
        print(f"\nfailed: {', '.join(failed)}")
    return len(failed)


if __name__ == "__main__":
    sys.exit(main())
