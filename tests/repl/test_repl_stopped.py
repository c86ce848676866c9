"""SIGTERM/SIGHUP (``cli.Stopped``, a KeyboardInterrupt) end the REPL: Ctrl-C interrupts only the
command it came in, but a stop from outside (``timeout``, a closed terminal) is not swallowed as
'(interrupted: ...)' with the REPL going on."""
import contextlib
import io
import signal
from pathlib import Path

import pytest

from reasoner.cli import Stopped
from reasoner.repl import Session

SEED = str(Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg")


@pytest.mark.parametrize("where", ["command", "prompt"])
def test_a_stop_ends_the_interactive_repl(where, tmp_path, monkeypatch):
    from prompt_toolkit.application import create_app_session
    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput
    from prompt_toolkit.shortcuts import PromptSession

    from reasoner import repl
    monkeypatch.setattr(repl, "HISTORY", tmp_path / "history")
    session = Session.start(SEED)
    if where == "command":
        def stopped(self, line):
            raise Stopped(signal.SIGTERM)
        monkeypatch.setattr(Session, "run", stopped)
    else:
        def stopped(self, *args, **kw):
            raise Stopped(signal.SIGHUP)
        monkeypatch.setattr(PromptSession, "prompt", stopped)
    out = io.StringIO()
    with create_pipe_input() as keys, create_app_session(input=keys, output=DummyOutput()), \
            contextlib.redirect_stdout(out):
        keys.send_text("normalize (\\x.f(x))(a)\r")
        keys.send_text("normalize (\\x.g(x))(b)\r")
        with pytest.raises(Stopped):
            repl.interactive(session)
    assert "(interrupted" not in out.getvalue() and "(cancelled)" not in out.getvalue()
    assert "g(b)" not in out.getvalue()


def test_the_repl_plan_error_names_the_repls_own_way_to_declare_an_object():
    """The check is mirror plan's (axioms.diagnose.check_goal_objects); its advice was '--objects',
    a flag the REPL has not got."""
    from reasoner.errors import MirrorError
    session = Session.start(SEED)
    with pytest.raises(MirrorError) as err:
        session.run("plan divided(tomatoo) with knife,tomato")
    assert "tomatoo (did you mean tomato?)" in str(err.value)
    assert "'plan GOAL with OBJECT,...'" in str(err.value) and "--objects" not in str(err.value)
