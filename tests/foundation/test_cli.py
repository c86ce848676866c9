import json
import subprocess
import sys

MIRROR = [sys.executable, "-m", "reasoner.cli"]


def run(*args, input=None):
    return subprocess.run(MIRROR + list(args), capture_output=True, text=True, input=input)


def test_version_and_plugins_table():
    r = run("--version")
    assert r.returncode == 0 and r.stdout.startswith("mirror ")
    r = run("plugins")  # from the metadata: nothing imported
    lines = {tuple(line.split()[:4]) for line in r.stdout.splitlines()}
    assert ("replay", "perception", "0.1.0", "available") in lines
    assert ("baxter", "executor", "0.1.0", "available") in lines
    assert any(line.startswith("replay") and "skipped" in line and "duplicate" in line for line in r.stdout.splitlines())
    r = run("plugins", "--check")
    lines = {tuple(line.split()[:4]) for line in r.stdout.splitlines()}
    assert ("replay", "perception", "0.1.0", "loaded") in lines
    assert ("log", "executor", "0.1.0", "loaded") in lines
    assert any(line.startswith("countdown_broken") and "skipped" in line and "frobnicate" in line
               for line in r.stdout.splitlines())


def test_observe_prints_jsonl(tmp_path):
    path = tmp_path / "s.txt"
    path.write_text("LeftHand Grasp Knife\nKnife Cut Eggplant\n")
    r = run("observe", "replay", str(path))
    assert r.returncode == 0
    records = [json.loads(line) for line in r.stdout.splitlines()]
    assert [x["action"] for x in records] == ["Grasp", "Cut"]


def test_observe_bad_input_exits_2_without_traceback(tmp_path):
    path = tmp_path / "s.txt"
    path.write_text("LeftHand Grasp Knife\nLeftHand Grasp\n")
    r = run("observe", "replay", str(path))
    assert r.returncode == 2 and r.stdout == ""
    assert "s.txt:2" in r.stderr and "Traceback" not in r.stderr
    r = run("--verbose", "observe", "replay", str(path))
    assert r.returncode == 2 and "Traceback" in r.stderr


def test_plugin_crash_mid_stream_is_reported():
    r = run("observe", "countdown", "x", "-o", "n=5", "-o", "fail_at=2")
    assert r.returncode == 2 and r.stdout == "" and "after 2 observations" in r.stderr
    r = run("observe", "countdown", "x", "-o", "n=5", "-o", "fail_at=2", "--partial")
    assert r.returncode == 2 and len(r.stdout.splitlines()) == 2


def test_execute_exit_codes(tmp_path):
    r = run("execute", "log", "--commands", "Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu)", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["success"] is True
    r = run("execute", "flaky", "--commands", "Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu)", "--json")
    assert r.returncode == 1 and json.loads(r.stdout)["commands"][1]["success"] is False
    r = run("execute", "log", "--commands", "Grasp_Zz(LeftHand, Knife)")
    assert r.returncode == 2 and r.stdout == ""
    r = run("execute", "nosuch", "--commands", "Cut(Knife, Tofu)")
    assert r.returncode == 2 and "no executor plugin named 'nosuch'" in r.stderr


def test_execute_plan_file_given_as_executor(tmp_path):
    """``mirror execute plan.json`` (the executor left out): the file is named, not "give a plan"."""
    plan = tmp_path / "p.json"
    plan.write_text('{"commands": ["Grasp_PoS(LeftHand, knife)", "Cut(knife, tomato)"]}')
    r = run("execute", str(plan))
    assert r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
    assert "is a file, not an executor" in r.stderr and f"mirror execute EXECUTOR {plan}" in r.stderr
    assert "log" in r.stderr


def test_unknown_subcommand_exits_2():
    r = run("frobnicate")
    assert r.returncode == 2 and "Traceback" not in r.stderr
