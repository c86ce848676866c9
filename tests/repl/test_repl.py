"""The lexicon REPL: its commands, the piped (scripted) mode, and a real terminal via tmux."""
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from reasoner.errors import MirrorError
from reasoner.repl import Session, _logical_lines

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"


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
    assert "mirror repl: error: <stdin>:2: unknown command 'frobnicate'" in r.stderr
    ok = subprocess.run([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED)],
                        input="normalize (\\x.f(x))(a)\n", capture_output=True, text=True)
    assert ok.returncode == 0 and "f(a)" in ok.stdout


TMUX = pytest.mark.skipif(shutil.which("tmux") is None,
                          reason="tmux is not installed (Debian package tmux; scripts/setup-system.sh installs it as root)")


class Terminal:
    """The REPL in a real terminal: a tmux server of its own (its own socket, so the REPL gets
    this environment even when another tmux server runs), keys in, screen out."""

    def __init__(self, tmp_path, *args):
        self.socket = f"mirror-{uuid.uuid4().hex[:8]}"
        env = f"MIRROR_HISTORY={tmp_path / 'history'}"
        repl = " ".join([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED), *args])
        # after the REPL ends its exit status stays on the screen
        command = f"env {env} {repl}; echo REPL-EXITED-$?; sleep 60"
        subprocess.run(self._tmux("new-session", "-d", "-s", "repl", "-x", "160", "-y", "50", command),
                       check=True, cwd=ROOT)

    def _tmux(self, *args):
        return ["tmux", "-L", self.socket, *args]

    def screen(self) -> str:
        return subprocess.run(self._tmux("capture-pane", "-p", "-S", "-400", "-t", "repl"),
                              capture_output=True, text=True, check=False).stdout

    def type(self, text: str) -> None:
        subprocess.run(self._tmux("send-keys", "-t", "repl", "-l", text), check=True)

    def keys(self, *keys: str) -> None:
        subprocess.run(self._tmux("send-keys", "-t", "repl", *keys), check=True)

    def line(self, text: str) -> None:
        self.type(text)
        self.keys("Enter")

    def wait_for(self, text: str, count: int = 1, timeout: float = 60) -> str:
        end = time.time() + timeout
        while time.time() < end:
            shown = self.screen()
            if shown.count(text) >= count:
                return shown
            time.sleep(0.2)
        raise AssertionError(f"{text!r} (x{count}) not on screen:\n{self.screen()}")

    def close(self) -> None:
        subprocess.run(self._tmux("kill-server"), capture_output=True, check=False)


@pytest.fixture
def terminal(tmp_path):
    term = Terminal(tmp_path)
    yield term
    term.close()


@pytest.mark.slow
@TMUX
def test_interactive_in_a_real_terminal(terminal, tmp_path):
    terminal.wait_for("mirror>")
    terminal.line(r"Slice := (AP\NP)/NP : \y.\x.(slice(x,y) -> divided(y))")
    terminal.wait_for("added Slice")
    terminal.line("parse knife slice cucumber")
    terminal.wait_for("slice(knife,cucumber) -> divided(cucumber)")
    terminal.line("normalize (\\x.f(x)")
    terminal.wait_for("...>")  # an unclosed parenthesis continues on the next line
    terminal.line(")(a)")
    terminal.wait_for("f(a)")
    terminal.type("norm")
    terminal.keys("Tab")
    terminal.wait_for("mirror> normalize")  # tab completion of a command
    terminal.keys("C-u")
    terminal.line("bogus")
    terminal.wait_for("error: ")
    terminal.keys("C-d")
    terminal.wait_for("quit without saving?")  # Slice was added and not saved
    terminal.line("y")
    terminal.wait_for("REPL-EXITED-0")
    assert "parse knife slice cucumber" in (tmp_path / "history").read_text()


@pytest.mark.slow
@TMUX
def test_terminal_cancel_escape_unsaved_and_paths(terminal, tmp_path):
    """Ctrl-C cancels a line and a multi-line entry (the REPL goes on), an empty line ends an
    unclosed '(' with an error in the notation's words, file paths complete, and Ctrl-D asks
    before dropping unsaved changes (n: stay, y: quit)."""
    folder = tmp_path / "lexicons"
    folder.mkdir()
    (folder / "mine_unique.ccg").write_text("type NP : e\ntype AP : t\nknife := NP : knife\n")
    terminal.wait_for("mirror>")
    # Ctrl-C on a line being typed: cancelled, the REPL still answers
    terminal.type("normalize (\\u.p(u))(zz)")
    terminal.keys("C-c")
    terminal.wait_for("(cancelled)")
    assert "p(zz)" not in terminal.screen().replace("(\\u.p(u))(zz)", "")
    terminal.line("normalize (\\y.g(y))(b)")
    terminal.wait_for("g(b)")
    # Ctrl-C inside a multi-line entry: the whole entry is cancelled
    terminal.line("normalize (\\x.q(x")
    terminal.wait_for("...>")
    terminal.wait_for("an empty line ends it, Ctrl-C cancels it")
    terminal.keys("C-c")
    terminal.wait_for("(cancelled)", count=2)
    terminal.line("normalize (\\y.h(y))(c)")
    terminal.wait_for("h(c)")
    # an unclosed parenthesis and its escape: an empty line ends the entry, the error is readable
    terminal.line("normalize (\\x.k(x")
    terminal.wait_for("...>", count=2)
    terminal.keys("Enter")
    shown = terminal.wait_for("unclosed '('")
    for internal in ("__ANON", "_RPAR", "$END", "_NL", "RPAR"):
        assert internal not in shown, internal
    terminal.line("normalize (\\y.m(y))(d)")   # later commands are not swallowed
    terminal.wait_for("m(d)")
    # a file path completes
    terminal.type(f"load {folder}/mine_un")
    terminal.keys("Tab")
    terminal.wait_for("mine_unique.ccg")
    terminal.keys("Enter")
    terminal.wait_for(f"loaded 1 entries from {folder}/mine_unique.ccg")
    # unsaved changes: Ctrl-D asks; 'n' stays, then 'y' quits
    terminal.line(r"Peel := (AP\NP)/NP : \y.\x.peel(x,y) -> peeled(y)")
    terminal.wait_for("added Peel")
    terminal.keys("C-d")
    terminal.wait_for("unsaved changes (1): added Peel")
    terminal.wait_for("quit without saving? [y/N]")
    terminal.line("n")
    terminal.wait_for("not quitting")
    terminal.line("normalize (\\y.r(y))(e)")   # still running
    terminal.wait_for("r(e)")
    terminal.keys("C-d")
    terminal.wait_for("quit without saving? [y/N]", count=2)
    terminal.line("y")
    terminal.wait_for("REPL-EXITED-0")


@pytest.mark.slow
@TMUX
def test_terminal_quits_at_once_when_saved(terminal, tmp_path):
    terminal.wait_for("mirror>")
    terminal.line(r"Peel := (AP\NP)/NP : \y.\x.peel(x,y) -> peeled(y)")
    terminal.wait_for("added Peel")
    terminal.line(f"save {tmp_path / 'peel.ccg'}")
    terminal.wait_for("as a .ccg lexicon")
    terminal.keys("C-d")
    shown = terminal.wait_for("REPL-EXITED-0")
    assert "quit without saving" not in shown


# ---------------------------------------------------------------------- issue 25: a first hour
def test_new_atomic_category_warns(session):
    out = session.run(r"Peel := (AP\Np)/NP : \y.\x.peel(x,y) -> peeled(y)")
    assert "added Peel" in out
    assert "warning: the atomic category 'Np'" in out and "did you mean NP?" in out
    quiet = session.run(r"Skin := (AP\NP)/NP : \y.\x.skin(x,y) -> peeled(y)")
    assert "warning" not in quiet


def test_a_generated_word_is_noted(session):
    out = session.run("parse knife pel cucumber")
    assert "pel(knife,cucumber)" in out
    assert "note: 'pel' has no entry: generator /" in out
    assert "note:" not in session.run("parse knife cut cucumber")


def test_save_writes_the_format_its_suffix_says(session, tmp_path):
    from reasoner.mind import Mind
    session.run(r"Slice := (AP\NP)/NP : \y.\x.slice(x,y) -> divided(y)")
    assert session.unsaved and "added Slice" in session.unsaved[0]
    out = session.run(f"save {tmp_path / 'x.json'}")
    assert "Mind configuration" in out and not session.unsaved
    mind = Mind.load(tmp_path / "x.json")
    assert mind.lexicon.entries == session.lexicon.entries
    session.run(f"save {tmp_path / 'x.ccg'}")
    assert (tmp_path / "x.ccg").read_text().startswith("# CCG lexicon")
    with pytest.raises(MirrorError, match=r"FILE\.ccg .* or FILE\.json"):
        session.run(f"save {tmp_path / 'x.txt'}")
    assert not (tmp_path / "x.txt").exists()
    session.run("remove Slice")
    session.run(f"load {tmp_path / 'x.json'}")   # a Mind configuration loads its lexicon
    assert "Slice :=" in session.run("lexicon ^Slice$") and not session.unsaved


def test_terms_read_with_the_scope_entries_use(session):
    term = r"\y.\x.peel(x,y) -> peeled(y)"
    assert session.run(f"type {term}").startswith("<")   # one λ-term, as in an entry
    session.run(f"Peel := (AP\\NP)/NP : {term}")
    assert session.run(rf"normalize ({term})(potato)(knife)") == "peel(knife,potato) -> peeled(potato)"


def test_nltk_entry_lines(session):
    out = session.run(r"peeling => (AP\NP)/NP {\y.\x.peel(x,y)}")
    assert "added peeling := (AP\\NP)/NP : \\y x.peel(x,y)" in out
    assert "peel(knife,potato)" in session.run("parse knife peeling potato")
    with pytest.raises(MirrorError) as info:
        session.run(r"peeled => (AP\NP)/NP {\y.\x.peel(x,y}")
    assert str(info.value).startswith("<repl>:1:") and "peeled =>" in str(info.value)
    with pytest.raises(MirrorError, match="unknown command 'x'"):
        session.run("x -> y")   # not an entry: NLTK writes its entries with '=>'


def test_why_says_facts_are_lower_case(session):
    session.run(f"observe {ROOT / 'corpora' / 'sequences' / 'eggplant.txt'}")
    out = session.run("why divided(Eggplant)")
    assert "does not hold" in out and "facts are lower case: divided(eggplant)" in out


def test_observe_typed_triplets(session):
    assert "observed 1 triplets" in session.run("observe knife cut cucumber")
    assert "observed 3 triplets" in session.run("observe LeftHand grasp knife; knife cut tomato")
    state = session.run("deduce")
    assert "divided(cucumber)" in state and "divided(tomato)" in state
    with pytest.raises(MirrorError, match="Subject Action Patient"):
        session.run("observe knife cut")
    assert "observed 3 triplets" in session.run("deduce").replace("final state after 3", "observed 3 triplets")


def test_undo_says_what_it_undid(session):
    session.run(r"Slice := (AP\NP)/NP : \y.\x.slice(x,y) -> divided(y)")
    session.run("weight cut 1 2.5")
    assert session.run("undo").startswith("undid: weight of cut #1 ")
    out = session.run("undo")
    assert out.startswith("undid: added Slice := (AP\\NP)/NP") and "entries)" in out
    assert not session.unsaved
    assert session.run("undo") == "nothing to undo"


def test_an_empty_line_ends_an_unclosed_parenthesis():
    assert list(_logical_lines(["normalize (f(x", "", "normalize b"])) == ["normalize (f(x", "normalize b"]
    assert list(_logical_lines(["a := N : \\", "", "b"])) == ["a := N : ", "b"]


def test_piped_unclosed_parenthesis_is_reported_in_the_notations_words():
    script = "normalize (\\x.f(x)\n\nnormalize b\n"
    r = subprocess.run([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED)],
                       input=script, capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "mirror repl: error: <stdin>:1: " in r.stderr
    assert "unclosed '('" in r.stderr and "__ANON" not in r.stderr and "_RPAR" not in r.stderr
    bad = subprocess.run([sys.executable, "-m", "reasoner.cli", "repl", "--lexicon", str(SEED)],
                         input="Cut := (AP\\NP\n\nparse knife cut cucumber\n", capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "expected one of ')', a slash" in bad.stderr
    assert "RPAR" not in bad.stderr and "SLASH" not in bad.stderr and "> parse" not in bad.stdout


def test_path_completion(session, tmp_path):
    from prompt_toolkit.completion import CompleteEvent
    from prompt_toolkit.document import Document

    from reasoner.repl import _completer
    (tmp_path / "mine_unique.ccg").write_text("")
    text = f"load {tmp_path}/mine_un"
    found = [c.text for c in _completer(session).get_completions(Document(text, len(text)), CompleteEvent())]
    assert found == ["ique.ccg"]
    text = "norm"
    assert [c.text for c in _completer(session).get_completions(Document(text, len(text)), CompleteEvent())] == ["normalize"]


def test_interactive_keys_without_a_terminal(session, tmp_path, monkeypatch):
    """The interactive loop driven through prompt_toolkit's pipe input (no tmux needed): Ctrl-C
    cancels a line and interrupts a running command, Ctrl-D asks about unsaved changes."""
    import contextlib
    import io

    from prompt_toolkit.application import create_app_session
    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput

    from reasoner import repl
    monkeypatch.setattr(repl, "HISTORY", tmp_path / "history")
    run = Session.run

    def slow(self, line):  # a command interrupted by Ctrl-C while it runs
        if line == "slow":
            raise KeyboardInterrupt
        return run(self, line)
    monkeypatch.setattr(Session, "run", slow)
    out = io.StringIO()
    with create_pipe_input() as keys, create_app_session(input=keys, output=DummyOutput()), \
            contextlib.redirect_stdout(out):
        keys.send_text("normalize (\\u.p(u))(zz)\x03")       # Ctrl-C on a typed line
        keys.send_text("normalize (\\x.q(x\r\x03")           # Ctrl-C in a multi-line entry
        keys.send_text("slow\r")
        keys.send_text("normalize (\\x.f(x))(a)\r")
        keys.send_text("Peel := NP : peel\r")
        keys.send_text("\x04n\r")                           # Ctrl-D, unsaved: stay
        keys.send_text("\x04y\r")                           # Ctrl-D, unsaved: quit
        assert repl.interactive(session) == 0
    shown = out.getvalue()
    assert shown.count("(cancelled)") == 2 and "p(zz)" not in shown
    assert "(interrupted" in shown and "f(a)" in shown
    assert shown.count("unsaved changes (1): added Peel := NP : peel") == 2 and "not quitting" in shown
