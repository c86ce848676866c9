"""A lexicon file's entries that load but that a typo probably made get a warning with
FILE:LINE:COLUMN (issue 23, F items 5, 6, 11): a free variable, a new atomic category
(``Np``), an action's meaning under a category that is no action category."""
from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from reasoner import Mind
from reasoner.ccg import Lexicon
from reasoner.ccg.lexicon import LexiconWarning, entry_warnings
from reasoner.errors import ReasoningError

SEED = Path(__file__).parents[2] / "corpora" / "maniac" / "seed.ccg"
LINES = [f'include "{SEED}"',
         r"slice := (AP\NP)/NP : \y.\x.slice(x,z) -> divided(y)",
         r"peel := (AP\NP)/Np : \y.\x.peel(x,y) -> peeled(y)",
         r"dice := (S\NP)/NP : \y.\x.dice(x,y) -> divided(y)"]


def _load(path):
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        lexicon = Lexicon.load(path)
    assert all(w.category is LexiconWarning for w in got)
    return lexicon, [str(w.message) for w in got]


def test_typos_in_a_lexicon_file_are_named_with_their_place(tmp_path):
    path = tmp_path / "typos.ccg"
    path.write_text("\n".join(LINES) + "\n")
    lexicon, got = _load(path)
    assert len(lexicon.entries_for("slice")) == 1          # loaded all the same
    src = str(path)
    assert got == [
        (f"{src}:2:37: slice's meaning \\y x.(slice(x,z) -> divided(y)) has the free variable z: no λ binds it; "
        "bound: y, x (a typo? a one-letter name is a variable)"),
        (f"{src}:3:17: the atomic category 'Np' in peel's entry is new: no other entry or 'type' line of the "
        "lexicon uses it (did you mean NP?)"),
        (f"{src}:3:9: peel's meaning \\y x.(peel(x,y) -> peeled(y)) is an action's, but its category "
        "(AP\\NP)/Np is no action category, so the planner will not use it: an action's category is AP "
        "after its NP arguments, e.g. (AP\\NP)/NP"),
        (f"{src}:4:10: the atomic category 'S' in dice's entry is new: no other entry or 'type' line of the "
        "lexicon uses it"),
        (f"{src}:4:9: dice's meaning \\y x.(dice(x,y) -> divided(y)) is an action's, but its category "
        "(S\\NP)/NP is no action category, so the planner will not use it: an action's category is AP "
        "after its NP arguments, e.g. (AP\\NP)/NP")]
    # the REPL's question for one entry it adds: the same check
    [peel] = lexicon.entries_for("peel")
    assert [w.split(": ", 1)[1] for w in entry_warnings(lexicon, [peel])] == [got[1].split(": ", 1)[1], got[2].split(": ", 1)[1]]


def test_shipped_lexicons_load_without_warnings():
    root = Path(__file__).parents[2] / "corpora"
    for path in sorted(root.rglob("*.ccg")):
        assert _load(path)[1] == [], path


def test_a_skipped_action_is_named_where_it_is_asked_for(tmp_path):
    path = tmp_path / "typos.ccg"
    path.write_text("\n".join(LINES[:2]) + "\n")
    with pytest.warns(LexiconWarning, match="free variable z"):
        mind = Mind(lexicon=Lexicon.load(path))
    with pytest.raises(ReasoningError, match=rf"no action 'slice' in the domain; its entry slice := .* at "
                                             rf"{path}:2 .*must take each λ-bound variable.* was skipped"):
        mind.plan("divided(cucumber)", objects=["knife", "cucumber"], actions=["slice"])
