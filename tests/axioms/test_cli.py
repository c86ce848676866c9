"""mirror deduce / plan / asp: the --json contracts, the shipped episode, errors and exit codes."""
import json

import pytest

from reasoner.cli import main

SEED = "corpora/maniac/seed.ccg"
EPISODE = "corpora/sequences/sandwich_stack.txt"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_deduce_shipped_episode_shows_hidden_facts_with_reasons(capsys):
    code, out, _ = run(capsys, "deduce", "--lexicon", SEED, EPISODE)
    assert code == 0
    assert "HIDDEN by A3 from contained(bread,meat), divided(bread)" in out
    assert "HIDDEN by A2" in out
    # the stack on the plate: A4 puts the fillings on it until the last step pushes the bread away
    # (move_ends_support: what moves leaves what it stood on; the plate stays)
    _, before, _ = run(capsys, "deduce", "--lexicon", SEED, EPISODE, "--at", "14")
    assert "on_top(meat,plate)" in before and "HIDDEN by A4 from contained(bread,meat), on_top(bread,plate)" in before
    assert "on_top(bread,plate)" not in out and "on_top(meat,plate)" not in out


def test_deduce_json_contract(capsys):
    code, out, _ = run(capsys, "deduce", "--lexicon", SEED, EPISODE, "--json")
    data = json.loads(out)
    assert code == 0 and set(data) == {"observed", "hidden", "final"}
    hidden = {h["fact"]: h for h in data["hidden"]}
    assert hidden["divided(meat)"] == {"fact": "divided(meat)", "because": ["contained(bread,meat)", "divided(bread)"], "axiom": "A3"}
    assert "divided(bread)" in data["observed"] and sorted(data["final"]) == data["final"]
    assert set(data["final"]) == set(data["observed"]) | set(hidden)


def test_deduce_at_an_intermediate_time(capsys):
    _, out, _ = run(capsys, "deduce", "--lexicon", SEED, EPISODE, "--json", "--at", "9")
    data = json.loads(out)
    assert "on_top(cup,bread)" in data["observed"] and "on_top(cup,meat)" in {h["fact"] for h in data["hidden"]}
    _, out, _ = run(capsys, "deduce", "--lexicon", SEED, EPISODE, "--json", "--at", "10")
    assert "on_top(cup,bread)" not in json.loads(out)["final"]


def test_deduce_parsed_semantics_jsonl(tmp_path, capsys):
    f = tmp_path / "sem.jsonl"
    f.write_text('{"semantics": "hiding(ham,bread) -> contained(ham,bread)"}\n'
                 '{"tokens": ["knife", "cut", "ham"], "parses": [{"semantics": "cut(knife,ham) -> divided(ham)", "probability": 1.0}]}\n')
    code, out, _ = run(capsys, "deduce", str(f), "--json")
    assert code == 0
    assert json.loads(out)["hidden"] == [{"fact": "divided(bread)", "because": ["contained(ham,bread)", "divided(ham)"], "axiom": "A3"}]


def test_deduce_errors(tmp_path, capsys):
    trip = tmp_path / "t.txt"
    trip.write_text("Knife cut Bread\n")
    code, out, err = run(capsys, "deduce", str(trip))  # --lexicon defaults to the seed lexicon, as Mind
    assert code == 0 and "divided(bread)" in out
    cyc = tmp_path / "c.txt"
    cyc.write_text("hiding(box,ball) -> contained(box,ball)\nhiding(ball,box) -> contained(ball,box)\n")
    code, out, err = run(capsys, "deduce", str(cyc))
    assert code == 2 and "inconsistent observations" in err and "step 2" in err
    bad = tmp_path / "b.jsonl"
    bad.write_text('{"semantics": "cut(knife,"}\n')
    code, _, err = run(capsys, "deduce", str(bad))
    assert code == 2 and "b.jsonl:1" in err


def test_plan_json_contract_with_four_fact_goal(capsys):
    goal = "divided(cucumber) & on_top(cucumber,plate) & moved(knife) & -connected(cup,bowl)"
    code, out, _ = run(capsys, "plan", "--lexicon", SEED, "--init", "on_top(cup,bowl)", "--objects", "knife",
                       "--goal", goal, "--json", "--time-limit", "120")
    data = json.loads(out)
    assert code == 0 and set(data) == {"commands", "source", "goal", "plan", "steps", "optimal"}   # a plan file
    assert data["commands"] == data["plan"] and data["source"] == "planned"
    # 6: pushing the cup moves it off the bowl (move_ends_support), which ends connected(cup,bowl);
    # the seed's kinds forbid cutting with anything but the knife
    assert data["optimal"] is True and data["steps"] == len(data["plan"]) == 6
    assert "Cut(knife, cucumber)" in data["plan"] and any(c.endswith(", cup)") for c in data["plan"])
    assert data["plan"][0].startswith("Grasp_")


def test_plan_text_from_an_observed_episode_with_pddl(tmp_path, capsys):
    code, out, _ = run(capsys, "plan", "--optimal", "--lexicon", SEED, "--init", EPISODE, "--goal", "on_top(meat,bowl)",
                       "--pddl", str(tmp_path / "pddl"))
    assert code == 0 and "shortest plan: 2 steps" in out and "Put_on_top(bread, bowl)" in out
    assert (tmp_path / "pddl" / "domain.pddl").read_text().count(":derived") > 5
    assert "(p_contained bread meat)" in (tmp_path / "pddl" / "problem.pddl").read_text()


def test_plan_failures(capsys):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "on_top(cup,cup)", "--horizon", "3", "--json")
    assert code == 1 and json.loads(out)["plan"] is None and "at most 3 steps" in err
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "on_top(cup,", "--json")
    assert code == 2 and out == ""


def test_asp_prints_the_program(capsys):
    code, out, _ = run(capsys, "asp", "--lexicon", SEED)
    assert code == 0 and 'derive("A1"' in out and "schema_effect(cut(X,Y),add,divided(Y))" in out
    code, out, _ = run(capsys, "asp", "--lexicon", SEED, "--planning")
    assert "#external query(t)." in out and "act(take_down(X,Y))" in out


@pytest.mark.parametrize("limit", ["-1", "0", "nan", "soon"])
def test_plan_bad_time_limit_exits_2(capsys, limit):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--objects", "knife,cucumber",
                         "--goal", "divided(cucumber)", "--time-limit", limit)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and ("time limit" in err or "time-limit" in err)


def test_plan_infinite_time_limit_and_modes(capsys):
    base = ["plan", "--lexicon", SEED, "--objects", "knife,cucumber", "--goal", "divided(cucumber)"]
    code, out, _ = run(capsys, *base, "--time-limit", "inf")
    assert code == 0 and "shortest plan: 2 steps" in out
    code, out, _ = run(capsys, *base, "--fast")
    assert code == 0 and "not proven shortest): 2 steps" in out
    code, out, _ = run(capsys, *base, "--optimal", "--json")
    assert code == 0 and json.loads(out)["optimal"] is True
