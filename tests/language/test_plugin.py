"""The ``language`` perception plugin: eq. 7.1 action beliefs for visual sentences."""
from __future__ import annotations

import pytest

from reasoner.observations import Belief, VisualSentence
from perception_plugins.language.plugin import LanguagePlugin
from perception_plugins.language.stats import action_prior, build_stats
from perception_plugins.language.vocabulary import LanguageError, default_vocabulary


def _vs(action):
    return VisualSentence(left_grasp=Belief({"PoS": 1.0}), left_object=Belief({"knife": 0.8, "spoon": 0.2}),
                          action=Belief(action), right_grasp=Belief({"PoP": 1.0}),
                          right_object=Belief({"tomato": 1.0}), id="v1")


def test_replace_and_combine(tmp_path, monkeypatch, wn):
    corpus = tmp_path / "corpora"
    corpus.mkdir()
    monkeypatch.setenv("MIRROR_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("MIRROR_LANGUAGE_CORPORA", str(corpus))
    text = tmp_path / "c.txt"
    text.write_text("Cut the tomato with a knife. Stir the soup with a spoon.\n")
    plugin = LanguagePlugin()
    assert plugin.name == "language" and plugin.api_version == 1
    stats = build_stats(default_vocabulary(), [text], use_wordnet=False, use_default_corpora=False, cache=False)
    vision = {"Cut": 0.2, "Stir": 0.8}
    import perception_plugins.language.plugin as mod
    monkeypatch.setattr(mod, "stats_for", lambda *a, **k: stats)
    [out] = plugin.observe([_vs(vision)])
    expected = action_prior(Belief({"knife": 0.8, "spoon": 0.2}), Belief({"tomato": 1.0}), ("Cut", "Stir"), stats)
    assert out.action == expected and out.id == "v1" and out.left_object == _vs(vision).left_object
    [both] = plugin.observe([_vs(vision)], mode="combine")
    raw = {a: expected.p[a] * vision[a] for a in vision}
    assert both.action.p == pytest.approx({a: v / sum(raw.values()) for a, v in raw.items()})
    with pytest.raises(LanguageError, match="mode"):
        list(plugin.observe([_vs(vision)], mode="bogus"))
    with pytest.raises(LanguageError, match="unknown option"):
        list(plugin.observe([_vs(vision)], colour="red"))
