"""Issue 25 "messages and small gaps": nearest-subcommand suggestions (nested too), the seed
lexicon as default of plan/deduce, the execute summary counting failures, Mind.plan(actions=)."""
from __future__ import annotations

import pytest

from reasoner import Mind
from reasoner.cli import main
from reasoner.cli_core import _summary
from reasoner.errors import ReasoningError, ValidationError
from reasoner.observations import CommandResult, ExecutionReport


def run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_nested_subcommand_typo_suggests(capsys):
    code, out, err = run(capsys, "language", "pairz")
    assert code == 2 and out == "" and "unknown command 'pairz'; did you mean 'pairs'" in err


def test_plan_and_deduce_default_to_the_seed_lexicon(capsys, tmp_path):
    code, out, _ = run(capsys, "plan", "--goal", "divided(cucumber)", "--objects", "knife,cucumber")
    assert code == 0 and "Cut(knife, cucumber)" in out
    stream = tmp_path / "s.txt"
    stream.write_text("Knife cut Bread\n")
    code, out, _ = run(capsys, "deduce", str(stream))
    assert code == 0 and "divided(bread)" in out


def _report(*ok: bool) -> ExecutionReport:
    return ExecutionReport(executor="log", commands=tuple(
        CommandResult(command=f"Cut(Knife, Tofu{i})", success=s, reason=None if s else "no")
        for i, s in enumerate(ok)))


def test_execute_summary_counts_the_failures():
    assert _summary(_report(True, True, True, True, True, True, False, False)) == "failed: 2 of 8 commands failed (6 done)"
    assert _summary(_report(True, True, True)) == "success: 3/3 commands done"


def test_mind_plan_takes_actions():
    mind = Mind()
    outcome = mind.plan("divided(cucumber)", objects=["knife", "cucumber"], actions=["cutting"])
    assert [c.action for c in outcome.plan.commands][-1] == "Cutting"
    with pytest.raises(ReasoningError, match="no action 'frobnicate'"):
        mind.plan("divided(cucumber)", objects=["knife", "cucumber"], actions=["frobnicate"])
    with pytest.raises(ValidationError, match="not one string"):
        mind.plan("divided(cucumber)", actions="cut")


def test_trees_svg_is_drawn_without_graphviz(capsys, monkeypatch):
    import xml.dom.minidom
    monkeypatch.setenv("PATH", "/nonexistent")  # no dot binary anywhere
    code, out, err = run(capsys, "trees", "corpora/sequences/eggplant.txt", "--format", "svg")
    assert code == 0 and err == ""
    doc = xml.dom.minidom.parseString(out)
    texts = [t.firstChild.data for t in doc.getElementsByTagName("text")]
    assert "after observation 2: Knife Cut Eggplant" in texts and "Cut1" in texts and "HP" in texts
    assert not any(".1" in t for t in texts if t.startswith("HP"))  # no node ids unless --ids
    code, out, err = run(capsys, "trees", "corpora/sequences/eggplant.txt", "--format", "svg", "--follow")
    assert code == 2 and out == "" and "--format svg draws the whole sequence" in err
