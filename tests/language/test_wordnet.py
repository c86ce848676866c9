"""reasoner.wordnet against NLTK's WordNetCorpusReader (the oracle) on the same database."""
from __future__ import annotations

import random

import pytest

from reasoner.errors import MirrorError
from reasoner.wordnet import WordNet, WordNetError, open_wordnet

WORDS = ["knife", "knives", "cut", "cutting", "slicing", "sliced", "tongs", "cup", "mugs", "bowl",
         "stir", "stirred", "pour", "poured", "pitcher", "tomatoes", "peanut_butter", "cream cheese",
         "spatula", "whisk", "peel", "peeling", "chopped", "mixes", "spread", "sprinkled", "grip",
         "better", "best", "went", "geese", "mice", "running", "oxen", "fish", "children", "xyzzy"]


def test_synsets_match_nltk(wn, nltk_wn):
    for word in WORDS:
        for pos in (None, "n", "v", "a", "r"):
            ours = [s.name for s in wn.synsets(word, pos)]
            theirs = [s.name() for s in nltk_wn.synsets(word.replace(" ", "_"), pos)]  # we also accept spaces
            assert ours == theirs, (word, pos)


def test_morphy_matches_nltk(wn, nltk_wn):
    for word in WORDS + ["dicing", "dices", "boxes", "churches", "wolves", "happier", "ladies"]:
        for pos in (None, "n", "v", "a", "r"):
            assert wn.morphy(word.replace(" ", "_"), pos) == nltk_wn.morphy(word.replace(" ", "_"), pos), (word, pos)


def _sample(wn, pos, k, seed):
    offsets = sorted({o for entry in wn.index.values() for o in entry.get(pos, ())})
    return [wn.synset_at(pos, o) for o in random.Random(seed).sample(offsets, k)]


@pytest.mark.slow
@pytest.mark.parametrize("pos", ["n", "v", "a", "r"])
def test_synset_fields_and_relations_match_nltk(wn, nltk_wn, pos):
    for s in _sample(wn, pos, 150, seed=7):
        t = nltk_wn.synset_from_pos_and_offset(pos, s.offset)
        assert s.name == t.name()
        assert s.pos == t.pos()
        assert s.lemmas == tuple(t.lemma_names())
        assert s.definition == t.definition()
        assert s.examples == tuple(t.examples())
        assert s.lexname == t.lexname()
        # NLTK keeps related synsets in a set (arbitrary order); ours are sorted by name
        assert [x.name for x in wn.hypernyms(s)] == sorted(x.name() for x in t.hypernyms())
        assert [x.name for x in wn.hyponyms(s)] == sorted(x.name() for x in t.hyponyms())
        assert [x.name for x in wn.instance_hypernyms(s)] == sorted(x.name() for x in t.instance_hypernyms())
        assert wn.synset(s.name) == s


@pytest.mark.slow
@pytest.mark.parametrize("pos", ["n", "v"])
def test_paths_closures_similarity_match_nltk(wn, nltk_wn, pos):
    sample = _sample(wn, pos, 40, seed=11)
    for s in sample:
        t = nltk_wn.synset(s.name)
        ours_paths = [[x.name for x in p] for p in wn.hypernym_paths(s)]
        assert sorted(ours_paths) == sorted([x.name() for x in p] for p in t.hypernym_paths())
        ours = {x.name for x in wn.hyponyms_to_depth(s, 3)}
        theirs = {x.name() for x in t.closure(lambda y: y.hyponyms() + y.instance_hyponyms(), depth=3)}
        assert ours == theirs
    for a, b in zip(sample, sample[1:]):
        assert wn.path_similarity(a, b) == nltk_wn.synset(a.name).path_similarity(nltk_wn.synset(b.name))
        assert [x.name for x in wn.lowest_common_hypernyms(a, b)] == \
               [x.name() for x in nltk_wn.synset(a.name).lowest_common_hypernyms(nltk_wn.synset(b.name))]


def test_kitchen_queries(wn):
    cut = wn.synset("cut.v.01")
    assert wn.is_under(wn.synset("slice.v.03"), cut)
    assert wn.is_under(wn.synset("dice.v.01"), cut)
    assert not wn.is_under(wn.synset("stir.v.01"), cut)
    assert "mug" in {l for s in wn.hyponyms_to_depth(wn.synset("cup.n.01"), 3) for l in s.lemmas} or \
        "mug" in {l for s in wn.hyponyms_to_depth(wn.synset("container.n.01"), 3) for l in s.lemmas}
    assert wn.morphy("slicing", "v") == "slice"
    assert wn.base_forms("knives", "n") == ("knife",)


def test_unknown_words_and_bad_names(wn):
    assert wn.synsets("xyzzyq") == ()
    assert wn.morphy("xyzzyq") is None
    for bad in ("cut", "cut.x.01", "cut.v.99", "nonexistentword.n.01", ".n.01"):
        with pytest.raises(WordNetError):
            wn.synset(bad)
    assert issubclass(WordNetError, MirrorError)


def test_missing_database_is_a_clear_error(tmp_path):
    with pytest.raises(WordNetError, match="wordnet-base"):
        WordNet(tmp_path / "nowhere")
    (tmp_path / "index.noun").write_text("")
    with pytest.raises(WordNetError, match="data.noun|index.verb"):
        WordNet(tmp_path)


def test_malformed_index_line_names_file_and_line(tmp_path):
    for name in ("noun", "verb", "adj", "adv"):
        (tmp_path / f"index.{name}").write_text("  1 licence header\nknife n 3 1 @ 3 3 00000001\n")
        (tmp_path / f"data.{name}").write_text("")
    with pytest.raises(WordNetError, match=r"index.noun:2"):
        WordNet(tmp_path).synsets("knife")


def test_open_wordnet_is_shared(wn):
    assert open_wordnet() is open_wordnet()
    assert open_wordnet().synset("knife.n.01") == wn.synset("knife.n.01")


def test_word_level_helpers(wn, nltk_wn):
    assert wn.word_is_a("slicing", "cut.v.01") and wn.word_is_a("dice", "cut.v.01")
    assert not wn.word_is_a("stir", "cut.v.01")
    assert "pare" in wn.synonyms("peel", "v") and "peel" not in wn.synonyms("peel", "v")
    for a, b in (("slice", "cut"), ("stir", "mix"), ("knife", "spoon"), ("pour", "chop")):
        theirs = max((x.path_similarity(y) or 0.0) for x in nltk_wn.synsets(a, "v" if a != "knife" else "n")
                     for y in nltk_wn.synsets(b, "v" if b != "spoon" else "n"))
        assert wn.word_similarity(a, b, "v" if a != "knife" else "n") == pytest.approx(theirs)
    assert wn.word_similarity("xyzzyq", "cut") == 0.0
