"""``make bench``: run every ``benchmarks/bench_*.py`` in turn (bench_startup: start-up time of the
reasoner-only commands against the 0.5 s goal, among them), each printing its own table of
our time, the peer's time, the ratio and peak memory.

    python benchmarks/run_all.py [--only NAME ...] [--quick] [--dir FOLDER]

``--quick`` is passed to the benchmarks that accept it (smaller sizes). The GeoQuery benchmark
(``geoquery.py``) runs when ``../shared/geoquery`` is present: the main learner on the whole
split (600 training pairs × 3 epochs, test on 280), or 40 pairs with ``--quick``. ``--dir`` runs
the benchmarks of another folder (the tests use a folder of fake ones).

Each benchmark's output is echoed as it comes and read line by line: a line
``TABLE<n><TAB>field<TAB>field…`` is a row of issue n's table (``TABLE26``: work, peer and its
time, ours, ratio, peak MiB, goal — issue 26; ``TABLE24``: figure, value — issue 24). After the
last benchmark the rows of each table are printed again together, aligned, with the benchmark
that measured them and the load (``uptime``) at the start and the end of the run: every row of a
table measured in this one run. Exit status is the number of benchmarks that failed.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: a row of an issue's table, as a benchmark prints it
ROW = re.compile(r"(TABLE\d+)\t(.*)")
#: the columns of the tables whose layout is agreed (others are shown with numbered columns)
COLUMNS = {
    "TABLE26": ("work", "peer", "ours", "ratio", "peak MiB", "goal"),
    "TABLE24": ("figure", "value"),
}


def accepts_quick(path: Path) -> bool:
    return "--quick" in path.read_text(encoding="utf-8")


def load() -> str:
    """The machine's load, as ``uptime`` says it (the load averages where it is missing)."""
    try:
        out = subprocess.run(["uptime"], check=False, capture_output=True, text=True, timeout=10).stdout.strip()
        if out:
            return out
    except (OSError, subprocess.SubprocessError):
        pass
    one, five, fifteen = os.getloadavg()
    return f"load average: {one:.2f}, {five:.2f}, {fifteen:.2f}"


def collect(line: str, source: str, tables: dict[str, list[tuple[str, ...]]]) -> None:
    """Add ``line`` to ``tables`` when it is a table row (its fields, then ``source``)."""
    m = ROW.match(line.rstrip("\r\n"))
    if m:
        tables.setdefault(m.group(1), []).append((*m.group(2).split("\t"), source))


def format_tables(tables: dict[str, list[tuple[str, ...]]]) -> str:
    """Each table's rows under its header, every column as wide as its widest cell."""
    blocks = []
    for name in sorted(tables, key=lambda n: (-int(n[5:]), n)):
        rows = tables[name]
        width = max(len(r) for r in rows)
        fields = COLUMNS.get(name, ())
        # the agreed names, numbered columns beyond them (a row with more fields), the source last
        head = [*fields[:width - 1], *(f"field {i + 1}" for i in range(len(fields), width - 1)), "benchmark"]
        grid = [head] + [list(r[:-1]) + [""] * (width - len(r)) + [r[-1]] for r in rows]
        widths = [max(len(row[c]) for row in grid) for c in range(width)]
        lines = [f"== {name}: issue {name[5:]}'s table, {len(rows)} row{'s' * (len(rows) != 1)} measured in this run"]
        for k, row in enumerate(grid):
            lines.append("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
            if k == 0:
                lines.append("  ".join("-" * w for w in widths))
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def run(cmd: list[str], cwd: Path, source: str, tables: dict) -> int:
    """Run ``cmd``, echoing its output live and collecting its table rows; its exit status."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    with subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, text=True, encoding="utf-8",
                          errors="replace", env=env) as proc:
        for line in proc.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            collect(line, source, tables)
    return proc.returncode


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="benchmark names (e.g. logic ccg)")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--dir", type=Path, default=HERE, help="the folder of the benchmarks (default: this one)")
    args = ap.parse_args(argv)
    here = args.dir.resolve()
    scripts = sorted(here.glob("bench_*.py"))
    geo = here / "geoquery.py"
    if geo.exists():
        scripts.append(geo)
    if args.only:
        scripts = [s for s in scripts if s.stem.removeprefix("bench_") in args.only]
    start = load()
    print(f"load at start: {start}", flush=True)
    failed = []
    tables: dict[str, list[tuple[str, ...]]] = {}
    for script in scripts:
        cmd = [sys.executable, str(script)]
        if script == geo:
            data = here.parent.parent / "shared" / "geoquery"
            if not data.exists():
                print(f"\n=== {script.stem}: skipped ({data} not present)")
                continue
            # the full Geo880 split with the main learner (issue 24's figures, issue 26's
            # training row: ~4-5 min here); --quick: 40 pairs, one epoch
            cmd += ["--data", str(data)] + (["--quick"] if args.quick else ["--only", "inverse"])
        elif args.quick and accepts_quick(script):
            cmd.append("--quick")
        print(f"\n=== {script.stem} ({' '.join(cmd[2:]) or 'full'})", flush=True)
        t0 = time.perf_counter()
        rc = run(cmd, here.parent, script.stem, tables)
        print(f"=== {script.stem}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t0:.1f} s", flush=True)
        if rc:
            failed.append(script.stem)
    end = load()
    if tables:
        print("\n" + format_tables(tables))
    print(f"\nload at start: {start}\nload at end:   {end}")
    if failed:
        print(f"\nfailed: {', '.join(failed)}")
    return len(failed)


if __name__ == "__main__":
    sys.exit(main())
