"""perception_plugins.cachedir: the one cache-folder rule and the one key of what an artefact is made from."""
from __future__ import annotations

import pytest

from perception_plugins.cachedir import source_key, user_cache_dir


def test_cache_folder_rule(monkeypatch, tmp_path):
    monkeypatch.setenv("MIRROR_CACHE", str(tmp_path))
    assert user_cache_dir("lab") == tmp_path / "lab"
    monkeypatch.setenv("MIRROR_CACHE", "")
    assert user_cache_dir("lab").parts[-3:] == (".cache", "mirror", "lab")
    for bad in ("", ".", "..", "a/b"):
        with pytest.raises(ValueError):
            user_cache_dir(bad)


def test_source_key_changes_with_each_input(tmp_path):
    (tmp_path / "a.txt").write_bytes(b"one")
    (tmp_path / "b.txt").write_bytes(b"two")
    key = source_key("model-v1 n=3", tmp_path, ["a.txt", "b.txt"], ["numpy"])
    assert key == source_key("model-v1 n=3", tmp_path, ["a.txt", "b.txt"], ["numpy"])
    assert len(key) == 64 and int(key, 16) >= 0
    assert key != source_key("model-v1 n=4", tmp_path, ["a.txt", "b.txt"], ["numpy"])      # parameters
    assert key != source_key("model-v1 n=3", tmp_path, ["b.txt", "a.txt"], ["numpy"])      # file order and names
    assert key != source_key("model-v1 n=3", tmp_path, ["a.txt", "b.txt"], ["numpy", "no-such-lib-x"])
    (tmp_path / "b.txt").write_bytes(b"three")
    assert key != source_key("model-v1 n=3", tmp_path, ["a.txt", "b.txt"], ["numpy"])      # a file's bytes


def test_grasp_model_keys_use_it():
    from perception_plugins.realhands.grasp import appearance_key, training_key
    assert training_key(0, 400) != training_key(1, 400) != appearance_key(400, 1)
    assert training_key(0, 400) == training_key(0, 400)
