"""The lexicon REPL: its commands, the piped (scripted) mode, and a real terminal via tmux."""
import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from reasoner.errors import MirrorError
from reasoner.repl import Session, run_script, _logical_lines

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"


@pytest.fixture
def session():
    return Session.start(str(SEED))


def test_entry_parse_and_undo(session):
    n = len(session.lexicon.entries)
    out = session.run(r"Slice := (AP\NP)/NP : \y.\x.(slice(x,y) -> divided(y)) @ 0.5")
    assert "added" in out and len(session.lexicon.entries) == n + 1
    out = session.run("parse knife slice cucumber")
    assert "slice(knife,cucumber) -> divided(cucumber)" in out and "AP\\NP" in out
    session.run("undo")
    assert len(session.lexicon.entries) == n


def test_bad_entry_leaves_lexicon_unchanged(session):
    before = session.lexicon
    with pytest.raises(MirrorError) as info:
        session.run(r"Bad := (AP\NP)/NP : \y.\x.cut(x,y")
    assert "<repl>:1:" in str(info.value) and "^" in str(info.value)
    with pytest.raises(MirrorError, match="type"):
        session.run(r"Bad := NP : \x.cut(x)")  # an entity category cannot hold a function
    assert session.lexicon is before


def test_logic_commands(session):
    assert session.run(r"normalize (\x.\y.cut(x,y))(knife, cucumber)") == "cut(knife,cucumber)"
    assert session.run(r"type \x.divided(x)").startswith("<")
    assert "F := " in session.run("unify F(knife) ; cut(knife,cucumber)")


def test_lexicon_remove_weight_save_load(session, tmp_path):
    assert "cut :=" in session.run("lexicon ^cut$")
    session.run("weight cut 1 2.5")
    assert "@ 2.5" in session.run("lexicon ^cut$")
    path = tmp_path / "mine.ccg"
    session.run(f"save {path}")
    session.run("remove cut")
    assert session.run("lexicon ^cut$") == "(no entries)"
    session.run(f"load {path}")
    assert "@ 2.5" in session.run("lexicon ^cut$")
    with pytest.raises(MirrorError, match="unknown command"):
        session.run("frobnicate")


def test_observe_deduce_why(session):
    session.run(f"observe {ROOT / 'corpora' / 'sequences' / 'eggplant.txt'}")
    assert "divided(eggplant)" in session.run("deduce")
    assert "observed" in session.run("why divided(eggplant)")
    assert session.run("holds divided(x)") == "x = eggplant"


def test_continuation_lines():
    assert list(_logical_lines(["a := N : \\", "  knife", "b"])) == ["a := N : knife", "b"]
    assert list(_logical_lines(["normalize (\\x.f(x)", ")(a)"])) == ["normalize (\\x.f(x) )(a)"]


def test_piped_script_stops_at_first_error(tmp_path):
    script = "normalize (\\x.f(x))(a)\nfrobnicate\nnormalize b\n"
    r = subprocess.run([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED)],
                       input=script, capture_output=True, text=True)
    assert r.returncode == 2
    assert "f(a)" in r.stdout and "> normalize b" not in r.stdout
    assert "error in command 2" in r.stderr
    ok = subprocess.run([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED)],
                        input="normalize (\\x.f(x))(a)\n", capture_output=True, text=True)
    assert ok.returncode == 0 and "f(a)" in ok.stdout


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed (Debian package tmux)")
def test_interactive_in_a_real_terminal(tmp_path):
    name = f"mirror-{uuid.uuid4().hex[:8]}"
    env = dict(os.environ, MIRROR_HISTORY=str(tmp_path / "history"))
    mirror = [sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED)]
    subprocess.run(["tmux", "new-session", "-d", "-s", name, "-x", "160", "-y", "50",
                    " ".join(mirror)], check=True, env=env)
    try:
        def screen():
            return subprocess.run(["tmux", "capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout

        def wait_for(text, timeout=30):
            end = time.time() + timeout
            while time.time() < end:
                if text in screen():
                    return True
                time.sleep(0.2)
            raise AssertionError(f"{text!r} not on screen:\n{screen()}")

        wait_for("mirror>")
        subprocess.run(["tmux", "send-keys", "-t", name, r"Slice := (AP\NP)/NP : \y.\x.(slice(x,y) -> divided(y))", "Enter"], check=True)
        wait_for("added Slice")
        subprocess.run(["tmux", "send-keys", "-t", name, "parse knife slice cucumber", "Enter"], check=True)
        wait_for("slice(knife,cucumber) -> divided(cucumber)")
        subprocess.run(["tmux", "send-keys", "-t", name, "normalize (\\x.f(x)", "Enter"], check=True)
        wait_for("...>")  # an unclosed parenthesis continues on the next line
        subprocess.run(["tmux", "send-keys", "-t", name, ")(a)", "Enter"], check=True)
        wait_for("f(a)")
        subprocess.run(["tmux", "send-keys", "-t", name, "norm", "Tab"], check=True)
        wait_for("mirror> normalize")  # tab completion of a command
        subprocess.run(["tmux", "send-keys", "-t", name, "C-u", "bogus", "Enter"], check=True)
        wait_for("error: ")
        subprocess.run(["tmux", "send-keys", "-t", name, "C-d"], check=True)
        end = time.time() + 10
        while time.time() < end and (tmp_path / "history").exists() is False:
            time.sleep(0.2)
        assert "parse knife slice cucumber" in (tmp_path / "history").read_text()
    finally:
        subprocess.run(["tmux", "kill-session", "-t", name], capture_output=True)
