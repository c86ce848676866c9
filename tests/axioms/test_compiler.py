"""The λ → ASP compiler, the lexicon's actions and user axioms in both notations."""
import pytest

from reasoner.axioms import Domain, World, compile_action, compile_axiom, compile_goal, read_axioms
from reasoner.axioms.asp import check_program
from reasoner.errors import InconsistencyError, ReasoningError

SEED = "corpora/maniac/seed.ccg"


@pytest.mark.parametrize("meaning", [r"\y.\x.(take_down(x,y) -> -connected(x,y) & moved(x))",
                                     r"\y.\x.take_down(x,y) -> -connected(x,y) & moved(x)"])
def test_action_schema_in_either_precedence(meaning):
    a = compile_action(meaning, "Take_down")
    assert (a.name, a.params) == ("take_down", ("X", "Y"))
    assert [str(x) for x in a.adds] == ["moved(X)"] and [str(x) for x in a.dels] == ["connected(X,Y)"]
    asp = a.asp()
    assert "tool(take_down(X,Y),X)" in asp and "schema_effect(take_down(X,Y),del,connected(X,Y))" in asp
    check_program(asp)


def test_action_argument_order_follows_the_predicate():
    a = compile_action(r"\x.\y.(put_on_top(y,x) -> on_top(y,x))")
    assert a.params == ("Y", "X") and str(a.adds[0]) == "on_top(Y,X)"
    assert compile_action(r"\y.\x.stir(x,y)").adds == ()


@pytest.mark.parametrize("bad, why", [
    (r"\y.\x.(cut(x,knife) -> divided(y))", "each λ-bound variable"),
    (r"\y.\x.(cut(x,y) -> divided(z))", "does not bind"),
    (r"\y.\x.((cut(x,y) & slice(x,y)) -> divided(y))", "not an action atom"),
    (r"\y.\x.(cut(x,y) -> (divided(y) | gone(y)))", "not a literal"),
    (r"\y.\x.(cut(x,y) -> x = y)", "(in)equality"),
])
def test_bad_action_meanings_name_the_subterm(bad, why):
    with pytest.raises(ReasoningError, match=why.replace("(", r"\(").replace(")", r"\)")):
        compile_action(bad)


def test_axiom_fragment():
    r = compile_axiom("all x y z.(contained(y,x) & on_top(z,y) -> on_top(z,x))", "A1")
    assert 'derive("A1",on_top(Z,X),(contained(Y,X),on_top(Z,Y)),t)' in r.asp()
    r = compile_axiom("all x y.(divided(x) & contained(x,y) & x != y & -eaten(y) -> divided(y) & -whole(y))", "cut_through")
    asp = r.asp()
    assert "X != Y" in asp and "not holds(eaten(Y),t)" in asp
    assert 'violation("cut_through",whole(Y),t)' in asp
    check_program("#program state(t).\n" + asp)
    assert compile_axiom("all x.((exists y.contained(y,x)) -> hidden(x))", "h").heads[0].args == ("X",)


@pytest.mark.parametrize("bad, why", [
    ("all x.(pot(x) -> hot(x) | cold(x))", "disjunctive"),
    ("all x y.(pot(x) -> hot(y))", "unsafe"),
    ("all x y.(pot(x) & -hot(y) -> cold(x))", "unsafe"),
    ("all x.(pot(x) -> exists y.lid(y))", "quantified"),
    ("all x.(pot(x) -> hot(f(x)))", "not a constant or a variable"),
    ("all x.(pot(x) <-> hot(x))", "both directions"),
    ("all x.(Pot(x) -> hot(x))", "ASP"),
])
def test_unsupported_axioms_are_refused(bad, why):
    with pytest.raises(ReasoningError, match=why):
        compile_axiom(bad, "bad")


def test_goals_compile_to_dnf():
    text = compile_goal("divided(cucumber) & (on_top(cucumber,plate) | -moved(x) & on_top(x,plate))")
    assert text.count("goal(t) :-") == 2 and "not holds(moved(X),t)" in text
    with pytest.raises(ReasoningError, match="binds"):
        compile_goal("-moved(x)")


def test_lexicon_actions():
    from reasoner.ccg import Lexicon
    d = Domain.from_lexicon(Lexicon.load(SEED))
    names = {a.name for a in d.actions}
    assert {"cut", "cutting", "chop", "take_down", "put_on_top", "hiding", "hide", "uncover", "stir"} <= names
    assert "before" not in names and "spoon" not in names  # connectives and nouns are no actions
    assert [str(x) for x in d.action("uncover").adds] == ["appear(Y)", "moved(X)"]


def test_user_axioms_in_logic_notation(tmp_path):
    f = tmp_path / "kitchen.axioms"
    f.write_text("# more common sense\nwet: all x y.(contained(x,y) & water(x) -> wet(y))\n"
                 "all x.(divided(x) & glass(x) -> -usable(x))\n")
    d = Domain().with_axioms(f)
    w = World.from_semantics(["fill(jug,water) -> water(jug)", "hiding(jug,sponge) -> contained(jug,sponge)"], domain=d)
    assert {h.fact: h.axiom for h in w.final.hidden}["wet(sponge)"] == "wet"
    with pytest.raises(InconsistencyError, match="kitchen:3"):
        World.from_semantics(["make(vase,usable) -> usable(vase) & glass(vase)", "cut(saw,vase) -> divided(vase)"], domain=d)


def test_user_axioms_in_asp(tmp_path):
    f = tmp_path / "extra.lp"
    f.write_text('#program state(t).\nderive("warm",warm(X),(on_top(X,Y),hot(Y)),t) :- holds(on_top(X,Y),t), holds(hot(Y),t).\n')
    d = Domain().with_axioms(f)
    w = World.from_semantics(["heat(stove,pan) -> hot(pan)", "put_on_top(pot,pan) -> on_top(pot,pan)"], domain=d)
    assert {h.fact: h.because for h in w.final.hidden}["warm(pot)"] == ("on_top(pot,pan)", "hot(pan)")
    bad = tmp_path / "bad.lp"
    bad.write_text("derive(x :- .\n")
    with pytest.raises(ReasoningError, match="bad.lp"):
        Domain().with_axioms(bad)
    worse = tmp_path / "worse.axioms"
    worse.write_text("ok: all x.(pot(x) -> hot(x))\nbroken: all x.(pot(x) -> hot(x) | cold(x))\n")
    with pytest.raises(ReasoningError, match="worse.axioms:2"):
        Domain().with_axioms(worse)


def test_read_axioms_names_lines():
    rules = read_axioms("a5: all x.(on_top(x,table) -> supported(x))\n\n% comment\nall x.(hot(x) -> warm(x))", "my.ax")
    assert [r.name for r in rules] == ["a5", "my:4"]
