"""Two kinds of axiom (issue 22 §2): static laws hold in every state; causal laws fire at the
step that initiates their trigger and their result persists. A3 is causal: cutting a container
divides what it holds; hiding something in a thing already cut divides nothing."""
import json
import re
from dataclasses import replace

import pytest

from reasoner.axioms import Domain, World, plan, read_axioms
from reasoner.axioms.asp import encoding
from reasoner.axioms.planner import replay
from reasoner.cli import main
from reasoner.errors import ReasoningError

HIDE_THEN_CUT = ["hiding(bread,meat) -> contained(bread,meat) & moved(bread)", "cut(knife,bread) -> divided(bread)"]
CUT_THEN_HIDE = ["cut(knife,bread) -> divided(bread)", "hiding(bread,meat) -> contained(bread,meat) & moved(bread)"]
A5 = "causal A5 when divided(y): all x y.(contained(y,x) & divided(y) -> divided(x))"


def knife_cuts(cmd):
    """Only the knife cuts (until objects have kinds, any held object could be the tool)."""
    return not (cmd.action == "Cut" and cmd.args[0] != "knife")


def hidden(state):
    return {h.fact: h for h in state.hidden}


# ----------------------------------------------------------------- the kinds of the shipped axioms

def test_every_shipped_axiom_declares_its_kind():
    names = set()
    for lp in ("thesis.lp", "commonsense.lp"):
        names |= set(re.findall(r'^(?:derive|cause|violation)\("([^"]+)"', encoding(lp), re.MULTILINE))
    laws = dict(Domain().laws())
    assert names == set(laws)
    assert laws["A3"] == "causal" and laws["content_moves_with_container"] == "causal"
    assert {laws[n] for n in ("A1", "A2", "A4", "on_top_connects", "contained is acyclic")} == {"static"}
    assert "A3" not in dict(Domain(thesis=False).laws())


# ----------------------------------------------------------------- deduction

def test_hide_then_cut_divides_the_content_with_step_and_reasons():
    w = World.from_semantics(HIDE_THEN_CUT)
    meat = hidden(w.final)["divided(meat)"]
    assert (meat.axiom, meat.because, meat.step, meat.causal) == ("A3", ("contained(bread,meat)", "divided(bread)"), 2, True)
    assert str(meat) == "divided(meat)  [hidden: A3 at step 2 from contained(bread,meat), divided(bread)]"
    assert meat.to_json() == {"fact": "divided(meat)", "because": ["contained(bread,meat)", "divided(bread)"], "axiom": "A3"}
    assert "divided(meat)" in w.primitive(2)          # made true by the cut: primitive from then on
    assert "divided(meat)" not in w.state(1)


def test_hiding_in_something_already_cut_divides_nothing():
    w = World.from_semantics(CUT_THEN_HIDE)
    assert "contained(bread,meat)" in w.final and "divided(meat)" not in w.final


def test_a_causal_result_persists_after_its_premises_end():
    w = World.from_semantics(HIDE_THEN_CUT + ["unwrap(bread,meat) -> -contained(bread,meat)"])
    assert "contained(bread,meat)" not in w.final
    assert hidden(w.final)["divided(meat)"].step == 2       # still divided, still explained by A3 at step 2


def test_a_cut_divides_nested_contents():
    w = World.from_semantics(["hiding(meat,cheese) -> contained(meat,cheese)"] + HIDE_THEN_CUT)
    h = hidden(w.final)
    assert h["divided(meat)"].axiom == h["divided(cheese)"].axiom == "A3"
    assert h["divided(cheese)"].step == 3


def test_static_axioms_are_still_recomputed_in_every_state():
    w = World.from_semantics(["hiding(bucket,ball) -> contained(bucket,ball)",
                              "put_on_top(cup,bucket) -> on_top(cup,bucket)",
                              "take_down(cup,bucket) -> -connected(cup,bucket)"])
    a1 = hidden(w.state(2))["on_top(cup,ball)"]
    assert a1.axiom == "A1" and not a1.causal and "[hidden: A1 from" in str(a1)
    assert "on_top(cup,ball)" not in w.final


def test_a_user_causal_axiom_behaves_like_a3():
    rules = read_axioms(A5)
    assert rules[0].kind == "causal" and [str(t) for t in rules[0].triggers] == ["divided(Y)"]
    user = Domain(thesis=False, axioms=tuple(rules))
    assert "divided(meat)" in World.from_semantics(HIDE_THEN_CUT, domain=user).final
    assert "divided(meat)" not in World.from_semantics(CUT_THEN_HIDE, domain=user).final
    assert ("A5", "causal") in user.laws()
    # without 'when' a causal axiom fires whenever its body becomes true, hiding included
    any_trigger = Domain(thesis=False, axioms=tuple(read_axioms(
        "causal A6: all x y.(contained(y,x) & divided(y) -> divided(x))")))
    assert "divided(meat)" in World.from_semantics(CUT_THEN_HIDE, domain=any_trigger).final
    # the same law read statically is A3 as it used to be: recomputed in every state
    static = Domain(thesis=False, axioms=tuple(read_axioms("A7: all x y.(contained(y,x) & divided(y) -> divided(x))")))
    assert static.laws()[-1] == ("A7", "static")
    assert hidden(World.from_semantics(CUT_THEN_HIDE, domain=static).final)["divided(meat)"].axiom == "A7"


def test_a_causal_axiom_with_a_negated_head_ends_a_fact():
    melt = Domain(thesis=False, commonsense=False, axioms=tuple(read_axioms(
        "causal melt when heated(x): all x.(heated(x) & frozen(x) -> -frozen(x) & wet(x))")))
    w = World.from_semantics(["heat(stove,ice) -> heated(ice)"], domain=melt, init=["frozen(ice)"])
    assert "frozen(ice)" not in w.final and hidden(w.final)["wet(ice)"].axiom == "melt"
    assert "frozen(ice)" in w.state(0)


def test_axiom_kind_keyword_errors_name_the_line():
    with pytest.raises(ReasoningError, match=r"a\.ax:2:1: unknown axiom kind 'casual'.*did you mean causal\?"):
        read_axioms("# kitchen\ncasual A5: all x y.(contained(y,x) & divided(y) -> divided(x))", source="a.ax")
    with pytest.raises(ReasoningError, match=r"trigger on_top\(y,x\) of causal axiom A5 is not a positive atom"):
        read_axioms("causal A5 when on_top(y,x): all x y.(contained(y,x) & divided(y) -> divided(x))")
    with pytest.raises(ReasoningError, match=r"only a causal axiom has triggers"):
        read_axioms("static A5 when divided(y): all x y.(contained(y,x) & divided(y) -> divided(x))")
    with pytest.raises(ReasoningError, match="no positive body atom"):
        read_axioms("causal A5: all x.(-divided(x) -> whole(x))")
    with pytest.raises(ReasoningError, match="unknown kind"):
        from reasoner.axioms import compile_axiom
        compile_axiom("all x.(a1(x) -> b1(x))", "A", kind="dynamic")


def test_the_generated_program_puts_each_kind_in_its_part():
    d = Domain(axioms=tuple(read_axioms(A5 + "\nA6: all x y.(on_top(x,y) -> touching(x,y))")))
    program = d.axiom_program()
    step = program.index("#program step(t).", program.index("user axioms"))
    assert program.index('cause("A5",add,divided(X)') > step
    assert 'initiated(divided(Y),t), holds(contained(Y,X),t-1)' in program
    assert 'axiom("A5",causal).' in program and 'axiom("A6",static).' in program
    assert program.index('derive("A6"') < step


# ----------------------------------------------------------------- planning

def test_shortest_plan_for_two_cut_vegetables_cuts_both(kitchen):
    r = plan(kitchen, "divided(cucumber) & divided(tomato)", objects=["knife"], feasible=knife_cuts, n_plans=10)
    assert r.steps == 3
    for actions in r.actions:
        assert [a for a in actions if a.startswith("cut(")] == ["cut(knife,cucumber)", "cut(knife,tomato)"]
        assert not any(a.startswith("hide(") for a in actions)


def test_hiding_in_a_cut_thing_is_no_way_to_cut(kitchen):
    # With A3 read in every state, hiding the tomato in the cut cucumber "divided" it in 1 step.
    init = ["divided(cucumber)", "holding(right_hand,cucumber)"]
    r = plan(kitchen, "divided(tomato)", init=init, objects=["knife"], feasible=knife_cuts)
    assert r.actions[0] == ("grasp(left_hand,knife)", "cut(knife,tomato)")
    static_a3 = replace(kitchen, thesis=False, axioms=tuple(read_axioms(
        "A3: all x y.(contained(y,x) & divided(y) -> divided(x))")))
    assert plan(static_a3, "divided(tomato)", init=init, objects=["knife"], feasible=knife_cuts).actions[0] == \
        ("hide(cucumber,tomato)",)


def test_sandwich_hide_then_cut_divides_the_meat(kitchen):
    init = ["holding(left_hand,knife)", "holding(right_hand,bread)"]
    goal = "divided(bread) & divided(meat) & contained(bread,meat)"
    r = plan(kitchen, goal, init=init, objects=["meat"], feasible=knife_cuts)
    assert r.actions[0] == ("hide(bread,meat)", "cut(knife,bread)")   # the order matters now
    assert replay(kitchen, r.actions[0], init).holds(goal) == [{}]
    assert replay(kitchen, ["cut(knife,bread)", "hide(bread,meat)"], init).holds("divided(meat)") == []


def test_pddl_export_keeps_a3_causal_and_refuses_user_causal_axioms(kitchen):
    from reasoner.axioms.pddl import to_pddl
    dom, _ = to_pddl(kitchen, "divided(ball)", objects=["knife"])
    assert "(when (contained ?y ?m) (p_divided ?m))" in dom
    assert "(:derived (divided ?h0 - thing) (p_divided ?h0))" in dom and dom.count("(:derived (divided") == 1
    with pytest.raises(ReasoningError, match="causal axioms \\(A5\\) cannot be exported"):
        to_pddl(replace(kitchen, axioms=tuple(read_axioms(A5))), "divided(ball)", objects=["knife"])


# ----------------------------------------------------------------- the CLI

def test_deduce_says_when_a_causal_axiom_fired(tmp_path, capsys):
    ep = tmp_path / "sandwich.txt"
    ep.write_text("\n".join(HIDE_THEN_CUT) + "\n")
    assert main(["deduce", str(ep)]) == 0
    out = capsys.readouterr().out
    assert "divided(meat)" in out and "HIDDEN by A3 from contained(bread,meat), divided(bread) (fired at step 2)" in out
    ax = tmp_path / "k.axioms"
    ax.write_text(A5 + "\n")
    assert main(["deduce", str(ep), "--no-thesis", "--axioms", str(ax), "--json"]) == 0
    hid = json.loads(capsys.readouterr().out)["hidden"]
    assert hid == [{"fact": "divided(meat)", "because": ["contained(bread,meat)", "divided(bread)"], "axiom": "A5"}]


# ----------------------------------------------------------------- docs/planning.md's examples

def _doc_blocks(lang):
    from pathlib import Path
    text = (Path(__file__).parents[2] / "docs" / "planning.md").read_text()
    blocks, current = [], None
    for line in text.splitlines(keepends=True):
        if line.startswith("```"):
            if current is None:
                current = [line[3:].strip(), ""]
            else:
                blocks.append(current)
                current = None
        elif current is not None:
            current[1] += line
    return [body for tag, body in blocks if tag == lang]


def test_the_docs_axiom_file_reads_with_the_kinds_it_says():
    (block,) = [b for b in _doc_blocks("") if b.startswith("# kitchen.axioms")]
    rules = {r.name: r for r in read_axioms(block)}
    assert {n: r.kind for n, r in rules.items()} == {"juice": "static", "sandwich": "causal", "melt": "causal"}
    d = Domain(thesis=False, axioms=tuple(rules.values()))
    w = World.from_semantics(["heat(stove,ice) -> heated(ice)"] + HIDE_THEN_CUT, domain=d, init=["frozen(ice)"])
    assert {"wet(ice)", "divided(meat)"} <= set(w.final.all) and "frozen(ice)" not in w.final


def test_the_docs_asp_examples_work(tmp_path, kitchen):
    from reasoner.errors import InconsistencyError
    state, plan_rule, step = _doc_blocks("lp")
    files = []
    for i, text in enumerate((state, plan_rule, step)):
        files.append(tmp_path / f"r{i}.lp")
        files[-1].write_text(text)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        doms = [Domain().with_axioms(f) for f in files]
    with pytest.raises(InconsistencyError, match="no cup on the bowl"):
        World.from_semantics(["put_on_top(cup,bowl) -> on_top(cup,bowl)"], domain=doms[0])
    cold = World.from_semantics(["hiding(fridge,milk) -> contained(fridge,milk)"], domain=doms[2]).final
    assert hidden(cold)["cold(milk)"].axiom == "cooling"
    left_only = kitchen.with_axioms(files[1])
    r = plan(left_only, "divided(tomato)", init=["holding(left_hand,bowl)"], objects=["knife"], actions=["cut"],
             feasible=knife_cuts)
    assert r.actions[0] == ("ungrasp(left_hand,bowl)", "grasp(left_hand,knife)", "cut(knife,tomato)")


def test_fast_downward_agrees_on_the_causal_sandwich(kitchen, tmp_path):
    from test_pddl import (  # importable: see conftest.py
        asp_action,
        fast_downward,
        run_fd,
    )
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed (pip install .[test])")
    from reasoner.axioms.pddl import write_pddl
    domain = replace(kitchen, actions=tuple(a for a in kitchen.actions if a.name in ("cut", "hide")))
    init = ["divided(cucumber)", "holding(right_hand,cucumber)", "holding(left_hand,knife)"]
    # cut the tomato, then hide it (with A3 static, hiding it in the cut cucumber was enough)
    goal = "divided(tomato) & contained(cucumber,tomato)"
    ours = plan(domain, goal, init=init, objects=["tomato"])
    write_pddl(tmp_path, domain, goal, init=init, objects=["tomato"])
    theirs = [asp_action(s) for s in run_fd(tmp_path, "astar(blind())")]
    assert ours.steps == len(theirs) == 2
    assert replay(domain, theirs, init).holds(goal) == [{}]
