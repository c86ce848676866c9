"""Corpus counting, LLR, P(v|n), P(a|o1,o2), eq. 7.1 and the statistics cache."""
from __future__ import annotations

import json
import math

import pytest

from reasoner.errors import MirrorError
from reasoner.observations import Belief
from perception_plugins.language.corpus import Matcher, Unit
from perception_plugins.language.stats import (action_given_objects, action_prior, build_stats, llr,
                                               p_verb_given_noun, rank_actions, verb_distribution)
from perception_plugins.language.vocabulary import LanguageError, default_vocabulary

pytestmark = pytest.mark.usefixtures("wn")

TEXT = """Cut the tomato with a knife. Slice the tomatoes with the knives.
Stir the soup with a spoon in a bowl. The knife is sharp.

Pour the milk from the pitcher into a cup. Stir the milk.
"""


def _build(tmp_path, text=TEXT, name="c.txt", **kw):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return build_stats(default_vocabulary(), [path], use_wordnet=False, use_default_corpora=False,
                       cache=tmp_path / "cache", **kw), path


def test_counts_are_sentence_cooccurrences_with_wordnet_widening(tmp_path):
    stats, _ = _build(tmp_path)
    assert stats.units == 6
    assert stats.n("object", "knife") == 3          # "knives" reduced by morphy
    assert stats.n("action", "cut") == 2            # "slice" is a hyponym of cut.v.01
    assert stats.n2(("object", "knife"), ("action", "cut")) == 2
    assert stats.n3("knife", "tomato", "cut") == 2
    assert stats.n3("tomato", "knife", "cut") == 2  # unordered pairs
    assert stats.n2(("object", "spoon"), ("action", "stir")) == 1
    assert stats.n("action", "stir") == 2
    assert stats.n3("cup", "pitcher", "pour") == 1
    assert p_verb_given_noun(stats, "cut", "knife") == pytest.approx(2 / 3)
    assert p_verb_given_noun(stats, "stir", "milk") == pytest.approx(1 / 2)
    assert p_verb_given_noun(stats, "cut", "salmon") == 0.0


def test_noun_verb_decisions(wn):
    matcher = Matcher(wn, default_vocabulary())
    tokens = ("the", "cut", "was", "deep", "to", "peel", "red", "skin", "stirring")
    pos = [matcher.pos_of(tokens, i, None) for i in range(len(tokens))]
    assert pos[1] == "n"            # after a determiner
    assert pos[5] == "v"            # after "to"
    assert pos[7] == "n"            # sense-tag counts favour the noun
    assert pos[8] == "v"            # an inflected verb form
    found, _ = matcher.classes_in(Unit(tokens, (None,) * len(tokens)))
    names = {matcher.classes[c].name for c in found}
    assert "peel" in names and "stir" in names and "cut" not in names


def test_llr_matches_nltk_likelihood_ratio():
    metrics = pytest.importorskip("nltk.metrics")
    measure = metrics.BigramAssocMeasures.likelihood_ratio
    for n_ii, n_i_, n__i, n in [(10, 30, 40, 1000), (1, 2, 3, 50), (5, 5, 5, 5), (3, 100, 200, 10000), (40, 50, 60, 100)]:
        ours = llr(n_ii, n_i_ - n_ii, n__i - n_ii, n - n_i_ - n__i + n_ii)
        assert abs(ours) == pytest.approx(measure(n_ii, (n_i_, n__i), n), rel=1e-9)
        expected = n_i_ * n__i / n
        assert (ours >= 0) == (n_ii >= expected)
    assert llr(0, 0, 0, 0) == 0.0


def test_action_distributions(tmp_path):
    stats, _ = _build(tmp_path)
    dist = action_given_objects(stats, "knife", "tomato")
    assert math.isclose(sum(dist.values()), 1.0)
    assert max(dist, key=dist.get) == "cut"
    assert action_given_objects(stats, "tomato", "knife") == dist
    assert max(action_given_objects(stats, "pitcher", "cup"), key=lambda a: action_given_objects(stats, "pitcher", "cup")[a]) == "pour"
    assert action_given_objects(stats, "none", "knife") == action_given_objects(stats, None, "knife")
    flat = action_given_objects(stats, None, None)
    assert len(set(round(v, 12) for v in flat.values())) == 1
    vd = verb_distribution(stats, "spoon")
    assert math.isclose(sum(vd.values()), 1.0) and max(vd, key=vd.get) == "stir"
    assert rank_actions(stats, "knife", "tomato")[0][0] == "cut"


def test_action_prior_is_eq_7_1(tmp_path):
    stats, _ = _build(tmp_path)
    actions = ("Cut", "Stir", "Pour")
    one_hot = action_prior(Belief({"Knife": 1.0}), Belief({"Tomato": 1.0}), actions, stats)
    direct = action_given_objects(stats, "knife", "tomato", actions)
    assert one_hot.p == pytest.approx({a: direct[a] for a in sorted(actions)})
    mixed = action_prior(Belief({"knife": 0.25, "spoon": 0.75}), Belief({"tomato": 0.5, "bowl": 0.5}), actions, stats)
    expect = {a: 0.0 for a in actions}
    for o1, p1 in (("knife", 0.25), ("spoon", 0.75)):
        for o2, p2 in (("tomato", 0.5), ("bowl", 0.5)):
            for a, p in action_given_objects(stats, o1, o2, actions).items():
                expect[a] += p * p1 * p2
    assert mixed.p == pytest.approx(expect)
    with pytest.raises(LanguageError):
        action_prior(Belief({"knife": 1.0}), Belief({"tomato": 1.0}), (), stats)


def test_cache_hit_and_invalidation(tmp_path):
    first, path = _build(tmp_path)
    assert not first.cached
    second, _ = _build(tmp_path)
    assert second.cached and second.key == first.key
    assert second.single == first.single and second.triple == first.triple
    third, _ = _build(tmp_path, TEXT + "Chop the onion with a knife.\n")
    assert not third.cached and third.key != first.key and third.units == first.units + 1
    cache_file = next((tmp_path / "cache").glob(f"stats-{third.key[:32]}.json"))
    cache_file.write_text("{not json", encoding="utf-8")
    fourth, _ = _build(tmp_path, TEXT + "Chop the onion with a knife.\n")
    assert not fourth.cached and fourth.single == third.single
    assert json.loads(cache_file.read_text())["key"] == third.key


@pytest.mark.parametrize("content, message", [
    (b"\x00\x01binary", "binary"),
    (b"caf\xe9 au lait", "UTF-8"),
    (b"", "empty corpus"),
    (b"  12 34 ... !!", "empty corpus"),
])
def test_bad_corpora_are_clear_errors(tmp_path, content, message):
    bad = tmp_path / "bad.txt"
    bad.write_bytes(content)
    with pytest.raises(MirrorError, match=message):
        build_stats(default_vocabulary(), [bad], use_wordnet=False, use_default_corpora=False, cache=tmp_path)
    assert not list(tmp_path.glob("stats-*.json"))


def test_missing_corpus_and_unknown_words(tmp_path):
    with pytest.raises(LanguageError, match="no such corpus"):
        build_stats(default_vocabulary(), [tmp_path / "nope.txt"], use_wordnet=False, cache=False)
    (tmp_path / "empty").mkdir()
    with pytest.raises(LanguageError, match="no \\*.txt"):
        build_stats(default_vocabulary(), [tmp_path / "empty"], use_wordnet=False, cache=False)
    stats, _ = _build(tmp_path)
    with pytest.raises(LanguageError, match="no statistics"):
        action_given_objects(stats, "xyzzyq", "knife")
    from perception_plugins.language.vocabulary import from_wordnet
    from reasoner.wordnet import open_wordnet
    with pytest.raises(LanguageError, match="WordNet does not know"):
        from_wordnet(open_wordnet(), "xyzzyq", "object")
    mug = from_wordnet(open_wordnet(), "mug", "object")
    assert "mug" in mug.lemmas and mug.kind == "object"


@pytest.mark.slow
def test_default_statistics_from_wordnet_glosses(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("MIRROR_CACHE", str(tmp_path_factory.mktemp("cache")))
    monkeypatch.setenv("MIRROR_LANGUAGE_CORPORA", str(tmp_path_factory.mktemp("nocorpora")))
    stats = build_stats()
    assert stats.units > 150_000 and stats.sources[0].startswith("wordnet:")
    for tool, obj, action in (("knife", "tomato", "cut"), ("spoon", "bowl", "stir"), ("pitcher", "cup", "pour")):
        assert rank_actions(stats, tool, obj)[0][0] == action
    assert build_stats().cached


def test_action_prior_is_a_convex_mixture(tmp_path):
    from hypothesis import given, settings, strategies as st
    stats, _ = _build(tmp_path)
    objects = ["knife", "spoon", "tomato", "bowl", "cup", "pitcher", "milk"]
    actions = ("cut", "stir", "pour", "chop")
    table = {(a, b): action_given_objects(stats, a, b, actions) for a in objects for b in objects}
    weights = st.dictionaries(st.sampled_from(objects), st.floats(0.01, 10), min_size=1, max_size=4)

    @settings(max_examples=60, deadline=None)
    @given(weights, weights)
    def check(left, right):
        prior = action_prior(Belief(left), Belief(right), actions, stats)
        assert sum(prior.p.values()) == pytest.approx(1.0)
        for a in actions:
            values = [table[(o1, o2)][a] for o1 in left for o2 in right]
            assert min(values) - 1e-9 <= prior.p[a] <= max(values) + 1e-9
    check()
