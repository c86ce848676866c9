"""The language plugin over the shipped visual sentences, read from JSON (issue 23, F item 1).

A VisualSentence read from JSONL is built by ``observations.visual_sentence_from_json`` without
pydantic's per-field validation; its fields set must be the mutable set pydantic makes, or
``model_copy(update=...)`` (the plugin's rescoring, and anyone's code) fails."""
from __future__ import annotations

from pathlib import Path

from perception_plugins.language.plugin import LanguagePlugin
from perception_plugins.language.stats import action_prior, build_stats
from perception_plugins.language.vocabulary import (
    NULL_LABELS,
    canonical,
    default_vocabulary,
)
from reasoner.observations import (
    Belief,
    VisualSentence,
    belief_from_json,
    visual_sentence_from_json,
)
from reasoner.streams import read_visual_sentences

SHIPPED = Path(__file__).parents[2] / "corpora" / "sequences" / "visual_sentences.jsonl"


def test_model_copy_of_a_sentence_read_from_json():
    first = next(iter(read_visual_sentences(SHIPPED)))
    assert first.id == "cut_tofu"
    other = Belief({"Stir": 1.0})
    copied = first.model_copy(update={"action": other})
    assert copied.action == other and copied.left_object == first.left_object and first.action != other
    # each value has its own fields set: updating one copy leaves the next record's untouched
    a = visual_sentence_from_json({"left_grasp": {"PoS": 1.0}, "left_object": {"knife": 1.0},
                                   "action": {"Cut": 1.0}, "right_grasp": {"PoP": 1.0},
                                   "right_object": {"tomato": 1.0}})
    b = visual_sentence_from_json({"left_grasp": {"PoS": 1.0}, "left_object": {"knife": 1.0},
                                   "action": {"Cut": 1.0}, "right_grasp": {"PoP": 1.0},
                                   "right_object": {"tomato": 1.0}})
    a.model_copy(update={"id": "x"})
    assert b.model_fields_set == a.model_fields_set and "id" not in b.model_fields_set
    assert belief_from_json({"x": 1.0}).model_copy(update={"p": {"y": 1.0}}).p == {"y": 1.0}


def test_language_plugin_rescores_the_shipped_file(tmp_path, monkeypatch, wn):
    """The plugin over the shipped file, as ``mirror observe language`` runs it; the statistics
    from a one-line corpus and no WordNet glosses (the full build takes a minute)."""
    text = tmp_path / "c.txt"
    text.write_text("Cut the tofu with a knife. Stir the bowl with a spoon. Chop the onion.\n")
    import perception_plugins.language.plugin as mod
    memo = {}

    def small_stats(objects=(), actions=(), corpora=()):
        vocab = default_vocabulary()
        extra = {"object": sorted({canonical(o) for o in objects if canonical(o) not in NULL_LABELS
                                   and not vocab.has(o, "object")}),
                 "action": sorted({canonical(a) for a in actions if not vocab.has(a, "action")})}
        key = (tuple(extra["object"]), tuple(extra["action"]))
        if key not in memo:
            memo[key] = build_stats(vocab.extended(wn, {k: v for k, v in extra.items() if v}), [text],
                                    use_wordnet=False, use_default_corpora=False, cache=False)
        return memo[key]

    monkeypatch.setattr(mod, "stats_for", small_stats)
    read = list(read_visual_sentences(SHIPPED))
    out = list(LanguagePlugin().observe(SHIPPED))      # one pass: the plugin's scoring is ~1 s a sentence
    assert [o.id for o in out] == [v.id for v in read] and len(out) == len(read) > 2
    assert all(isinstance(o, VisualSentence) and o.right_object == v.right_object
               and o.left_grasp == v.left_grasp for o, v in zip(out, read, strict=True))
    first = read[0]
    actions = tuple(first.action.p)
    stats = small_stats(list(first.left_object.p) + list(first.right_object.p), actions)
    assert out[0].action == action_prior(first.left_object, first.right_object, actions, stats)
    [combined] = LanguagePlugin().observe(read[:1], mode="combine")
    assert set(combined.action.p) == set(actions) and combined.id == first.id
