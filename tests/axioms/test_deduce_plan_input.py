"""``mirror deduce`` reads a plan: command lines or ``mirror plan --json``'s file."""
import json
import subprocess
import sys

MIRROR = [sys.executable, "-m", "reasoner.cli"]


def run(*args):
    return subprocess.run(MIRROR + list(args), capture_output=True, text=True, check=False)


def test_deduce_reads_command_lines(tmp_path):
    f = tmp_path / "plan.txt"
    f.write_text("# a plan\nGrasp_PoS(LeftHand, knife)\nCut(knife, cucumber)\n")
    r = run("deduce", str(f), "--json")
    assert r.returncode == 0, r.stderr
    facts = set(json.loads(r.stdout)["final"])
    assert {"divided(cucumber)", "holding(left_hand,knife)"} <= facts


def test_deduce_reads_plan_json_with_hidden_consequence(tmp_path):
    """The planner's own output (``mirror plan --json``), deduced: the goal holds at the end."""
    r = run("plan", "--objects", "knife,tomato,plate", "--goal", "divided(tomato) & on_top(tomato,plate)", "--json")
    assert r.returncode == 0, r.stderr
    f = tmp_path / "p.json"
    f.write_text(r.stdout)
    r = run("deduce", str(f), "--json")
    assert r.returncode == 0, r.stderr
    facts = set(json.loads(r.stdout)["final"])
    assert {"divided(tomato)", "on_top(tomato,plate)"} <= facts


def test_deduce_bad_command_is_located(tmp_path):
    f = tmp_path / "plan.txt"
    f.write_text("Grasp_PoS(LeftHand, knife)\nCut(knife)\n")
    r = run("deduce", str(f))
    assert r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
    assert str(f) in r.stderr and "Cut(knife)" in r.stderr


def test_deduce_reads_a_plan_file_over_lines_and_semantics_naming_commands(tmp_path):
    """A pretty-printed plan file is a plan; a semantics record that merely mentions "commands"
    is read as semantics."""
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"commands": ["Grasp_PoS(LeftHand, knife)", "Cut(knife, tomato)"]}, indent=2))
    r = run("deduce", str(f), "--json")
    assert r.returncode == 0, r.stderr
    assert "divided(tomato)" in json.loads(r.stdout)["final"]
    g = tmp_path / "s.jsonl"
    g.write_text(json.dumps({"semantics": "cut(knife,tomato) -> divided(tomato)", "note": "commands"}) + "\n")
    r = run("deduce", str(g), "--json")
    assert r.returncode == 0, r.stderr
    assert "divided(tomato)" in json.loads(r.stdout)["final"]
