import json
import os

import pytest

from reasoner.ccg import Lexicon
from reasoner.cli import main

from .conftest import CORPUS, wordnet_or_skip


@pytest.fixture
def small_file(tmp_path, small):
    from reasoner.ccg.training import write_examples
    path = tmp_path / "train.jsonl"
    write_examples(path, small)
    return path


def test_learn_then_evaluate(small_file, tmp_path, capsys):
    wordnet_or_skip()
    out = tmp_path / "learned.ccg"
    assert main(["learn", str(small_file), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"),
                 "-o", str(out), "--epochs", "2", "--seed", "1"]) == 0
    cap = capsys.readouterr()
    assert "epoch 1/2" in cap.err and "epoch 2/2" in cap.err and "log-likelihood" in cap.err
    assert "best chopping := (AP\\NP)/NP : \\y x.(chopping(x,y) -> divided(y))" in cap.out
    lex = Lexicon.load(out)
    assert any(e.word == "pushing" for e in lex.entries)
    test = tmp_path / "test.jsonl"
    test.write_text(json.dumps({"id": "c", "triplets": [
        {"tokens": ["object_1", "slicing", "object_2"], "semantics": "slicing(object_1,object_2) -> divided(object_2)"},
        {"tokens": ["object_2", "pushing", "object_3"], "semantics": "pushing(object_2,object_3) -> moved(object_2)"}]}) + "\n")
    assert main(["evaluate", str(out), str(test), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["summary"]["coverage"] == 1.0 and res["summary"]["exact"] == 1
    assert res["outcomes"][0]["generalised"] and "from cutting via WordNet" in res["outcomes"][0]["generalised"][0]
    assert res["outcomes"][1]["exact"] is False


def test_save_is_atomic(small_file, tmp_path, monkeypatch, capsys):
    out = tmp_path / "learned.ccg"
    out.write_text("previous\n")

    def crash(src, dst):
        raise OSError("simulated crash")

    monkeypatch.setattr(os, "replace", crash)
    assert main(["learn", str(small_file), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"),
                 "-o", str(out), "--epochs", "1"]) == 2
    assert "previous file is intact" in capsys.readouterr().err
    assert out.read_text() == "previous\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["learned.ccg", "train.jsonl"]


def test_bad_training_file(tmp_path, capsys):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"tokens": ["a"], "semantics": "p("}\n')
    assert main(["learn", str(bad), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"),
                 "-o", str(tmp_path / "o.ccg")]) == 2
    assert f"{bad}:1: semantics" in capsys.readouterr().err
    assert not (tmp_path / "o.ccg").exists()
