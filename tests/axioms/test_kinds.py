"""Affordances (issue 22 §1): the kind hierarchy of the lexicon, WordNet defaults, argument kinds
declared or learned from observations, the planner grounding only well-kinded actions, the
explanation of a goal no well-kinded plan reaches, and bad declarations."""
import json
from dataclasses import replace
from pathlib import Path

import clingo
import pytest

from reasoner.axioms import Domain, plan
from reasoner.axioms.affordances import (
    domain_kinds,
    explain_unreachable,
    kind_facts,
    well_kinded_actions,
)
from reasoner.axioms.planner import planning_actions
from reasoner.ccg import Lexicon
from reasoner.errors import LexiconError, LogicTypeError, PlanningError
from reasoner.kinds import (
    THING,
    Kinds,
    KindStatement,
    learn_argkinds,
    object_senses,
    observed_actions,
)

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"
TRAIN = ROOT / "corpora" / "maniac" / "train.jsonl"

wordnet = pytest.mark.skipif(object_senses("knife") is None, reason="WordNet (wordnet-base) is not installed")


@pytest.fixture(scope="module")
def seed():
    return Domain.from_lexicon(Lexicon.load(SEED))


def _lexicon(text, source="k.ccg"):
    return Lexicon.from_text("type N : e\ntype NP : e\ntype AP : t\n" + text, source=source)


ACTIONS = """cut := (AP\\NP)/NP : \\y.\\x.cut(x,y) -> divided(y)
chopping := (AP\\NP)/NP : \\y.\\x.chopping(x,y) -> divided(y)
hide := (AP\\NP)/NP : \\y.\\x.hide(x,y) -> contained(x,y) & moved(x)
knife := N : knife
bowl := N : bowl
tomato := N : tomato
"""


# --------------------------------------------------------------------------- the hierarchy

def test_hierarchy_from_statements():
    k = Kinds.from_statements([KindStatement("kind", ("tool",)),
                               KindStatement("kind", ("edge_tool", "stirrer"), "<", ("tool",)),
                               KindStatement("kind", ("knife",), ":", ("edge_tool",)),
                               KindStatement("argkinds", ("cut",), ":", ("edge_tool", THING))], wordnet=False)
    assert k.ancestors("edge_tool") == ("edge_tool", "tool", THING)
    assert k.is_subkind("stirrer", "tool") and not k.is_subkind("tool", "stirrer")
    assert k.kinds_of("knife") == frozenset({"edge_tool", "tool", THING})
    assert k.kinds_of("ufo") is None and k.is_a("ufo", "edge_tool")   # unknown: nothing against it
    assert k.well_kinded("cut", ("knife", "anything")) and k.needs("cut") == ("edge_tool", THING)
    assert k.subtypes() == {"edge_tool": "tool", "stirrer": "tool", "tool": THING, THING: "e"}


def test_lexicon_reads_and_writes_kind_statements():
    lex = _lexicon("kind tool\nkind edge_tool < tool\nkind knife cleaver : edge_tool\n"
                   "argkinds cut : edge_tool thing\n" + ACTIONS)
    assert [str(s) for s in lex.kinds] == ["kind tool", "kind edge_tool < tool", "kind knife cleaver : edge_tool",
                                           "argkinds cut : edge_tool thing"]
    assert lex.kinds[2].where == "k.ccg:6"
    assert Lexicon.from_text(lex.to_text()) == lex


def test_seed_hierarchy(seed):
    k = seed.kinds
    assert k.ancestors("edge_tool") == ("edge_tool", "tool", THING)
    assert k.needs("cut") == ("edge_tool", "food") and k.needs("hide") == ("container", THING)
    assert k.kinds_of("spoon") == frozenset({"stirrer", "tool", THING})   # declared: WordNet not asked
    assert "container" in k.kinds_of("bread") and "food" in k.kinds_of("bread")


@wordnet
def test_kinds_are_subtypes_of_the_lambda_calculus(seed):
    from reasoner.logic import infer_types, parse
    k = seed.kinds
    sig = k.signature(["knife", "plate", "tomato", "bread"])
    assert str(sig["cut"]) == "<edge_tool,<food,t>>" and str(sig["knife"]) == "edge_tool"
    assert "bread" not in sig            # food and container: no single type
    assert str(infer_types(parse("cut(knife,tomato)"), sig, subtypes=k.subtypes()).type) == "t"
    with pytest.raises(LogicTypeError, match="cannot take plate of type surface"):
        infer_types(parse("cut(plate,tomato)"), sig, subtypes=k.subtypes())


# --------------------------------------------------------------------------- WordNet defaults

@wordnet
def test_wordnet_defaults_for_objects_the_file_does_not_list(seed):
    k = seed.kinds
    for obj in ("cleaver", "mug", "pot", "knife", "bowl", "tomato"):
        assert not k.declared(obj)
    assert "edge_tool" in k.kinds_of("cleaver") and "edge_tool" in k.kinds_of("knife")
    for obj in ("mug", "pot", "bowl", "cup", "jar"):
        assert "container" in k.kinds_of(obj), obj
    assert k.kinds_of("tomato") == frozenset({"food", THING})
    assert "edge_tool" not in k.kinds_of("bowl") and "food" not in k.kinds_of("cup")
    assert k.kinds_of("object_014") is None     # a segment id: unknown, may fill any argument


# --------------------------------------------------------------------------- learning

def _train_pairs():
    return [json.loads(line) for line in TRAIN.read_text().splitlines() if line.strip()]


@wordnet
def test_learning_from_people_cutting_with_knives_and_cleavers():
    pairs = [p for p in _train_pairs() if p["tokens"][1] == "chopping"]
    observed = observed_actions(pairs)
    assert {o[0] for o in observed} == {"chopping"} and {o[1][0] for o in observed} == {"knife", "cleaver"}
    # with the seed's kinds: the least common hypernym of knife and cleaver is edge_tool.n.01
    base = Domain.from_lexicon(Lexicon.load(SEED)).kinds
    base = replace(base, argkinds=())
    learned = learn_argkinds(observed, base)
    assert learned.needs("chopping") == ("edge_tool", "food")
    assert learned.origin("chopping") == "learned from observations"
    assert not learned.well_kinded("chopping", ("bowl", "tomato"))
    assert learned.well_kinded("chopping", ("cleaver", "cucumber"))
    # with no kinds declared at all, the hypernym becomes a kind of its own
    bare = learn_argkinds(observed, Kinds())
    assert bare.needs("chopping")[0] == "edge_tool"
    assert bare.is_a("knife", "edge_tool") and not bare.is_a("bowl", "edge_tool")


@wordnet
def test_learned_kinds_are_shared_by_synonyms_and_used_by_the_planner():
    lex = Lexicon.load(SEED)
    lex = replace(lex, kinds=tuple(s for s in lex.kinds if s.keyword != "argkinds"))
    chopping = [p for p in _train_pairs() if p["tokens"][1] == "chopping"]
    domain = Domain.from_lexicon(lex, observed=chopping)
    assert domain.kinds.needs("cut") == ("edge_tool", "food")     # cut, chop, cutting: synonyms
    r = plan(domain, "divided(tomato)", objects=["bowl", "knife", "tomato"])
    assert [str(c) for c in r.plan.commands] == ["Grasp_PoS(LeftHand, knife)", "Cut(knife, tomato)"]


@wordnet
def test_learning_cutting_generalises_further_but_not_to_bowls():
    pairs = [p for p in _train_pairs() if p["tokens"][1] == "cutting"]   # knife, cleaver, fork, spatula
    learned = learn_argkinds(observed_actions(pairs), replace(Domain.from_lexicon(Lexicon.load(SEED)).kinds, argkinds=()))
    tool = learned.needs("cutting")[0]
    for seen in ("knife", "cleaver", "fork", "spatula"):
        assert learned.is_a(seen, tool)
    assert not learned.is_a("bowl", tool) and not learned.is_a("tomato", tool)


# --------------------------------------------------------------------------- planning

def test_asp_grounds_exactly_the_well_kinded_actions(seed):
    objs = ["bowl", "bread", "knife", "plate", "spoon", "tomato"]
    schemas = planning_actions(seed)
    ctl = clingo.Control(["--warn=none"])
    facts = [f"object({o})." for o in objs] + ["hand(left_hand). hand(right_hand)."]
    ctl.add("base", [], "\n".join(facts + kind_facts(seed.kinds, schemas, objs)) + seed.planning_program(schemas))
    ctl.ground([("base", [])])
    grounded = sorted((s.symbol.arguments[0].name, tuple(str(a) for a in s.symbol.arguments[0].arguments))
                      for s in ctl.symbolic_atoms.by_signature("act", 1)
                      if s.symbol.arguments[0].name not in ("grasp", "ungrasp"))
    assert grounded == well_kinded_actions(seed.kinds, schemas, objs)
    assert ("cut", ("knife", "tomato")) in grounded and ("cut", ("knife", "bread")) in grounded
    assert not any(n == "cut" and a[0] != "knife" for n, a in grounded)
    assert not any(n == "hide" and a[0] not in ("bowl", "bread") for n, a in grounded)


@wordnet
@pytest.mark.parametrize("goal", ["divided(tomato) & on_top(tomato,plate)", "divided(tomato) & divided(cucumber)",
                                  "divided(tomato) & contained(bowl,tomato)"])
def test_planner_never_cuts_with_a_bowl(seed, goal):
    r = plan(seed, goal, objects=["knife", "tomato", "plate", "bowl", "cucumber"], time_limit=120)
    for c in r.plan.commands:
        if c.action not in ("Grasp", "Ungrasp"):
            assert seed.kinds.well_kinded(c.action.lower(), c.args), str(c)
        if c.action == "Cut":
            assert c.args[0] == "knife"
    blind = replace(seed, kinds=Kinds())
    assert "Cut(bowl," in str(plan(blind, "divided(tomato) & on_top(tomato,plate)",
                                   objects=["knife", "tomato", "plate", "bowl"]).plan)   # what kinds prevent


@wordnet
def test_the_issue_example_cuts_with_the_knife(capsys):
    from reasoner.cli import main
    code = main(["plan", "--lexicon", str(SEED), "--objects", "knife,tomato,plate,bowl",
                 "--goal", "divided(tomato) & on_top(tomato,plate)", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and "Cut(knife, tomato)" in data["plan"]
    assert not any(c.startswith("Cut(bowl") for c in data["plan"])


# --------------------------------------------------------------------------- explanation

@wordnet
def test_explanation_when_nothing_present_can_cut(seed, capsys):
    with pytest.raises(PlanningError, match="nothing here can cut tomato: no edge tool among bowl, plate, tomato"):
        plan(seed, "divided(tomato) & on_top(tomato,plate)", objects=["tomato", "plate", "bowl"])
    with pytest.raises(PlanningError, match="nothing here can cut plate: plate is a surface, not a food"):
        plan(seed, "divided(plate)", objects=["knife"])
    schemas = planning_actions(seed)
    assert explain_unreachable(seed, schemas, ["knife", "tomato"], "divided(tomato)") is None
    # already true, or not a matter of kinds: no explanation
    assert explain_unreachable(seed, schemas, ["bowl", "tomato"], "divided(tomato)", [_atom("divided(tomato)")]) is None
    assert explain_unreachable(seed, schemas, ["cup"], "on_top(cup,cup)") is None
    # a disjunct within reach: no explanation
    assert explain_unreachable(seed, schemas, ["bowl", "tomato"], "divided(tomato) | contained(bowl,tomato)") is None
    from reasoner.cli import main
    code = main(["plan", "--lexicon", str(SEED), "--objects", "tomato,plate,bowl", "--goal", "divided(tomato)"])
    captured = capsys.readouterr()
    assert code == 1 and captured.out == "" and "no edge tool among bowl, plate, tomato" in captured.err


def _atom(text):
    from reasoner.axioms.compiler import ground_atom
    return ground_atom(text)


# --------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("text, message", [
    ("kind tool\nkind edge_tool < tool\nkind knife : edg_tool\n", r"k\.ccg:6: unknown kind 'edg_tool'.*did you mean edge_tool"),
    ("kind edge_tool < tool\n", r"k\.ccg:4: unknown kind 'tool'"),
    ("kind a < b\nkind b < c\nkind c < a\n", r"k\.ccg:\d: cyclic kind hierarchy: a < b < c < a"),
    ("kind a\nkind b < a\nkind b < c\nkind c\n", r"k\.ccg:6: kind 'b' has one parent"),
    ("kind tool\nkind tool : tool\n", r"k\.ccg:5: 'tool' is declared a kind"),
    ("kind tool\nargkinds cut : tool tols\n", r"k\.ccg:5: unknown kind 'tols' in argkinds"),
    ("kind thing < tool\nkind tool\n", r"'thing' is the root kind"),
    ("kind a\nkind b : a\nkind c : b\n", r"k\.ccg:6: 'b' is an object \(at .*k\.ccg:5: 'kind b : …'\), not a kind; "
                                         r"a sub-kind is declared with 'kind b < PARENT'"),
])
def test_bad_declarations_name_file_and_line(text, message):
    with pytest.raises(LexiconError, match=message):
        _lexicon(text + ACTIONS)


def test_bad_argkinds_against_the_actions():
    with pytest.raises(LexiconError, match=r"k\.ccg:5: argkinds for 'cutt', which is no action.*did you mean cut"):
        Domain.from_lexicon(_lexicon("kind tool\nargkinds cutt : tool thing\n" + ACTIONS))
    with pytest.raises(LexiconError, match=r"k\.ccg:5: argkinds cut gives 1 kinds; cut has 2 arguments"):
        Domain.from_lexicon(_lexicon("kind tool\nargkinds cut : tool\n" + ACTIONS))
    with pytest.raises(LexiconError, match=r"k\.ccg:6: argkinds cut: no object of the lexicon is of kind 'spork'"):
        Domain.from_lexicon(_lexicon("kind knife : thing\nkind spork\nargkinds cut : spork thing\n" + ACTIONS))


def test_domain_kinds_state_unchanged_on_error():
    lex = _lexicon("kind tool\nkind knife : tool\nargkinds cut : tool thing\n" + ACTIONS)
    d = Domain.from_lexicon(lex)
    assert d.kinds.needs("chopping") == ("tool", THING)    # shared with its synonym cut
    with pytest.raises(LexiconError):
        domain_kinds(replace(lex, kinds=lex.kinds + (KindStatement("argkinds", ("hide",), ":", ("nope", THING)),)), d.actions)
    assert d.kinds.needs("hide") is None


# --------------------------------------------------------------------------- PDDL export

@wordnet
@pytest.mark.parametrize("flavour", ["adl", "strips"])
def test_pddl_export_carries_the_kinds(seed, tmp_path, flavour):
    from reasoner.axioms.pddl import to_pddl, write_pddl
    domain = seed if flavour == "adl" else replace(seed, thesis=False, commonsense=False)
    goal, objects = "divided(tomato) & on_top(tomato,plate)", ["knife", "tomato", "plate", "bowl"]
    dom, prob = to_pddl(domain, goal, objects=objects, flavour=flavour)
    assert "(kind_edge_tool ?o - thing)" in dom and "(kind_edge_tool ?x)" in dom
    assert "(kind_edge_tool knife)" in prob and "(kind_edge_tool bowl)" not in prob
    from test_pddl import fast_downward, run_fd
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed")
    write_pddl(tmp_path, domain, goal, objects=objects, flavour=flavour)
    theirs = run_fd(tmp_path, "astar(blind())" if flavour == "adl" else "astar(lmcut())")
    assert len(theirs) == plan(domain, goal, objects=objects).steps == 4
    assert "(cut knife tomato)" in theirs and not any(s.startswith("(cut bowl") for s in theirs)


def test_cli_refuses_a_bad_kind_with_file_and_line(tmp_path, capsys):
    from reasoner.cli import main
    bad = tmp_path / "bad.ccg"
    bad.write_text(f'include "{SEED}"\nkind a < b\nkind b < a\n')
    code = main(["plan", "--lexicon", str(bad), "--objects", "knife", "--goal", "divided(tomato)"])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert f"{bad}:3: cyclic kind hierarchy: a < b < a" in captured.err
