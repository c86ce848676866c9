"""Errors a planner user needs (issue 22 §6): a goal fluent nothing produces, a goal over objects
no lexicon knows, an .lp file that contributes nothing, a time limit with its horizon, and
mirror deduce --init."""
import json
import warnings
from pathlib import Path

import pytest

from reasoner.axioms import Domain, plan
from reasoner.axioms import cli as axioms_cli
from reasoner.axioms.diagnose import lp_warnings
from reasoner.axioms.domain import ReasoningWarning
from reasoner.cli import WARNING_PREFIX, main, warning_line
from reasoner.errors import PlanningError, ReasoningError

SEED = "corpora/maniac/seed.ccg"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ----------------------------------------------------------------- goal fluents

def test_a_misspelt_goal_fluent_is_named_with_a_suggestion(kitchen):
    with pytest.raises(ReasoningError, match=r"'ontop' .*produced by no action or axiom.*did you mean on_top\?"):
        plan(kitchen, "ontop(cup,bowl)", objects=["knife"])
    with pytest.raises(ReasoningError, match=r"'dividd'.*did you mean divided\?"):
        plan(kitchen, "divided(cup) & -dividd(bowl)")       # a negated misspelling too


def test_a_goal_fluent_with_the_wrong_number_of_arguments(kitchen):
    with pytest.raises(ReasoningError, match=r"on_top takes 2 arguments in the domain, not 1"):
        plan(kitchen, "on_top(cup)")


def test_a_goal_fluent_only_left_out_actions_produce(kitchen):
    with pytest.raises(ReasoningError, match=r"'contained'.*leave out hide"):
        plan(kitchen, "contained(box,ball)", objects=["knife"], actions=["cut"])
    # ... unless it holds initially, or an axiom produces it
    assert plan(kitchen, "contained(box,ball)", init=["contained(box,ball)"], actions=["cut"]).steps == 0
    assert plan(kitchen, "connected(cup,bowl)", actions=["put_on_top"]).steps == 2   # on_top_connects


def test_a_fluent_mentioned_only_by_a_user_axiom_is_known(kitchen):
    from dataclasses import replace

    from reasoner.axioms import read_axioms
    d = replace(kitchen, axioms=tuple(read_axioms("juice: all x y.(divided(y) & on_top(y,x) -> dirty(x))")))
    r = plan(d, "dirty(plate)", objects=["knife", "tomato"], actions=["cut", "put_on_top"], time_limit=60)
    assert r.steps >= 3


def test_the_cli_answers_a_misspelt_fluent_with_exit_2(capsys):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--objects", "knife,cup,bowl", "--goal", "ontop(cup,bowl)", "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "did you mean on_top?" in err


# ----------------------------------------------------------------- objects

def test_a_goal_over_an_object_no_lexicon_knows_is_one_error(capsys):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--objects", "knife", "--goal",
                         "divided(tomatoe) & on_top(tomatoe,plaet)")
    assert code == 2 and out == ""
    assert "plaet (did you mean plate?)" in err and "tomatoe (did you mean tomato?)" in err
    assert "--objects" in err and err.count("\n") == 1


def test_a_declared_object_the_lexicon_does_not_know_is_planned_with_a_warning(capsys):
    # not bad input (exit 2): planned with (whether a plan exists is the kinds' business)
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--objects", "knife,gizmo", "--goal", "divided(gizmo)", "--json")
    assert code in (0, 1) and "plan" in json.loads(out)
    assert "warning: object 'gizmo' (--objects) is not in the lexicon" in err
    want = warning_line(f"object 'gizmo' (--objects) is not in the lexicon {SEED}; planned as a plain object")
    assert err.splitlines(keepends=True)[0] == want
    # the prefix has one home, warning_line: the module never writes it itself
    assert WARNING_PREFIX not in Path(axioms_cli.__file__).read_text(encoding="utf-8")
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--init", "on_top(gizmo,plate)", "--goal",
                         "on_top(gizmo,plate)", "--json")
    assert code == 0 and json.loads(out)["steps"] == 0 and "warning" not in err   # declared by an initial fact


# ----------------------------------------------------------------- .lp files

def test_lp_rules_over_states_in_the_base_part_are_reported():
    text = "% no part\n:- holds(on_top(X,Y),T), holds(on_top(Y,X),T).\n"
    (msg,) = lp_warnings(text, "k.lp")
    assert msg.startswith("k.lp:2: ':- holds(on_top(X,Y),T)") and "#program state(t)." in msg


def test_lp_parts_never_grounded_and_empty_files_are_reported():
    assert lp_warnings("#program stat(t).\n:- holds(on_top(X,cup),t).\n", "k.lp") == [
        ("k.lp:1: part '#program stat(t).' is never grounded by the reasoner (its parts are base, state(t), "
         "step(t), plan(t), check(t)); did you mean state?")]
    assert "parts are" in lp_warnings("#program state.\nfoo.\n", "k.lp")[0]
    assert lp_warnings("% only a comment\n", "e.lp") == ["e.lp: contributes nothing: it has no rules or facts"]
    assert lp_warnings("#program state(t).\n:- holds(on_top(X,cup),t).\n", "ok.lp") == []
    assert lp_warnings("#program base.\nheavy(anvil).\n", "ok.lp") == []


def test_an_lp_file_that_contributes_nothing_warns_and_is_still_used(tmp_path, capsys):
    lp = tmp_path / "k.lp"
    lp.write_text(":- holds(on_top(X,Y),T), holds(on_top(Y,X),T).\n")
    with pytest.warns(ReasoningWarning, match=r"k\.lp:1: .*contributes nothing"):
        d = Domain().with_axioms(lp)
    assert len(d.asp) == 1
    good = tmp_path / "g.lp"
    good.write_text("#program state(t).\nviolation(\"no cup on the bowl\",on_top(cup,bowl),t) :- holds(on_top(cup,bowl),t).\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Domain().with_axioms(good)


# ----------------------------------------------------------------- time limit

def test_a_time_limit_says_the_horizon_it_reached(kitchen):
    goal = " & ".join(f"on_top(thing{i},thing{i + 1})" for i in range(1, 7)) + " & divided(thing9)"
    with pytest.raises(PlanningError, match=r"no plan within 0\.2 s \(.*horizon \d+"):
        plan(kitchen, goal, time_limit=0.2, optimal=True)


# ----------------------------------------------------------------- deduce --init

def test_deduce_init_inline_and_from_a_file(tmp_path, capsys):
    ep = tmp_path / "cut.txt"
    ep.write_text("cut(knife,bread) -> divided(bread)\n")
    code, out, _ = run(capsys, "deduce", str(ep), "--init", "contained(bread,meat) & on_top(bread,plate)", "--json")
    data = json.loads(out)
    assert code == 0 and "divided(meat)" in data["final"] and "on_top(meat,plate)" in data["final"]
    assert {h["fact"]: h["axiom"] for h in data["hidden"]}["divided(meat)"] == "A3"
    facts = tmp_path / "init.facts"
    facts.write_text("contained(bread,meat)\n")
    code, out, _ = run(capsys, "deduce", str(ep), "--init", str(facts))
    assert code == 0 and "initial" in out and "fired at step 1" in out
    code, out, _ = run(capsys, "deduce", str(ep))
    assert "divided(meat)" not in out


def test_deduce_init_from_an_episode_and_bad_init(tmp_path, capsys):
    first = tmp_path / "first.txt"
    first.write_text("hiding(bread,meat) -> contained(bread,meat)\n")
    ep = tmp_path / "cut.txt"
    ep.write_text("cut(knife,bread) -> divided(bread)\n")
    code, out, _ = run(capsys, "deduce", str(ep), "--init", str(first), "--json")
    assert code == 0 and "divided(meat)" in json.loads(out)["final"]
    code, out, err = run(capsys, "deduce", str(ep), "--init", "contained(bread,")
    assert code == 2 and out == ""
    code, out, err = run(capsys, "deduce", str(ep), "--init", "contained(bread,meat) & contained(meat,bread)")
    assert code == 2 and "inconsistent" in err and out == ""


def test_a_lexicon_naming_no_objects_is_not_checked_against(tmp_path, capsys):
    lex = tmp_path / "actions.ccg"
    lex.write_text("cut := (AP\\NP)/NP : \\y.\\x.cut(x,y) -> divided(y)\n")
    code, out, err = run(capsys, "plan", "--lexicon", str(lex), "--objects", "knife", "--goal", "divided(cucumber)", "--json")
    assert code == 0 and json.loads(out)["steps"] == 2 and "warning" not in err


# ----------------------------------------------------------------- kind clashes in a goal

def test_a_goal_with_its_arguments_swapped_names_the_kind_clash_and_the_swap(capsys):
    code, out, err = run(capsys, "plan", "--objects", "knife,cucumber,bowl", "--goal", "contained(cucumber,bowl)")
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1
    assert "no plan of at most 30 steps reaches contained(cucumber,bowl)" in err
    assert "cucumber is a food, not a container" in err and "did you mean contained(bowl,cucumber)?" in err
    code, out, _ = run(capsys, "plan", "--objects", "knife,cucumber,bowl", "--goal", "contained(bowl,cucumber)")
    assert code == 0 and "Hide(bowl, cucumber)" in out


def test_mind_plan_says_the_same():
    from reasoner import Mind
    with pytest.raises(PlanningError, match=r"cucumber is a food, not a container; did you mean contained\(bowl,cucumber\)\?"):
        Mind().plan("contained(cucumber,bowl)", objects=["knife", "cucumber", "bowl"])


def test_a_swap_that_is_no_better_is_not_suggested(capsys):
    # two foods: neither order is well-kinded, so the clash is named without a suggestion
    code, _, err = run(capsys, "plan", "--objects", "knife,cucumber,tomato", "--goal", "contained(cucumber,tomato)")
    assert code == 1 and "cucumber is a food, not a container" in err and "did you mean" not in err


# ----------------------------------------------------------------- names that read as variables

def test_a_goal_variable_named_after_a_declared_object_means_that_object(kitchen, capsys):
    r = plan(kitchen, "divided(o5)", objects=["knife", "o5", "cucumber"], actions=["cut"])
    assert r.actions[0][-1].endswith(",o5)") and r.objects == ("cucumber", "knife", "o5")   # o5 itself is cut
    r = plan(kitchen, "on_top(x1,plate) & divided(x1)", objects=["x1", "knife", "plate"], actions=["put_on_top", "cut"])
    assert "put_on_top(x1,plate)" in r.actions[0] and any(a.endswith(",x1)") for a in r.actions[0])
    code, out, _ = run(capsys, "plan", "--objects", "knife,o5", "--goal", "divided(o5)", "--json")
    assert code == 0 and json.loads(out)["commands"][-1] == "Cut(knife, o5)"


def test_any_other_free_goal_variable_is_an_error_pointing_to_exists(kitchen, capsys):
    with pytest.raises(ReasoningError, match=r"'x1' reads as a variable .*write 'exists x1\.…' for any object"):
        plan(kitchen, "divided(x1)", objects=["knife", "cucumber"])
    code, out, err = run(capsys, "plan", "--objects", "knife,cucumber", "--goal", "divided(x1) & divided(cucumber)")
    assert code == 2 and out == "" and "'x1' reads as a variable" in err and len(err.strip().splitlines()) == 1
    # the existential is how "any object" is written, and it still plans over every object
    assert plan(kitchen, "exists x1.divided(x1)", objects=["knife", "cucumber"], actions=["cut"]).steps == 2


@pytest.mark.parametrize("terminal", [False, True])
def test_progress_lines_only_on_a_terminal(capsys, monkeypatch, terminal):
    """`mirror plan` reports horizons on stderr (after 2 s) only when stderr is a terminal:
    piped, stderr is the result's one message whatever the machine's speed (under load the
    search above took past 2 s and its one-line message came after four progress lines)."""
    import reasoner.axioms.cli as plan_cli
    from reasoner.axioms import planner
    seen = []
    real = planner.plan

    def recorded(*args, progress=None, **kwargs):
        seen.append(progress)
        return real(*args, progress=progress, **kwargs)

    monkeypatch.setattr(planner, "plan", recorded)
    monkeypatch.setattr(plan_cli, "is_terminal", lambda stream: terminal)
    code, out, err = run(capsys, "plan", "--objects", "knife,cucumber,bowl", "--goal", "contained(cucumber,bowl)")
    assert code == 1 and out == ""
    assert callable(seen[0]) if terminal else seen[0] is None
    assert err.strip().splitlines()[-1].startswith("mirror: no plan of at most 30 steps")
