"""The log executor refuses what baxter refuses of a command's arity: one check for both
(reasoner.plugins.command_problem; F item 19: `mirror execute log --commands "Cut(Knife)"` was ok)."""
from __future__ import annotations

import json

from executors.log import LogExecutor
from reasoner.cli import main
from reasoner.observations import Command, Plan
from reasoner.plugins import command_problem


def test_an_action_without_tool_and_patient_fails_in_the_log_executor(tmp_path):
    plan = Plan(commands=(Command.parse("Grasp_PoS(LeftHand, Knife)"), Command.parse("Cut(Knife)"),
                          Command.parse("Cut(Knife, Tofu)")))
    out = tmp_path / "log.jsonl"
    report = LogExecutor().execute(plan, stream=False, out=str(out))
    assert [r.success for r in report.commands] == [True, False, True]
    assert report.commands[1].reason == "Cut takes (tool, patient), got 1 argument"
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert records[1]["success"] is False and "got 1 argument" in records[1]["reason"]
    assert command_problem(Command.parse("Cut(Knife, Tofu, Board)")) == "Cut takes (tool, patient), got 3 arguments"


def test_mirror_execute_log_exits_1_on_it(capsys):
    code = main(["execute", "log", "--commands", "Grasp_PoS(LeftHand, Knife); Cut(Knife)"])
    out, err = capsys.readouterr()
    assert code == 1 and "Cut takes (tool, patient), got 1 argument" in out + err


def test_baxter_refuses_with_the_same_words():
    from executors.baxter import BaxterExecutor
    plan = Plan(commands=(Command.parse("Grasp_PoS(LeftHand, Knife)"), Command.parse("Cut(Knife)")))
    baxter = BaxterExecutor().execute(plan)
    log = LogExecutor().execute(plan, stream=False)
    assert [r.success for r in baxter.commands] == [r.success for r in log.commands] == [True, False]
    assert baxter.commands[1].reason == log.commands[1].reason == command_problem(plan.commands[1])
