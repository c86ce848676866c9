"""Scene description: gerunds, the HMM/Viterbi quadruplet, realisation, ROUGE-1 against rouge-score."""
from __future__ import annotations

import json

import pytest

from reasoner.observations import Belief
from perception_plugins.language.describe import (Scene, describe, gerund, read_scenes, rouge1, viterbi)
from perception_plugins.language.stats import build_stats
from perception_plugins.language.vocabulary import ACTIONS, LanguageError, default_vocabulary

TEXT = """Cut the tomato with a knife in the kitchen. Slice the tomato on the board.
Stir the soup with a spoon in a bowl on the stove. Stir the pot on the stove.
Pour the milk from the pitcher into a cup on the table. Put the cup on the table.
"""


@pytest.fixture(scope="module")
def stats(tmp_path_factory, wn):
    folder = tmp_path_factory.mktemp("describe")
    (folder / "c.txt").write_text(TEXT, encoding="utf-8")
    return build_stats(default_vocabulary(), [folder / "c.txt"], use_wordnet=False, use_default_corpora=False,
                       cache=folder)


def test_gerunds_round_trip_through_morphy(wn):
    expected = {"cut": "cutting", "pour": "pouring", "transfer": "transferring", "spread": "spreading",
                "grip": "gripping", "stir": "stirring", "sprinkle": "sprinkling", "chop": "chopping",
                "peel": "peeling", "mix": "mixing", "slice": "slicing", "tie": "tying", "see": "seeing",
                "open": "opening", "whisk": "whisking", "dice": "dicing"}
    for verb, ing in expected.items():
        assert gerund(verb) == ing
        assert verb in wn.base_forms(ing, "v")
    assert set(ACTIONS) <= set(expected)


def test_rouge1_matches_rouge_score():
    scorer_mod = pytest.importorskip("rouge_score.rouge_scorer")
    scorer = scorer_mod.RougeScorer(["rouge1"], use_stemmer=False)
    pairs = [("A person is cutting the tomato with the knife.", "Someone cuts a tomato with a knife."),
             ("This is a kitchen.", "This is a kitchen."),
             ("the the the cat", "the cat sat on the mat"),
             ("Stirring, the pot!", "stir the pot on the stove"),
             ("", "nothing")]
    for cand, ref in pairs:
        theirs = scorer.score(ref, cand)["rouge1"]
        assert rouge1(cand, ref) == pytest.approx((theirs.precision, theirs.recall, theirs.fmeasure))


def test_viterbi_uses_the_corpus(stats):
    scene = Scene(Belief({"knife": 0.6, "spoon": 0.4}), Belief({"tomato": 0.7, "pot": 0.3}))
    q = viterbi(scene, stats)
    assert (q.tool, q.patient, q.verb) == ("knife", "tomato", "cut")
    # "on the table" is the corpus's most peaked scene/preposition pair: with no scene belief it wins
    assert (q.scene, q.preposition) == ("table", "on")
    seen = viterbi(Scene(scene.tool, scene.patient, scene=Belief({"kitchen": 0.9, "table": 0.1})), stats)
    assert (seen.scene, seen.preposition) == ("kitchen", "in")
    d = describe(Scene(Belief({"spoon": 0.9, "knife": 0.1}), Belief({"pot": 0.9, "tomato": 0.1}),
                       scene=Belief({"stove": 0.5, "kitchen": 0.5})), stats)
    assert d.sentence == "A person is stirring the pot with the spoon on the stove."
    plain = describe(Scene(Belief({"spoon": 0.9, "knife": 0.1}), Belief({"pot": 0.9, "tomato": 0.1})), stats,
                     use_corpus=False)
    assert plain.quadruplet.verb == sorted(ACTIONS)[0] or plain.quadruplet.verb in ACTIONS


def test_determiners_null_objects_and_scene_only(stats):
    d = describe(Scene(Belief({"none": 0.9, "knife": 0.1}), Belief({"cup": 0.5, "tomato": 0.3, "pot": 0.2}),
                       scene=Belief({"table": 1.0})), stats)
    assert d.quadruplet.tool is None and d.sentence.startswith("A person is ") and " a cup " in d.sentence
    assert "with" not in d.sentence
    weak = Belief({o: 0.2 for o in ("apple", "lemon", "tomato", "onion", "egg")})
    d = describe(Scene(weak, weak, scene=Belief({"kitchen": 0.9, "table": 0.1})), stats)
    assert d.sentence == "This is a kitchen."
    with pytest.raises(LanguageError, match="scene"):
        describe(Scene(weak, weak, scene=Belief({"moon": 1.0})), stats)


def test_read_scenes_from_visual_sentences_and_commands(tmp_path, stats):
    vs = {"type": "visual_sentence", "id": "a", "left_grasp": {"PoS": 1}, "left_object": {"knife": 1},
          "action": {"Cut": 0.5, "Stir": 0.5}, "right_grasp": {"PoP": 1}, "right_object": {"tomato": 1},
          "scene": {"kitchen": 1}}
    path = tmp_path / "in.jsonl"
    path.write_text(json.dumps(vs) + "\n")
    [scene] = read_scenes(path)
    assert scene.id == "a" and scene.action is None and scene.scene.p == {"kitchen": 1.0}
    path.write_text("Grasp_PoS(LeftHand, Knife), Grasp_PrS(RightHand, Tomato), Cut(Knife, Tomato)\n")
    [scene] = read_scenes(path)
    assert describe(scene, stats).quadruplet.verb == "cut"
    path.write_text("Grasp_PoS(LeftHand, Knife)\n")
    with pytest.raises(LanguageError, match="nothing to describe"):
        read_scenes(path)
    path.write_text("{\"type\": \"visual_sentence\"}\n")
    with pytest.raises(LanguageError) as info:
        read_scenes(path)
    assert info.value.line == 1
