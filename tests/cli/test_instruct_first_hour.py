"""`mirror instruct` in a newcomer's first hour (issue 23, round 7 walkthrough): punctuation or an
accented letter in an instruction was a traceback (the WordNet generaliser made a constant of
'!'); a goal no plan reaches was a bad-input error (exit 2) where `mirror plan` says it and exits 1."""
from __future__ import annotations

import json

import pytest

from reasoner.cli import main


@pytest.mark.parametrize("text,word,column", [("stir the onion!", "!", 15), ("stir the onion: then dice it", ":", 15),
                                              ("stir the onion & cut it", "&", 16), ('stir the "onion"', '"onion"', 10),
                                              ("stir the onion (gently)", "(gently)", 16), ("stir the café", "café", 10)])
def test_a_word_no_constant_can_name_is_an_unknown_word(text, word, column, capsys):
    assert main(["instruct", text]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "Traceback" not in err
    lines = err.splitlines()
    assert lines[0].startswith(f"mirror: error: <instruction>:1:{column}: unknown word {word!r}")
    assert lines[1] == f"  {text}" and lines[2] == " " * (1 + column) + "^"


def test_the_python_api_and_a_recipe_get_the_same_error(tmp_path, capsys):
    from reasoner import Mind
    from reasoner.errors import MirrorError
    with pytest.raises(MirrorError, match="unknown word '!'"):
        Mind().instruct("stir the onion!")
    recipe = tmp_path / "soup.txt"
    recipe.write_text("Equipment: pot, spoon\nIngredients: onion\n\nSteps:\nStir the onion.\n", encoding="utf-8")
    assert main(["instruct", "--recipe", str(recipe)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"mirror: error: {recipe}:4:6: unknown word ':'") and "Traceback" not in err


@pytest.mark.parametrize("text,goal", [("cut the knife", "divided(knife)"), ("put the plate on the plate", "on_top(plate,plate)")])
def test_no_plan_is_a_failed_result_as_mirror_plan_says_it(text, goal, capsys):
    assert main(["instruct", text]) == 1
    out, err = capsys.readouterr()
    assert out == "" and err == f"mirror: no plan of at most 30 steps reaches {goal}\n"
    assert main(["instruct", text, "--json"]) == 1
    out, err = capsys.readouterr()
    assert json.loads(out) == {"plan": None, "steps": None, "reason": f"no plan of at most 30 steps reaches {goal}"}
