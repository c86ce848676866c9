import pytest

from reasoner.ccg import Lexicon
from reasoner.ccg.generalize import generalise, parse_generalised

from .conftest import wordnet_or_skip

LEARNED = r"""
combinators > < >B <B >T <T
type N : e
type NP : e
type AP : t
start AP
unary N => NP
cutting := (AP\NP)/NP : \y.\x.(cutting(x,y) -> divided(y)) @ 5.0
pushing := (AP\NP)/NP : \y.\x.(pushing(x,y) -> moved(y)) @ 4.0
stirring := (AP\NP)/NP : \y.\x.stirring(x,y) @ 3.0
generator /[Oo]bject_[0-9]+/ := N : <lower> @ -1.0
"""


@pytest.fixture(scope="module")
def wn():
    return wordnet_or_skip()


@pytest.mark.parametrize("verb, source, meaning", [
    ("slicing", "cutting", "slicing(object_1,object_2) -> divided(object_2)"),
    ("dicing", "cutting", "dicing(object_1,object_2) -> divided(object_2)"),
    ("shoving", "pushing", "shoving(object_1,object_2) -> moved(object_2)"),
])
def test_wordnet_neighbour_lends_its_entry(wn, verb, source, meaning):
    lex = Lexicon.from_text(LEARNED)
    parses, used = parse_generalised(lex, f"object_1 {verb} object_2", wordnet=wn)
    assert str(parses[0].semantics) == meaning
    (g,) = [u for u in used if u.relation != "segment"]
    assert g.source == source and g.relation == "hyponym"
    assert g.entry.weight < best_weight(lex, source)        # at a lower weight
    assert {u.word for u in used if u.relation == "segment"} == {"object_1", "object_2"}


def best_weight(lex, word):
    return max(e.weight for e in lex.entries if e.word == word)


def test_unrelated_word_gets_the_bare_template(wn):
    lex = Lexicon.from_text(LEARNED)
    parses, used = parse_generalised(lex, "object_1 blorping object_2", wordnet=wn)
    assert str(parses[0].semantics) == "blorping(object_1,object_2)"
    assert [u.relation for u in used if u.relation != "segment"] == ["template"]


def test_known_words_are_untouched(wn):
    lex = Lexicon.from_text(LEARNED)
    same, made = generalise(lex, ["cutting"], wordnet=wn)
    assert made == () and same is lex
