"""REPL defects a newcomer found (task I): the plan object check shared with ``mirror plan``,
an unclosed '(' in a script named at the script line where it was opened."""
import io

import pytest

from reasoner.errors import MirrorError
from reasoner.repl import run_script


def test_plan_refuses_a_goal_object_the_lexicon_does_not_know(session):
    """As ``mirror plan --goal 'divided(cucumbr)'``: one error naming it, with a suggestion."""
    with pytest.raises(MirrorError, match=r"does not know: tomatoo \(did you mean tomato\?\)"):
        session.run("plan divided(tomatoo) with knife,tomato")


def test_plan_warns_of_a_with_object_the_lexicon_does_not_know(session):
    out = session.run("plan divided(tomato) with knife,spaceship")
    lines = out.splitlines()
    assert lines[0].startswith("warning: object 'spaceship' (with) is not in the lexicon")
    assert "planned as a plain object" in lines[0]
    assert "Cut(knife, tomato)" in out
    assert "warning" not in session.run("plan divided(tomato) with knife,tomato")


def test_script_unclosed_paren_is_named_at_its_line_and_the_next_command_is_not_swallowed(session, capsys):
    out = io.StringIO()
    script = ["observe corpora/sequences/sandwich_stack.txt\n", "why divided(meat\n", "why divided(meet)\n"]
    assert run_script(session, script, out=out, source="s.repl") == 2
    err = capsys.readouterr().err
    assert err.startswith("mirror repl: error: s.repl:2:12: unclosed '(' (line 3 starts a command")
    assert "  why divided(meat\n" in err and "meet" not in err
    assert out.getvalue().startswith("> observe")   # the commands before it ran


def test_script_paren_continuation_still_joins_a_line_that_is_no_command(session):
    out = io.StringIO()
    assert run_script(session, ["normalize (\\x.f(x)\n", ")(a)\n"], out=out) == 0
    assert out.getvalue().splitlines()[-1] == "f(a)"
    # a predicate named like a command, in the rest of a term, is no new command
    assert run_script(session, ["normalize (\\x.f(x)\n", "  & load(x))(a)\n"], out=out) == 0
    assert out.getvalue().splitlines()[-1] == "f(a) & load(a)"
