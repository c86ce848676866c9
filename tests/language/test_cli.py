"""mirror language / mirror describe through the real CLI entry point."""
from __future__ import annotations

import json

import pytest

from reasoner.cli import main

CORPUS = "Cut the tomato with a knife in the kitchen. Stir the soup with a spoon in the bowl on the stove.\n"


@pytest.fixture
def env(tmp_path, monkeypatch, wn):
    monkeypatch.setenv("MIRROR_CACHE", str(tmp_path / "cache"))
    corpora = tmp_path / "corpora"
    corpora.mkdir()
    (corpora / "c.txt").write_text(CORPUS, encoding="utf-8")
    monkeypatch.setenv("MIRROR_LANGUAGE_CORPORA", str(corpora))
    return tmp_path


@pytest.mark.slow
def test_language_actions_json_and_text(env, capsys):
    assert main(["language", "actions", "Knife", "tomato", "--json", "--actions", "cut,stir,pour"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [a["action"] for a in out["actions"]][0] == "cut"
    assert sum(a["p"] for a in out["actions"]) == pytest.approx(1.0, abs=1e-5)
    assert main(["language", "actions", "spoon", "bowl", "--actions", "cut,stir"]) == 0
    assert capsys.readouterr().out.splitlines()[0].startswith("stir")
    assert main(["language", "build", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cached"] is True


def test_language_errors_exit_2(env, capsys, tmp_path):
    bad = tmp_path / "bin.txt"
    bad.write_bytes(b"\x00\x00")
    assert main(["language", "actions", "knife", "tomato", "--corpus", str(bad)]) == 2
    err = capsys.readouterr()
    assert err.out == "" and "binary" in err.err
    assert main(["language", "actions", "knife", "tomato", "--actions", ","]) == 2
    assert main(["describe", str(tmp_path / "missing.jsonl")]) == 2


@pytest.mark.slow
def test_describe_and_em_cli(env, capsys, tmp_path):
    cmds = tmp_path / "plan.txt"
    cmds.write_text("Cut(Knife, Tomato)\n")
    refs = tmp_path / "refs.tsv"
    refs.write_text("Cut(Knife, Tomato)\tA person is cutting a tomato with a knife.\n")
    assert main(["describe", str(cmds), "--references", str(refs), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["descriptions"][0]["sentence"].startswith("A person is cutting the tomato with the knife")
    assert out["rouge1_mean"]["recall"] > 0.7
    pairs = tmp_path / "pairs.tsv"
    pairs.write_text("knife tomato cut\nspoon bowl stir\n")
    feats = tmp_path / "f.jsonl"
    assert main(["language", "generate-features", str(pairs), str(feats), "--per-pair", "6", "--dim", "4"]) == 0
    capsys.readouterr()
    assert main(["language", "em", str(feats), "--iterations", "3", "--json"]) == 0
    em = json.loads(capsys.readouterr().out)
    assert len(em["em_unsupervised"]) == 3 and "kmeans" in em
    assert main(["language", "pairs", str(pairs), "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["total"] == 2
