"""Run the fuzz campaign: ``python -m tests.fuzz.run --seconds N [--target NAME] [--work DIR]``.

Each target runs in its own child process under atheris (coverage-guided libFuzzer, seeded with
the target's seeds and its ``tests/corpus/<target>/`` inputs) for ``--seconds``; a target that
breaks the invariant leaves its input as ``crash-*`` in the work folder. Without atheris the
deterministic mutator of ``harness.py`` runs for the same time instead. The last line per
target says how many inputs ran and whether it crashed; the exit status is 1 when any did.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _child(name: str, libfuzzer_args: list[str]) -> None:
    import atheris
    with atheris.instrument_imports(include=["reasoner", "executors", "lark"]):
        from .harness import check_input
        from .targets import targets
        target = targets()[name]
        for seed in target.seeds:   # import everything the target uses, instrumented
            check_input(target, seed)

    def one(data: bytes) -> None:
        problem = check_input(target, data.decode("utf-8", "replace"))
        if problem is not None:
            raise RuntimeError(f"{name}: invariant broken: {problem}")

    atheris.Setup([sys.argv[0], *libfuzzer_args], one)
    atheris.Fuzz()


def _atheris_target(name: str, seconds: int, work: Path) -> tuple[int, bool, str]:
    from .targets import corpus_inputs, targets
    corpus = work / name / "corpus"
    corpus.mkdir(parents=True, exist_ok=True)
    for i, seed in enumerate(targets()[name].seeds):
        (corpus / f"seed-{i}").write_text(seed, encoding="utf-8")
    for p in corpus_inputs(name):
        (corpus / f"regression-{p.name}").write_bytes(p.read_bytes())
    cmd = [sys.executable, "-m", "tests.fuzz.run", "--child", name, "--",
           str(corpus), f"-max_total_time={seconds}", "-timeout=60", "-rss_limit_mb=3072",
           "-max_len=4096", "-print_final_stats=1", f"-artifact_prefix={work / name}/"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=seconds * 3 + 120)
    log = proc.stdout + proc.stderr
    (work / name / "log.txt").write_text(log, encoding="utf-8")
    m = re.search(r"stat::number_of_executed_units:\s*(\d+)", log) or re.search(r"Done (\d+) runs", log)
    runs = int(m.group(1)) if m else 0
    crashed = proc.returncode != 0
    why = ""
    if crashed:
        hit = re.search(r"invariant broken: (.*)", log) or re.search(r"==\d+== ERROR: (.*)", log)
        why = hit.group(1) if hit else f"exit {proc.returncode}"
    return runs, crashed, why


def _mutator_target(name: str, seconds: int) -> tuple[int, bool, str]:
    from .harness import check_input, inputs
    from .targets import targets
    target, deadline, runs = targets()[name], time.monotonic() + seconds, 0
    for text in inputs(target, 10 ** 9):
        runs += 1
        problem = check_input(target, text)
        if problem is not None:
            return runs, True, f"{problem} on {text[:120]!r}"
        if time.monotonic() > deadline:
            break
    return runs, False, ""


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        _child(argv[1], argv[3:] if argv[2:3] == ["--"] else argv[2:])
        return 0
    from .targets import targets
    ap = argparse.ArgumentParser(prog="python -m tests.fuzz.run", description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=int, default=60, help="time per target (default 60)")
    ap.add_argument("--target", action="append", choices=sorted(targets()), help="only this target (repeatable)")
    ap.add_argument("--work", type=Path, help="folder for corpora, logs and crash inputs (default: a temp folder)")
    ap.add_argument("--mutator", action="store_true", help="use the built-in mutator even when atheris is installed")
    args = ap.parse_args(argv)
    try:
        import atheris  # noqa: F401
        engine = "mutator" if args.mutator else "atheris"
    except ImportError:
        engine = "mutator"
    work = args.work or Path(tempfile.mkdtemp(prefix="mirror-fuzz-"))
    print(f"fuzz engine {engine}, {args.seconds} s per target, work folder {work}", flush=True)
    failed = 0
    for name in args.target or sorted(targets()):
        t0 = time.monotonic()
        runs, crashed, why = (_atheris_target(name, args.seconds, work) if engine == "atheris"
                              else _mutator_target(name, args.seconds))
        failed += crashed
        status = f"CRASH {why}" if crashed else "ok"
        print(f"{name:18} {runs:>9} inputs {time.monotonic() - t0:6.1f} s  {status}", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
