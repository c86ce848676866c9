"""Start-up (issue 25): reasoner-only commands import no plugin (torch, OpenCV, ...), the lazy
command registration matches what the modules register, plugin commands register without their
heavy parts, and an unknown command gets the nearest names. No timing asserts: the times are
benchmarks/bench_startup.py's."""
from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from reasoner import cli

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bench_startup", ROOT / "benchmarks" / "bench_startup.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def imported_modules(args: list[str]) -> set[str]:
    """Every module ``python -X importtime -m reasoner.cli ARGS`` imported."""
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "reasoner.cli", *args], cwd=ROOT,
                       capture_output=True, text=True, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, (args, r.stderr[-2000:])
    return {line.rsplit("|", 1)[1].strip() for line in r.stderr.splitlines() if line.startswith("import time:")}


def heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in bench.HEAVY or m.startswith(bench.PLUGIN_PACKAGES))


@pytest.mark.parametrize("name", sorted(bench.COMMANDS))
def test_reasoner_only_commands_import_no_plugin(name):
    modules = imported_modules(bench.COMMANDS[name])
    assert "reasoner.cli" in modules or "reasoner" in modules  # the importtime record is there
    assert heavy(modules) == [], name


def test_benchmark_child_reports_no_heavy_module():
    result = bench.run_child(bench.COMMANDS["execute log"])
    assert result["code"] == 0 and result["heavy"] == [] and result["total"] > 0


@pytest.mark.parametrize("args", [["--help"], ["synth", "--help"], ["hands", "--help"], ["language", "--help"],
                                  ["describe", "--help"]])
def test_plugin_commands_register_without_their_heavy_parts(args):
    modules = imported_modules(args)
    assert sorted(m for m in modules if m.split(".")[0] in bench.HEAVY) == [], args


def test_command_table_matches_the_modules():
    for module, commands in cli.COMMAND_MODULES.items():
        parser = argparse.ArgumentParser()
        sub = parser.add_subparsers()
        importlib.import_module(module).register(sub)
        assert tuple(sub.choices) == commands, module


def test_lazy_parser_has_only_the_commands_module():
    sub = next(a for a in cli.build_parser("deduce")._actions if isinstance(a, argparse._SubParsersAction))
    assert set(sub.choices) == set(cli.COMMAND_MODULES["reasoner.axioms.cli"])
    full = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert set(cli.COMMANDS) | {"synth", "hands", "language", "describe"} <= set(full.choices)


def test_command_of_skips_top_level_options():
    assert cli.command_of(["--verbose", "--quiet", "plan", "--goal", "x"]) == "plan"
    assert cli.command_of(["--version"]) is None
    assert cli.command_of(["-x", "plan"]) is None
    assert cli.command_of([]) is None


def test_unknown_command_suggests_the_nearest(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["exeucte", "log"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "unknown command 'exeucte'; did you mean 'execute'" in err and "Traceback" not in err
    with pytest.raises(SystemExit):
        cli.main(["zzzzzz"])
    assert "known: " in capsys.readouterr().err


def test_plugins_listing_is_metadata_only():
    r = subprocess.run([sys.executable, "-m", "reasoner.cli", "plugins", "--json"], cwd=ROOT, capture_output=True,
                       text=True)
    rows = {(x["kind"], x["name"]): x["status"] for x in json.loads(r.stdout)}
    assert rows[("executor", "baxter")] == "available" and rows[("perception", "consequences")] == "available"
