"""Every plan example of the README runs to success on the simulated Baxter (issue 22 §4): the
``mirror plan`` console lines (their ``--json`` output is the plan file ``mirror execute`` reads),
the Python API's ``mind.plan(...)`` calls and the REPL's ``plan GOAL with OBJECTS`` lines, each
planned as written and executed in the executor's default scene (the plan scene)."""
import ast
import json
import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
CONSOLE_PLANS = [line[2:] for block in re.findall(r"```console\n(.*?)```", README, re.DOTALL)
                 for line in block.splitlines() if line.startswith("$ mirror plan ")]
PYTHON_PLANS = re.findall(r"mind\.plan\((.*?)\)\s*(?:#|\n)", "\n".join(re.findall(r"```python\n(.*?)```", README, re.DOTALL)))
REPL_PLANS = re.findall(r"^mirror> plan (.+?) with (\S+)$", README, re.MULTILINE)


def test_the_readme_has_plan_examples():
    assert CONSOLE_PLANS and PYTHON_PLANS and REPL_PLANS


def _run_on_baxter(plan):
    from executors.baxter import BaxterExecutor
    report = BaxterExecutor().execute(plan)
    failed = [(c.command, c.reason) for c in report.commands if not c.success]
    assert report.success and not failed, failed
    return report


@pytest.mark.slow
@pytest.mark.parametrize("command", CONSOLE_PLANS)
def test_console_plan_runs_on_the_simulated_baxter(command, tmp_path, capsys, monkeypatch):
    from reasoner.cli import main
    from reasoner.streams import read_plan
    monkeypatch.chdir(ROOT)
    assert main(shlex.split(command)[1:] + ["--json"]) == 0
    out = capsys.readouterr().out
    path = tmp_path / "plan.json"
    path.write_text(out, encoding="utf-8")
    plan = read_plan(path)                       # mirror plan --json is a plan file
    assert [str(c) for c in plan.commands] == json.loads(out)["commands"] and plan.source == "planned"
    _run_on_baxter(plan)
    assert main(["execute", "baxter", str(path)]) == 0   # and mirror execute runs it


def _call_args(text: str):
    call = ast.parse(f"f({text})", mode="eval").body
    return [ast.literal_eval(a) for a in call.args], {k.arg: ast.literal_eval(k.value) for k in call.keywords}


@pytest.mark.slow
@pytest.mark.parametrize("text", PYTHON_PLANS)
def test_python_plan_runs_on_the_simulated_baxter(text, monkeypatch):
    from reasoner import Mind
    monkeypatch.chdir(ROOT)
    args, kwargs = _call_args(text)
    mind = Mind()
    outcome = mind.plan(*args, **kwargs)
    report = mind.execute(outcome, executor="baxter")
    assert report.success, [(c.command, c.reason) for c in report.commands if not c.success]


@pytest.mark.slow
@pytest.mark.parametrize("goal, objects", REPL_PLANS)
def test_repl_plan_runs_on_the_simulated_baxter(goal, objects, monkeypatch):
    from reasoner import Mind
    monkeypatch.chdir(ROOT)
    outcome = Mind().plan(goal, objects=objects.split(","))
    _run_on_baxter(outcome.plan)
