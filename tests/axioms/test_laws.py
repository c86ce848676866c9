"""One table of what the axioms make true and from what (issue 22): read from the axiom programs
themselves (reasoner.axioms.domain.program_laws), used by relevance (planner), the goal checks
(diagnose) and the explanation by kinds (affordances)."""
from reasoner.axioms import Domain, plan
from reasoner.axioms.affordances import explain_unreachable
from reasoner.axioms.asp import encoding
from reasoner.axioms.compiler import ground_atom
from reasoner.axioms.diagnose import producers, vocabulary
from reasoner.axioms.domain import derivable, program_laws
from reasoner.axioms.planner import planning_actions, relevant_actions
from reasoner.ccg import Lexicon

# What each rule of the shipped files says, written out by hand from the .lp text:
# (does, kind, name, head, arity, needs, triggers)
THESIS = {
    ("aux", "base", "transitive_containment", "transitive_containment/0", 0, (), ()),
    ("derive", "static", "A1", "on_top", 2, ("contained", "on_top"), ()),
    ("derive", "static", "A2", "contained", 2, ("contained",), ()),
    ("derive", "static", "A4", "on_top", 2, ("contained", "on_top"), ()),
    ("add", "causal", "A3", "divided", 1, ("contained", "divided"), (("add", "divided"),)),
}
COMMONSENSE = {
    ("derive", "static", "on_top_connects", "connected", 2, ("on_top",), ()),
    ("forbid", "static", "contained is irreflexive", "contained", 2, ("contained",), ()),
    ("forbid", "static", "on_top is irreflexive", "on_top", 2, ("on_top",), ()),
    ("aux", "static", "inside", "inside/3", 3, ("contained",), ()),
    ("aux", "static", "inside", "inside/3", 3, ("contained", "inside/3"), ()),
    ("forbid", "static", "contained is acyclic", "contained", 2, ("contained", "inside/3"), ()),
    ("aux", "static", "above", "above/3", 3, ("on_top",), ()),
    ("aux", "static", "above", "above/3", 3, ("above/3", "on_top"), ()),
    ("forbid", "static", "on_top is acyclic", "on_top", 2, ("above/3", "on_top"), ()),
    ("del", "causal", "disconnect_ends_on_top", "on_top", 2, ("connected", "on_top"), (("del", "connected"),)),
    ("add", "causal", "content_moves_with_container", "moved", 1, ("contained", "moved"), (("add", "moved"),)),
    ("del", "causal", "move_ends_support", "on_top", 2, ("moved", "on_top"), (("add", "moved"),)),
    ("del", "causal", "move_ends_support", "contained", 2, ("contained", "moved"), (("add", "moved"),)),
}


def _table(laws):
    return {(law.does, law.kind, law.name, law.head, law.arity, tuple(sorted(law.needs)),
             tuple(sorted(law.triggers))) for law in laws if law.head != "axiom/2"}


def test_the_table_says_what_each_shipped_rule_says():
    for name, expected in (("thesis.lp", THESIS), ("commonsense.lp", COMMONSENSE)):
        laws = program_laws(encoding(name), name)
        assert laws is not None and _table(laws) == expected, name
        assert all(law.source == name and law.line > 0 for law in laws)
    # every axiom the files declare (axiom(Name,Kind)) has its rules in the table, of its kind
    laws = Domain().dependencies()
    for name, kind in Domain().laws():
        assert {law.kind for law in laws if law.name == name and law.does != "aux"} == {kind}, name
    # the not-negated literal is a need, the negated one only read
    inside = next(law for law in program_laws(encoding("commonsense.lp"), "commonsense.lp")
                  if law.head == "inside/3" and len(law.needs) == 1)
    assert inside.reads == {"contained", "transitive_containment/0"}
    assert Domain().dependencies() == program_laws(encoding("thesis.lp"), "thesis.lp") + \
        program_laws(encoding("commonsense.lp"), "commonsense.lp")
    assert Domain(thesis=False, commonsense=False).dependencies() == ()


def test_user_axioms_enter_the_table(tmp_path):
    logic = tmp_path / "ax.txt"
    logic.write_text("causal soaked when wet(y): contained(x,y) & wet(y) -> wet(x)\n")
    lp = tmp_path / "ax.lp"
    lp.write_text('#program state(t).\nderive("warm",warm(X),(cooked(X),),t) :- holds(cooked(X),t).\n'
                  'cold(X,t) :- holds(frozen(X),t).\n'
                  'violation("cold",warm(X),t) :- holds(warm(X),t), cold(X,t).\n')
    d = Domain().with_axioms(logic, lp)
    table = _table(d.dependencies())
    assert ("add", "causal", "soaked", "wet", 1, ("contained", "wet"), (("add", "wet"),)) in table
    assert ("derive", "static", "warm", "warm", 1, ("cooked",), ()) in table
    assert ("forbid", "static", "cold", "warm", 1, ("cold/2", "warm"), ()) in table
    assert derivable(d.dependencies(), {"cooked": {1}})["warm"] == {1}
    assert "frozen" in vocabulary(d)


def test_unanalysable_user_asp_gives_no_table(tmp_path):
    for text in ("#program state(t).\nholds(F,t) :- p(F,t-1).\n",                    # a fluent through a variable
                 "#program base.\nact(wave(X)) :- object(X).\n",                     # a new action
                 "#program state(t).\n{ derive(\"x\",x(X),(),t) } :- object(X).\n"):  # a choice
        lp = tmp_path / "u.lp"
        lp.write_text(text)
        assert Domain().with_axioms(lp).dependencies() is None, text


LEXICON = r"""type N : e
type NP : e
type AP : t
kind container
kind food
kind utensil
kind spoon : utensil
kind bowl : container
kind tomato : food
argkinds push : thing container
push := (AP\NP)/NP : \y.\x.push(x,y) -> moved(y)
bowl := N : bowl
tomato := N : tomato
spoon := N : spoon
"""


def test_moved_through_a_container_is_not_called_unreachable():
    """Regression: the planner's copy of the common sense lacked content_moves_with_container
    (moved <- contained, moved), so a push that needs a container was said to be unable to move
    the tomato the bowl holds."""
    d = Domain.from_lexicon(Lexicon.from_text(LEXICON, source="k.ccg"))
    schemas = planning_actions(d)
    init = [ground_atom("contained(bowl,tomato)")]
    assert explain_unreachable(d, schemas, ["bowl", "tomato", "spoon"], "moved(tomato)", init) is None
    assert relevant_actions(d, schemas, {"moved"}) == schemas
    r = plan(d, "moved(tomato)", init=["contained(bowl,tomato)"], objects=["spoon"], optimal=True)
    assert r.actions[0][-1] == "push(spoon,bowl)"
    # with no container present the kinds are the reason
    why = explain_unreachable(d, schemas, ["tomato", "spoon"], "moved(tomato)")
    assert why.startswith("nothing here can push tomato: tomato is")
    assert producers(d, schemas)["moved"] == {1}


def test_commuting_kinds_come_from_the_causal_laws(kitchen):
    """A step's actions commute unless one triggers a causal law reading what the other adds:
    A3 (divided) and content_moves_with_container (moved) read containment, so cut and push do
    not share a step with hide (which adds contained); cut and push commute."""
    from reasoner.axioms.planner import _commuting
    pairs = {tuple(x[len("commuting("):-2].split(",")) for x in _commuting(kitchen, planning_actions(kitchen))
             if x.startswith("commuting(")}
    assert ("cut", "push") in pairs and ("push", "cut") in pairs and ("cut", "cut") in pairs
    for a in ("cut", "push", "put_on_top", "hide", "uncover"):   # each adds divided or moved
        assert (a, "hide") not in pairs and ("hide", a) not in pairs
    assert ("stir", "hide") in pairs   # stir adds nothing a causal law reads or is triggered by
    assert not any("take_down" in p for p in pairs)   # it deletes: never declared
