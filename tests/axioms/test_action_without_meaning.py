"""An observed action the lexicon has no entry for (a generator made its meaning, so it has no
known effects) is named with its place (issue 23, F item 8): mirror deduce, Mind.observe."""
from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from reasoner import Mind
from reasoner.axioms.domain import ReasoningWarning
from reasoner.cli import main

SEED = str(Path(__file__).parents[2] / "corpora" / "maniac" / "seed.ccg")
STREAM = "LeftHand Grasp Knife\n# a comment\n\nKnife Cutt Apple\nKnife FinishedCut Apple\nKnife Cut Apple\n"


def test_deduce_names_an_action_without_meaning(tmp_path, capsys):
    path = tmp_path / "unk.txt"
    path.write_text(STREAM)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        assert main(["deduce", "--lexicon", SEED, str(path)]) == 0
    assert [str(w.message) for w in got if w.category is ReasoningWarning] == [
        (f"{path}:4: action 'Cutt' has no meaning in the lexicon (did you mean Cut?): generator "
        r"/[A-Za-z][A-Za-z_][A-Za-z0-9_]*/ supplied \y x.cutt(x,y), so its effects are unknown")]
    out = capsys.readouterr().out
    assert "divided(apple)" in out        # the known Cut still counts


def test_mind_observe_names_it_too(tmp_path):
    path = tmp_path / "unk.txt"
    path.write_text(STREAM)
    with pytest.warns(ReasoningWarning, match=rf"{path}: triplet 2: action 'Cutt' has no meaning in the "
                                              r"lexicon \(did you mean Cut\?\)") as record:
        Mind().observe(path)
    assert len([w for w in record if w.category is ReasoningWarning]) == 1     # not FinishedCut
