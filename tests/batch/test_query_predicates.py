"""A tree-bank formula naming a predicate no stored fact has, or another arity, warns with
did-you-mean instead of answering nothing in silence; a question it cannot read names <query>
(issue 23, F item 15)."""
from __future__ import annotations

import warnings

import pytest

from reasoner.batch import TreeBankDB
from reasoner.errors import ParseError


@pytest.fixture
def db(tmp_path):
    finals = {"e1": ["divided(cucumber)", "cut(knife,cucumber)"], "e2": ["on(cup,table)"]}
    bank = TreeBankDB(tmp_path / "tb.sqlite")
    bank.add_many([({"mirror_batch": 1, "key": k, "plugin": "replay", "observations": [],
                     "episode": {"trees": [], "semantics": [], "hidden": [], "final": f}}, f"{k}.txt")
                   for k, f in finals.items()])
    with bank:
        yield bank


def test_unknown_predicate_and_arity_warn(db):
    with pytest.warns(UserWarning, match=r"no fact of the tree bank has the predicate 'divded'; did you mean "
                                         r"divided\? \(known: cut, divided, on\)"):
        assert db.query("exists x. divded(x)").rows == ()
    with pytest.warns(UserWarning, match=r"divided takes 1 argument in the tree bank's facts, not 2"):
        assert db.query("divided(x,y)").rows == ()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert [r[0] for r in db.query("divided(x)").rows] == ["e1"]


def test_an_unreadable_question_names_the_query(db):
    with pytest.raises(ParseError, match=r"^<query>:1:5: "):
        db.query("how many cuts")
