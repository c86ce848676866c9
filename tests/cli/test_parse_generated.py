"""``mirror parse`` tells of a word no written entry supplied (a generator of the lexicon made
it: a misspelt 'cutt' parses with P=1), on stderr, from the code the REPL's note comes from
(was: nothing, where the REPL noted it)."""
import io
from pathlib import Path

from reasoner.cli import main

ROOT = Path(__file__).resolve().parents[2]
SEED = str(ROOT / "corpora" / "maniac" / "seed.ccg")
NOTE = ("'cutt' has no entry: generator /[A-Za-z][A-Za-z_][A-Za-z0-9_]*/ supplied "
        "(AP\\NP)/NP : \\y x.cutt(x,y) (a misspelling?)")


def test_a_generated_word_is_a_warning_of_the_parse(capsys):
    assert main(["parse", "--lexicon", SEED, "--no-derivation", "knife cutt cucumber"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("1. cutt(knife,cucumber)")
    assert err == f"mirror: warning: {NOTE}\n"
    assert main(["parse", "--lexicon", SEED, "--no-derivation", "knife cut cucumber"]) == 0
    assert capsys.readouterr().err == ""


def test_stdin_lines_name_their_line_and_each_word_is_told_once(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO("knife cut cucumber\nknife cutt cucumber\n"))
    assert main(["parse", "--lexicon", SEED, "--no-derivation", "-k", "3"]) == 0
    assert capsys.readouterr().err == f"mirror: warning: <stdin>:2: {NOTE}\n"


def test_the_repl_note_is_the_same_text():
    from reasoner.repl import Session
    out = Session.start(SEED).run("parse knife cutt cucumber")
    assert f"note: {NOTE[:-1]} 'lexicon' lists the words)" in out
