"""A REPL script's errors name the script's line and column (issue 23, round 7 walkthrough):
'error in command 3' counted commands, and '<repl>:1:4' was the column in the command's
argument ('type NP : e': the ':' is column 9 of the line, not 4)."""
import subprocess
import sys
from pathlib import Path

import pytest

from reasoner.repl import Session, run_script

ROOT = Path(__file__).resolve().parents[2]
SEED = str(ROOT / "corpora" / "maniac" / "seed.ccg")


@pytest.fixture(scope="module")
def session():
    return Session.start(SEED)


def _error(session, script, capsys, source="<stdin>"):
    out = []

    class Out:
        def write(self, text):
            out.append(text)
    assert run_script(session, script.splitlines(keepends=True), out=Out(), source=source) == 2
    return capsys.readouterr().err


def test_an_argument_error_is_at_its_column_in_the_script_line(session, capsys):
    err = _error(session, "normalize a\n\ntype NP : e\n", capsys)
    first = ("mirror repl: error: <stdin>:3:9: unknown operator ':': expected a name or one of "
             "( ) , . \\ - & | -> <-> = != all exists (or λ ¬ ∧ ∨ → ↔ ∀ ∃ ≠)")
    assert err.splitlines() == [first, "  type NP : e", "          ^"]


def test_an_error_without_a_column_names_the_script_line(session, capsys):
    script = "Peel := (AP\\NP)/NP : \\y.\\x.peel(x,y) -> peeled(y)\npeeler := N : peeler\nweight Peel 2 1.0\n"
    err = _error(session, script, capsys, source="s.repl")
    assert err == "mirror repl: error: s.repl:3: entry number 2 out of range 1..1\n"
    session.run("undo")
    session.run("undo")


def test_a_files_own_location_is_kept_after_the_script_line(session, capsys, tmp_path):
    err = _error(session, f"load {tmp_path / 'none.ccg'}\n", capsys)
    assert err == f"mirror repl: error: <stdin>:1: {tmp_path / 'none.ccg'}: no such file\n"


def test_a_command_over_continued_lines_names_its_first_line(session, capsys):
    err = _error(session, "normalize a\nnormalize (\\x.f(x)\n)(a b\n\n", capsys)
    assert err.startswith("mirror repl: error: <stdin>:2: unexpected 'b'")


def test_piped_from_the_command_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", SEED], input="normalize a\ntype NP : e\n",
                       capture_output=True, text=True, check=False, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.startswith("mirror repl: error: <stdin>:2:9: unknown operator ':'")
