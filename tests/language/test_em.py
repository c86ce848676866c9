"""EM over tools and actions, k-means, the supervised classifier, and feature files."""
from __future__ import annotations

import json

import numpy as np
import pytest

from perception_plugins.language import em as E
from perception_plugins.language.vocabulary import LanguageError

PAIRS = [("knife", "cut"), ("knife", "chop"), ("spoon", "stir"), ("pitcher", "pour"), ("whisk", "mix"), ("tongs", "grip")]
TOOLS = sorted({t for t, _ in PAIRS})
ACTIONS = sorted({a for _, a in PAIRS})


def _language(tools, actions, strength=0.8):
    """A language table that knows the pairs (the corpus's role), softened by ``strength``."""
    table = np.full((len(tools), len(actions)), (1 - strength) / len(actions))
    for t, a in PAIRS:
        if t not in tools:
            continue
        table[tools.index(t), actions.index(a)] += strength / sum(1 for u, _ in PAIRS if u == t)
    return table / table.sum(axis=1, keepdims=True)


def _fs(tmp_path, **kw):
    path = tmp_path / "features.jsonl"
    E.write_features(path, E.generate(PAIRS, TOOLS, seed=3, **kw))
    return E.as_arrays(E.read_features(path), ACTIONS)


def test_feature_file_round_trip(tmp_path):
    videos = E.generate(PAIRS, TOOLS, videos_per_pair=4, dim=5, seed=1)
    path = E.write_features(tmp_path / "f.jsonl", videos)
    back = E.read_features(path)
    assert [v.id for v in back] == [v.id for v in videos] and back[0].features == videos[0].features
    assert {v.split for v in back} == {"train", "test"}
    fs = E.as_arrays(back, ACTIONS)
    assert fs.F.shape == (24, 5) and np.allclose(fs.PI.sum(axis=1), 1.0)
    assert set(fs.labels) == set(range(len(ACTIONS)))


def test_em_learns_and_language_helps(tmp_path):
    fs = _fs(tmp_path, videos_per_pair=12, dim=8, spread=0.9)
    PL = _language(list(fs.tools), ACTIONS)
    result = E.em(fs, PL, iterations=15)
    assert len(result.accuracy) == 15
    assert result.accuracy[-1] > 0.6
    semi = E.em(fs, PL, iterations=15, semi_supervised=True)
    assert semi.accuracy[-1] >= result.accuracy[-1] - 0.05
    flat = E.em(fs, np.full_like(PL, 1.0 / PL.shape[1]), iterations=15)
    assert result.accuracy[-1] > flat.accuracy[-1]  # without language the labels are arbitrary
    km = E.kmeans_accuracy(fs, len(ACTIONS))
    assert 0.0 <= km <= 1.0
    assert E.supervised(fs, PL, "svm", True) > E.supervised(fs, PL, "svm", False) - 0.05
    assert 0.0 <= E.supervised(fs, PL, "nb", True) <= 1.0


def test_summary_keys(tmp_path):
    fs = _fs(tmp_path, videos_per_pair=6, dim=4)
    out = E.summary(fs, _language(list(fs.tools), ACTIONS), ACTIONS, iterations=3)
    assert set(out) >= {"em_unsupervised", "em_semi_supervised", "kmeans", "svm_language", "svm_features_only"}
    json.dumps(out)


@pytest.mark.parametrize("line, message", [
    ('{"features": [1, 2], "tools": {}}', "tools"),
    ('{"features": [], "tools": {"knife": 1}}', "non-empty"),
    ('{"features": [1, "x"], "tools": {"knife": 1}}', "bad feature row"),
    ('{"features": [1, 2], "tools": {"knife": -1}}', "non-negative"),
    ('{"features": [1, 2], "tools": {"knife": 1}, "split": "dev"}', "split"),
    ("not json", "bad feature row"),
])
def test_bad_feature_rows(tmp_path, line, message):
    path = tmp_path / "bad.jsonl"
    path.write_text('{"features": [0, 0], "tools": {"knife": 1}}\n' + line + "\n")
    with pytest.raises(LanguageError, match=message) as info:
        E.read_features(path)
    assert info.value.line == 2


def test_bad_feature_files(tmp_path):
    path = tmp_path / "f.jsonl"
    path.write_text('{"features": [0, 0], "tools": {"knife": 1}}\n{"features": [0, 0, 1], "tools": {"knife": 1}}\n')
    with pytest.raises(LanguageError, match="3 features"):
        E.read_features(path)
    path.write_text("\n")
    with pytest.raises(LanguageError, match="no videos"):
        E.read_features(path)
    path.write_text('{"features": [0], "tools": {"knife": 1}, "action": "juggle"}\n')
    with pytest.raises(LanguageError, match="juggle"):
        E.as_arrays(E.read_features(path), ACTIONS)
    path.write_text('{"features": [0], "tools": {"knife": 1}, "action": "cut"}\n')
    fs = E.as_arrays(E.read_features(path), ACTIONS)
    with pytest.raises(LanguageError, match="semi-supervised"):
        E.em(fs, _language(list(fs.tools), ACTIONS), semi_supervised=True)
    with pytest.raises(LanguageError, match="train"):
        E.supervised(fs, _language(list(fs.tools), ACTIONS))
