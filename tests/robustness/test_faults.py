"""Fault injection: plugins that crash or lie mid-stream, executors failing mid-plan, clingo past its
time limit, SIGKILL during writes, a full disk, and concurrent saves to one lexicon file.

Files are written by ``reasoner.fileio.atomic_write`` (temporary file in the same folder, fsync,
``os.replace``), so a reader sees the old file or the new one, never a mixture: that is the
whole protection for concurrent saves too (last writer wins; no lock is taken)."""
from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from reasoner import plugins as registry
from reasoner.ccg import Lexicon
from reasoner.cli import main
from reasoner.errors import MirrorError, PlanningError
from reasoner.observations import Triplet

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"
PY = sys.executable


def _cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- perception plugins

class _Crashing:
    name = "fault_crashing"
    api_version = 1

    def observe(self, source, **options):
        for i in range(5):
            if i == 3:
                raise RuntimeError("camera unplugged")
            yield Triplet(subject="LeftHand", action="Grasp", patient=f"thing_{i}", start=i, end=i)


class _Malformed:
    name = "fault_malformed"
    api_version = 1

    def observe(self, source, **options):
        yield Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0)
        yield Triplet(subject="Knife", action="Cut", patient="Tofu", start=1, end=1)
        yield {"subject": "Knife", "action": "Cut"}   # not an observation value
        yield Triplet(subject="Knife", action="Cut", patient="Bread", start=2, end=2)


@pytest.fixture()
def fault_plugins():
    registry.register(_Crashing, "perception")
    registry.register(_Malformed, "perception")
    yield


@pytest.mark.parametrize("plugin,kept", [("fault_crashing", 3), ("fault_malformed", 2)])
def test_plugin_fault_partial(plugin, kept, fault_plugins, capsys):
    code, out, err = _cli(["observe", plugin, "x", "--partial"], capsys)
    assert code == 2
    lines = [json.loads(line) for line in out.splitlines()]
    assert len(lines) == kept and all(r["type"] == "triplet" for r in lines)
    assert f"failed after {kept} observations" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("plugin", ["fault_crashing", "fault_malformed"])
def test_plugin_fault_without_partial_prints_nothing(plugin, fault_plugins, capsys):
    code, out, err = _cli(["observe", plugin, "x"], capsys)
    assert code == 2 and out == "" and "failed after" in err


def test_shipped_countdown_plugin_raising_mid_stream(capsys):
    code, out, err = _cli(["observe", "countdown", "x", "--option", "n=6", "--option", "fail_at=4", "--partial"], capsys)
    assert code == 2 and len(out.splitlines()) == 4 and "sensor unplugged" in err


# --------------------------------------------------------------------------- executors

def test_executor_failing_mid_plan(capsys):
    code, out, err = _cli(["execute", "flaky", "--json", "--commands",
                           "Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu); Ungrasp(LeftHand, Knife)"], capsys)
    assert code == 1
    report = json.loads(out)
    done = [(c["command"], c["success"]) for c in report["commands"]]
    assert done[0] == ("Grasp_PoS(LeftHand, Knife)", True)
    assert done[1] == ("Cut(Knife, Tofu)", False) and "not supported" in report["commands"][1]["reason"]
    assert done[2][1] is False   # later commands are not reported as done


@pytest.mark.slow
def test_baxter_failing_mid_plan(capsys):
    """The real executor: grasping an object the scene lacks fails that command with its reason.
    By default baxter still tries the later commands (each on its own merits: here the Ungrasp of
    the knife does not depend on the failed grasp); with ``stop_on_failure`` they are reported
    as not attempted."""
    plan = "Grasp_PoS(LeftHand, Knife); Grasp_PoS(RightHand, Unicorn); Ungrasp(LeftHand, Knife)"
    # the fixed kitchen layout (the default scene now holds whatever objects the plan names)
    code, out, err = _cli(["execute", "baxter", "--scene", "kitchen", "--json", "--commands", plan], capsys)
    results = json.loads(out)["commands"]
    assert code == 1 and [c["success"] for c in results] == [True, False, True]
    assert "unknown object 'Unicorn'" in results[1]["reason"]
    code, out, err = _cli(["execute", "baxter", "--scene", "kitchen", "--json", "--option", "stop_on_failure=true",
                           "--commands", plan], capsys)
    results = json.loads(out)["commands"]
    assert code == 1 and [c["success"] for c in results] == [True, False, False]
    assert "not attempted" in results[2]["reason"]


# --------------------------------------------------------------------------- clingo time limit

def test_planner_time_limit():
    from reasoner.axioms.domain import Domain
    from reasoner.axioms import plan
    domain = Domain.from_lexicon(Lexicon.load(SEED)) if hasattr(Domain, "from_lexicon") else None
    if domain is None:
        pytest.skip("Domain.from_lexicon not available")
    t0 = time.monotonic()
    with pytest.raises(PlanningError, match=r"no plan within 0\.05 s"):
        plan(domain, "divided(cucumber) & divided(tomato) & divided(bread) & divided(onion)",
             objects=["cucumber", "tomato", "bread", "onion", "knife", "plate", "bowl"], time_limit=0.05,
             optimal=True)   # the exact prover (the fast planner solves this one within 0.05 s)
    assert time.monotonic() - t0 < 30   # it gave up instead of searching on


def test_plan_time_limit_cli(capsys):
    code, out, err = _cli(["plan", "--lexicon", str(SEED), "--goal",
                           "divided(cucumber) & divided(tomato) & divided(bread) & divided(onion)",
                           "--objects", "knife,plate,bowl", "--time-limit", "0.01"], capsys)
    assert code == 1 and out == "" and "no plan within 0.01 s" in err   # a failed result, not bad input


# --------------------------------------------------------------------------- SIGKILL during writes

_WRITER = r"""
import sys
from pathlib import Path
sys.path.insert(0, {root!r})
from reasoner.ccg import Lexicon
from reasoner.macfg.treebank import read_treebank, write_treebank
kind, path = sys.argv[1], Path(sys.argv[2])
if kind == "lexicon":
    base = Lexicon.load({seed!r})
    versions = [base.with_entries(*base.entries[:k]) for k in (10, 20, 30)]
    print("ready", flush=True)
    i = 0
    while True:
        versions[i % 3].save(path); i += 1
else:
    bank = read_treebank({bank!r})
    print("ready", flush=True)
    while True:
        write_treebank(path, bank)
"""


def _kill_while_writing(kind: str, path: Path, rounds: int = 8) -> None:
    script = _WRITER.format(root=str(ROOT), seed=str(SEED), bank=str(ROOT / "corpora" / "sequences" / "lab.treebank"))
    for r in range(rounds):
        proc = subprocess.Popen([PY, "-c", script, kind, str(path)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.05 + 0.037 * r)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()


@pytest.mark.slow
def test_sigkill_during_lexicon_save(tmp_path):
    path = tmp_path / "lex.ccg"
    Lexicon.load(SEED).save(path)
    _kill_while_writing("lexicon", path)
    lex = Lexicon.load(path)   # intact and loadable: one complete version
    # a killed writer can leave its hidden temporary file behind, never a partial lex.ccg
    assert all(p.name == "lex.ccg" or (p.name.startswith(".lex.ccg.") and p.name.endswith(".tmp"))
               for p in tmp_path.iterdir())
    assert len(lex.entries) in (10, 20, 30, len(Lexicon.load(SEED).entries))


@pytest.mark.slow
def test_sigkill_during_treebank_write(tmp_path):
    from reasoner.macfg.treebank import read_treebank
    path = tmp_path / "bank.treebank"
    original = read_treebank(ROOT / "corpora" / "sequences" / "lab.treebank")
    path.write_text((ROOT / "corpora" / "sequences" / "lab.treebank").read_text())
    _kill_while_writing("treebank", path)
    assert read_treebank(path) == original


@pytest.mark.slow
def test_sigkill_during_learn(tmp_path):
    out = tmp_path / "learned.ccg"
    Lexicon.load(SEED).save(out)
    before = out.read_text()
    for delay in (1.0, 3.0):
        proc = subprocess.Popen([PY, "-m", "reasoner.cli", "learn", "--seed-lexicon",
                                 str(ROOT / "corpora" / "maniac" / "seed-syntax.ccg"), "-o", str(out),
                                 str(ROOT / "corpora" / "maniac" / "train.jsonl")], cwd=ROOT,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        finished = proc.poll() is not None
        os.kill(proc.pid, signal.SIGKILL) if not finished else None
        proc.wait()
        text = out.read_text()
        Lexicon.load(out)   # loadable either way
        if not finished:
            assert text == before or text.startswith("# CCG lexicon")


# --------------------------------------------------------------------------- full disk

def _writers(tmp_path):
    from reasoner.ccg.training import parse_examples, write_examples
    from reasoner.macfg.treebank import read_treebank, write_treebank
    from reasoner.streams import write_jsonl
    lex = Lexicon.load(SEED)
    bank = read_treebank(ROOT / "corpora" / "sequences" / "lab.treebank")
    examples = parse_examples((ROOT / "corpora" / "maniac" / "train.jsonl").read_text())
    trip = [Triplet(subject="LeftHand", action="Grasp", patient="Knife")] * 200
    return {
        "lexicon": (tmp_path / "a.ccg", lambda p: lex.save(p)),
        "treebank": (tmp_path / "b.treebank", lambda p: write_treebank(p, bank)),
        "jsonl": (tmp_path / "c.jsonl", lambda p: write_jsonl(p, trip)),
        "training": (tmp_path / "d.jsonl", lambda p: write_examples(p, examples)),
    }


@pytest.mark.parametrize("which", ["lexicon", "treebank", "jsonl", "training"])
def test_full_disk_patched_write(which, tmp_path, monkeypatch):
    path, write = _writers(tmp_path)[which]
    path.write_text("old contents\n")

    def no_space(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(os, "fsync", no_space)
    with pytest.raises(MirrorError, match="No space left on device.*previous file is intact"):
        write(path)
    assert path.read_text() == "old contents\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]   # no temporary file left


@pytest.fixture()
def tiny_tmpfs(tmp_path):
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=32k", "tmpfs", str(mnt)],
                                           capture_output=True).returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=False)


@pytest.mark.parametrize("which", ["lexicon", "treebank", "jsonl", "training"])
def test_full_disk_tiny_tmpfs(which, tiny_tmpfs, tmp_path):
    path, write = _writers(tmp_path)[which]
    target = tiny_tmpfs / path.name
    target.write_text("old contents\n")
    fd = os.open(tiny_tmpfs / "filler", os.O_WRONLY | os.O_CREAT)   # fill the file system up
    try:
        while os.write(fd, b"x" * 512):
            pass
    except OSError:
        pass
    finally:
        os.close(fd)
    try:
        write(target)
    except MirrorError as exc:
        assert "No space left on device" in str(exc)
        assert target.read_text() == "old contents\n"
        assert sorted(p.name for p in tiny_tmpfs.iterdir()) == sorted(["filler", path.name])
    else:
        pytest.fail(f"{which}: {target.stat().st_size} bytes fit in the remaining space; enlarge the filler")


# --------------------------------------------------------------------------- concurrent saves

_SAVER = r"""
import sys
sys.path.insert(0, {root!r})
from reasoner.repl import Session
s = Session.start({seed!r})
k = int(sys.argv[1])
s.run(f"w{{k}} := NP : w{{k}}")
for i in range(40):
    s.run("save " + sys.argv[2])
"""


@pytest.mark.slow
def test_concurrent_repl_saves(tmp_path):
    path = tmp_path / "shared.ccg"
    script = _SAVER.format(root=str(ROOT), seed=str(SEED))
    procs = [subprocess.Popen([PY, "-c", script, str(k), str(path)], cwd=tmp_path) for k in range(4)]
    assert [p.wait(timeout=120) for p in procs] == [0, 0, 0, 0]
    lex = Lexicon.load(path)   # one whole lexicon, from exactly one of the writers
    extra = [e.word for e in lex.entries if e.word.startswith("w") and e.word[1:].isdigit()]
    assert len(extra) == 1
    assert len(lex.entries) == len(Lexicon.load(SEED).entries) + 1
    assert [p.name for p in tmp_path.iterdir()] == ["shared.ccg"]
