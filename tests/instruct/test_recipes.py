"""Issue 27 item 2: recipes become the MACFG trees of carrying them out, stored in the tree bank
as observed episodes are; a step needing an absent tool or object says so; next-action queries
answer over observed and read episodes alike."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from reasoner import Mind
from reasoner.cli import main
from reasoner.errors import PlanningError
from reasoner.instruct import InstructionError
from reasoner.macfg import read_treebank
from reasoner.observations import Triplet
from reasoner.recipes import (
    RecipeError,
    next_actions,
    read_recipe,
    recipe_from_text,
    store_recipes,
)

ROOT = Path(__file__).resolve().parents[2]
RECIPES = ROOT / "corpora" / "instructions" / "recipes"
LAB = ROOT / "corpora" / "sequences" / "lab.treebank"


@pytest.fixture(scope="module")
def mind():
    return Mind()


def test_recipe_steps_plans_and_trees(mind):
    r = read_recipe(mind, RECIPES / "tomato_salad.txt")
    assert r.title == "tomato and cucumber salad"
    assert r.kitchen == ("knife", "bowl", "plate", "tomato", "cucumber")
    assert [s.line for s in r.steps] == [6, 7, 8]
    assert [s.instruction.goals for s in r.steps] == [
        ("divided(tomato)",), ("contained(bowl,tomato)",), ("divided(cucumber) & contained(bowl,cucumber)",)]
    # "it" in step 2 is the tomato of step 1: pronouns carry across sentences
    assert r.steps[1].instruction.referents == ("it (line 7, column 8) -> tomato",)
    assert r.steps[0].commands == ("Grasp_PoS(LeftHand, knife)", "Cut(knife, tomato)")
    # the episode is what a person doing it would be observed doing, with its forests
    triplets = [f"{t.subject} {t.action} {t.patient}" for t in r.episode.triplets()]
    assert triplets[:3] == ["LeftHand Grasp knife", "knife Cut tomato", "knife FinishedCut tomato"]
    meta = dict(r.episode.meta)
    assert meta["kind"] == "recipe" and meta["step2"] == "Put it in the bowl. => contained(bowl,tomato)"
    assert all(e.error is None for e in r.episode.entries)
    assert "Hide" in r.episode.entries[-1].forest.to_penn()


def test_steps_are_planned_in_order_from_the_state_reached(mind):
    r = read_recipe(mind, RECIPES / "sandwich.txt")
    assert [g for s in r.steps for g in s.instruction.goals] == [
        "on_top(bread,plate)", "divided(tomato)", "on_top(tomato,bread)", "on_top(lettuce,bread)"]
    assert r.steps[1].instruction.generalised == ()   # chop is a grammar verb
    assert any("lay := (S/PP)/NP" in g for g in r.steps[2].instruction.generalised) or \
        r.steps[2].instruction.generalised == ()       # without WordNet "lay" would be unknown


NO_KNIFE = """# A recipe whose kitchen has no edge tool: reading it says so.
Title: diced onion in a pot
Equipment: pot, spoon
Ingredients: onion

Dice the onion.
Put it in the pot.
"""


def test_absent_tool_is_refused_with_the_step(mind):
    with pytest.raises(RecipeError) as err:
        recipe_from_text(mind, NO_KNIFE, "no_knife.txt")
    msg = err.value.message
    assert "step 1 (line 6) 'Dice the onion.'" in msg and "needs a tool that is not present" in msg
    assert "edge tool" in msg and err.value.line == 6


def test_object_missing_from_the_kitchen_is_refused(mind):
    text = "Equipment: bowl\nIngredients: tomato\n\nPut the tomato in the bowl. Put the bowl on the tray.\n"
    with pytest.raises(RecipeError, match="names the tray, which the kitchen lacks") as err:
        recipe_from_text(mind, text, "r.txt")
    assert (err.value.line, err.value.column) == (4, 49)


def test_open_kitchen_adds_default_tools_and_says_so(mind):
    r = recipe_from_text(mind, "Cut the tomato. Put it on the plate.", "open.txt")
    assert r.kitchen is None and "knife" in r.objects
    assert r.notes and r.notes[0].startswith("step 1: knife:")


def test_unreadable_step_points_at_its_line(mind):
    with pytest.raises(InstructionError) as err:
        recipe_from_text(mind, "# salad\nCut the tomato.\nPut it in the the bowl.\n", "bad.txt")
    assert err.value.source == "bad.txt" and err.value.line == 3
    assert "^" in str(err.value)


def test_impossible_step_names_the_step(mind):
    with pytest.raises(PlanningError, match=r"step 1 \(line 1\) 'Uncover the ball.'"):
        recipe_from_text(mind, "Uncover the ball.", "u.txt")


def test_empty_and_bad_kitchen(mind):
    with pytest.raises(RecipeError, match="no method"):
        recipe_from_text(mind, "# nothing\nTitle: x\n", "e.txt")
    with pytest.raises(RecipeError, match="not an object name") as err:
        recipe_from_text(mind, "Equipment: big knife\nCut the tomato.", "k.txt")
    assert err.value.line == 1


def test_stored_with_observed_episodes_and_next_action_queries(mind, tmp_path):
    bank = tmp_path / "lab.treebank"
    shutil.copy(LAB, bank)
    observed = read_treebank(bank).names()
    r = read_recipe(mind, RECIPES / "tomato_salad.txt")
    store_recipes(bank, [r])
    store_recipes(bank, [r])          # the same recipe again replaces its episode
    back = read_treebank(bank)
    assert back.names() == observed + ["tomato_salad"]
    assert back["tomato_salad"].entries == r.episode.entries
    after = next_actions(back, ["LeftHand Grasp Knife"])
    by = {str(a.triplet): a for a in after}
    assert all(isinstance(a.triplet, Triplet) for a in after)
    assert "knife Cut tomato" in by and by["knife Cut tomato"].episodes == ("tomato_salad",)
    assert any("eggplant" in a.episodes for a in after)        # an observed episode answers too
    assert sum(a.probability for a in after) == pytest.approx(1.0)
    starts = next_actions(back, [])
    assert sum(a.count for a in starts) == len(back.episodes)
    with pytest.raises(RecipeError, match="not a triplet"):
        next_actions(back, ["LeftHand Grasp"])


def test_cli_recipe_to_treebank(tmp_path, capsys):
    bank = tmp_path / "bank.treebank"
    assert main(["instruct", "--recipe", str(RECIPES / "tomato_salad.txt"), "--treebank", str(bank), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [s["step"] for s in out["steps"]] == [1, 2, 3] and out["commands"][0] == "Grasp_PoS(LeftHand, knife)"
    assert read_treebank(bank).names() == ["tomato_salad"]
    assert main(["treebank", "--check", str(bank)]) == 0


def test_cli_recipe_bad_input_exits_2_and_stores_nothing(tmp_path, capsys):
    bank = tmp_path / "bank.treebank"
    recipe = tmp_path / "no_knife.txt"
    recipe.write_text(NO_KNIFE)
    assert main(["instruct", "--recipe", str(recipe), "--treebank", str(bank)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "needs a tool that is not present" in captured.err
    assert not bank.exists()
    assert main(["instruct", "cut the tomato", "--recipe", str(recipe)]) == 2
    assert main(["instruct", "cut the tomato", "--treebank", str(bank)]) == 2
