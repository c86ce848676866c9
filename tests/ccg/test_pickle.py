"""Lexicons, entries and their type infos pickle (issue 24 §4): workers get lexicons as
values, not text to re-parse; a lexicon pickled by another version is a clear error."""
import pickle

import pytest

from reasoner.ccg import Lexicon, parse
from reasoner.ccg import lexicon as lexicon_module
from reasoner.errors import LexiconError
from reasoner.logic import FunctionType

SEED = "corpora/maniac/seed.ccg"
POLY = r"""
combinators > <
id := X/X : \f.f
thing := X : thing
"""


def test_a_lexicon_round_trips_and_parses_the_same():
    lex = Lexicon.load(SEED)
    back = pickle.loads(pickle.dumps(lex))
    assert back == lex and back.source == lex.source
    assert [e.type_info is not None for e in back.entries] == [e.type_info is not None for e in lex.entries]
    want = [(str(p.semantics), p.probability) for p in parse(lex, "knife cut cucumber")]
    assert [(str(p.semantics), p.probability) for p in parse(back, "knife cut cucumber")] == want


def test_an_entry_pickles_with_fresh_type_variables():
    lex = Lexicon.from_text(POLY)
    (e,) = [x for x in lex.entries if x.word == "id"]
    assert e.type_info.vars                        # an unconstrained atom: a polymorphic type
    back = pickle.loads(pickle.dumps(e))
    assert back == e
    t = back.type_info.type                         # <?a,?a>, as before, in fresh variables
    assert isinstance(t, FunctionType) and t.arg == t.res and back.type_info.vars == {t.arg}
    # variables are process-unique numbers: an unpickled info gets new ones, never another's
    assert not (back.type_info.vars & e.type_info.vars)
    assert str(parse(pickle.loads(pickle.dumps(lex)), "id thing", k=1)[0].semantics) == "thing"


def unpickling_another_version(value, monkeypatch) -> str:
    """The error message of loading ``value`` as pickled by lexicon pickle format 0."""
    monkeypatch.setattr(lexicon_module, "PICKLE_FORMAT", 0)
    old = pickle.dumps(value)
    monkeypatch.undo()
    with pytest.raises(LexiconError) as info:
        pickle.loads(old)
    return info.value.message


def test_a_lexicon_pickled_by_another_version_names_both(monkeypatch):
    msg = unpickling_another_version(Lexicon.from_text(POLY), monkeypatch)
    assert "lexicon pickle format 0" in msg and f"lexicon pickle format {lexicon_module.PICKLE_FORMAT}" in msg
    assert "re-learn it" in msg
