"""Unseen test words borrowing entries from their WordNet relatives (the real WordNet 3.0)."""
import pytest

from reasoner.ccg.category import parse_category
from reasoner.spf import TypeHierarchy, read_logical_form, same_meaning
from reasoner.ccg.generalize import Borrower, is_generalised
from reasoner.ccg.lexicon import LexicalEntry
from reasoner.ccg.online import Model, Settings, predict
from reasoner.ccg.online import lexicon_of as Lexicon
from reasoner.wordnet import WordNet, WordNetError

H = TypeHierarchy.parse("(\n(i e)\n(lo e)\n(s lo)\n(c lo)\n(r lo)\n)")


@pytest.fixture(scope="module")
def wn():
    try:
        return WordNet()
    except WordNetError as e:   # the project's setup installs it; say so if it is missing
        pytest.skip(f"WordNet database not installed: {e}")


def entry(words, cat, text):
    return LexicalEntry(words, parse_category(cat), read_logical_form(text, H), provenance="seed")


@pytest.fixture(scope="module")
def lexicon():
    return Lexicon([
        entry("which", "S/NP", "(lambda $0:e $0)"),
        entry("states", "S/(S\\NP)",
              "(lambda $0:<e,t> (lambda $1:e (and:<t*,t> (state:<s,t> $1) ($0 $1))))"),
        entry("borders", "(S\\NP)/NP",
              "(lambda $0:e (lambda $1:e (next_to:<lo,<lo,t>> $1 $0)))"),
        entry("city", "N", "city:<c,t>"),
        entry("texas", "NP", "texas:s"),
        entry("new york", "NP", "new_york:s"),
    ])


def test_relatives_are_inflections_then_synonyms(wn, lexicon):
    b = Borrower(lexicon, {}, wn)
    assert b.relatives("border") == ["borders"]          # another inflection of "border"
    assert b.relatives("adjoin") == ["borders"]          # shares a synset with "border"
    assert b.relatives("metropolis") == ["city"]
    assert b.relatives("zzyzx") == []
    assert b.unknown("which states adjoin new york".split()) == ["adjoin"]   # "new" is covered


def test_borrowed_entries_cost_more_than_their_source(wn, lexicon):
    src = lexicon.phrase(("borders",))[0]
    b = Borrower(lexicon, {src: 0.75}, wn, cost=1.0)
    entries, weights = b.borrow("which states adjoin texas".split())
    assert [e.words for e in entries] == [("adjoin",)]
    assert entries[0].provenance == "generalised from borders via WordNet (relative)"
    assert is_generalised(entries[0]) and entries[0].semantics == src.semantics
    assert weights[entries[0]] == pytest.approx(-0.25)
    assert b.borrow("which states borders texas".split()) == ([], {})   # nothing unseen


def test_predict_reads_an_unseen_verb_through_its_synonym(wn, lexicon):
    gold = read_logical_form(
        "(lambda $0:e (and:<t*,t> (state:<s,t> $0) (next_to:<lo,<lo,t>> $0 texas:s)))", H)
    for on in (True, False):
        m = Model(lexicon, {"SKIP": -2.0}, H, Settings(wordnet=on, backoff=False))
        it = predict(m, "which states adjoin texas".split())
        assert (it is not None and same_meaning(it.sem, gold)) is on


def test_without_wordnet_predict_warns_once_and_skips_unseen_words(lexicon, monkeypatch, tmp_path):
    monkeypatch.setenv("MIRROR_WORDNET", str(tmp_path))       # an empty folder: no database
    m = Model(lexicon, {"SKIP": -2.0}, H, Settings(wordnet=True, backoff=False))
    with pytest.warns(UserWarning, match="WordNet database file .* is missing"):
        it = predict(m, "which states adjoin texas".split())
    assert m.borrower is False and (it is None or "next_to" not in str(it.sem))
