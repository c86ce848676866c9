"""Distributed learning on the local backend: the CLI writes the same lexicon as the one-process
epoch map for the same seed."""
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_cli_learn_equals_serial(tmp_path, capsys):
    from reasoner.batch.learn import learn_batch
    from reasoner.ccg.training import read_examples, write_examples
    from reasoner.cli import main
    examples = read_examples(ROOT / "corpora" / "maniac" / "train.jsonl")[:12]
    data = tmp_path / "train.jsonl"
    write_examples(data, examples)
    out = tmp_path / "lex.ccg"
    assert main(["batch", "learn", str(data), "-o", str(out), "--epochs", "2", "--seed", "3",
                 "--workers", "2", "--json", "--quiet"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert [e["epoch"] for e in info["epochs"]] == [1, 2]
    serial, secs = learn_batch(examples, None, None, backend="serial", epochs=2, seed=3, workers=2)
    assert out.read_text() == serial.lexicon.to_text() and len(secs) == 2
