"""`mirror execute baxter --commands ...` and `mirror instruct ... --execute baxter` (issue 23, the
first hour: 27 s and 41 s with nothing printed until the end when piped): a line as each command
starts (stderr) and its result line as it ends, flushed at once, as `execute log` prints its own."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from reasoner import plugins
from reasoner.cli import main
from reasoner.observations import CommandResult, ExecutionReport

ROOT = Path(__file__).resolve().parents[2]


class _Stepping:
    """An executor taking ``progress``, as baxter's does: each command is said as it starts and ends."""
    name, api_version = "stepping", 1

    def execute(self, plan, progress=None, **options):
        results = []
        for i, c in enumerate(plan.commands):
            if progress is not None:
                progress(i, str(c), None)
            results.append(CommandResult(command=str(c), success=i != 1, duration_s=0.5,
                                         reason="" if i != 1 else "out of reach"))
            if progress is not None:
                progress(i, str(c), results[-1])
        return ExecutionReport(executor=self.name, commands=tuple(results), details={})


@pytest.fixture
def stepping():
    plugins.register(_Stepping, "executor")


def test_execute_says_each_command_as_it_starts_and_ends(stepping, capsys):
    assert main(["execute", "stepping", "--commands", "Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu)"]) == 1
    out, err = capsys.readouterr()
    # the result lines once each, as they ended, then the summary (as before, but not all at the end)
    assert out.splitlines() == ["ok   Grasp_PoS(LeftHand, Knife)  0.500s", "FAIL Cut(Knife, Tofu)  0.500s  (out of reach)",
                                "failed: 1 of 2 commands failed (1 done)"]
    assert err.splitlines()[-2:] == ["stepping: command 1/2: Grasp_PoS(LeftHand, Knife) ...",
                                     "stepping: command 2/2: Cut(Knife, Tofu) ..."]
    assert main(["--quiet", "execute", "stepping", "--commands", "Cut(Knife, Tofu)", "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["success"] is True and "stepping: command" not in err and "ok   Cut" not in err
    assert main(["execute", "stepping", "--commands", "Cut(Knife, Tofu)", "--json"]) == 0
    out, err = capsys.readouterr()
    assert err.splitlines()[-2:] == ["stepping: command 1/1: Cut(Knife, Tofu) ...", "ok   Cut(Knife, Tofu)  0.500s"]


def test_instruct_execute_says_each_command_on_stderr(stepping, capsys):
    assert main(["instruct", "cut the tomato", "--execute", "stepping"]) == 1
    out, err = capsys.readouterr()
    assert out.splitlines()[-1].startswith("failed: 1 of 2 commands failed")   # stdout: plan and summary, as before
    assert "ok   " not in out and "stepping: command 1/2: " in err and "\nok   Grasp_" in "\n" + err


def test_the_lines_are_flushed_as_they_come_when_piped():
    """The process is killed after the first command: what it printed of it is in the pipe."""
    driver = textwrap.dedent("""
        import os, signal, sys
        from reasoner import plugins
        from reasoner.cli import main
        from reasoner.observations import CommandResult

        class Dying:
            name, api_version = "dying", 1

            def execute(self, plan, progress=None, **options):
                progress(0, str(plan.commands[0]), None)
                progress(0, str(plan.commands[0]), CommandResult(command=str(plan.commands[0]), success=True,
                                                                 duration_s=1.0))
                os.kill(os.getpid(), signal.SIGKILL)     # no exit: unflushed output would be lost

        plugins.register(Dying, "executor")
        main(["execute", "dying", "--commands", "Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu)"])
    """)
    done = subprocess.run([sys.executable, "-c", driver], check=False, capture_output=True, text=True, cwd=ROOT,
                          timeout=120)
    assert done.returncode == -9
    assert done.stdout == "ok   Grasp_PoS(LeftHand, Knife)  1.000s\n"
    assert done.stderr.splitlines()[-1] == "dying: command 1/2: Grasp_PoS(LeftHand, Knife) ..."


def test_the_baxter_executor_says_each_command_in_order():
    """The real executor: every command, refused or not attempted too, is said as it starts and ends."""
    from executors.baxter import BaxterExecutor
    from reasoner.observations import Plan
    said = []
    plan = Plan.parse("Grasp_PoS(LeftHand, Knife); Grasp_PoS(LeftHand, Tofu); Ungrasp(LeftHand, Knife)")
    report = BaxterExecutor().execute(plan, progress=lambda i, c, r: said.append((i, c, None if r is None else r.success)),
                                      stop_on_failure="true")
    assert [c.success for c in report.commands] == [True, False, False]
    assert said == [(0, "Grasp_PoS(LeftHand, Knife)", None), (0, "Grasp_PoS(LeftHand, Knife)", True),
                    (1, "Grasp_PoS(LeftHand, Tofu)", None), (1, "Grasp_PoS(LeftHand, Tofu)", False),
                    (2, "Ungrasp(LeftHand, Knife)", None), (2, "Ungrasp(LeftHand, Knife)", False)]
    with pytest.raises(Exception, match="progress takes a function"):
        BaxterExecutor().execute(plan, progress="yes")
