"""Issue 21 §3, §4, §6: batch output merged across runs; `batch store` and `query treebank` on
damaged, locked, read-only or missing inputs give one clear error (exit 2) and change nothing;
formula queries past SQLite's 64-table join limit; learning checks its output path first."""
import json
import sqlite3

import pytest

from reasoner.batch import TreeBankDB, run_batch
from reasoner.batch.observe import read_index
from reasoner.cli import main
from reasoner.errors import MirrorError, ValidationError


def _cli(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _clear_error(code, out, err):
    assert code == 2 and out == "" and "Traceback" not in err, (code, out, err)
    assert len(err.strip().splitlines()) == 1, err


def test_second_run_merges_index_and_store_stores_all(clips, tmp_path, capsys):
    out = tmp_path / "out"
    run_batch("replay", clips[:1], out, workers=1, treebank=None)
    run_batch("replay", clips[1:2], out, workers=1, treebank=None)
    index = read_index(out)
    assert [c["sources"] for c in index["clips"]] == [[str(clips[0])], [str(clips[1])]]
    code, text, _ = _cli(["batch", "store", out, "--db", tmp_path / "tb.sqlite"], capsys)
    assert code == 0 and text.startswith("2 episodes added")
    run_batch("replay", clips[:2], out, workers=1, treebank=None)      # a rerun: skipped, not duplicated
    assert [c["status"] for c in read_index(out)["clips"]] == ["skipped", "skipped"]


def test_rerun_with_other_settings_is_refused(clips, tmp_path):
    out = tmp_path / "out"
    run_batch("replay", clips[:1], out, workers=1, treebank=None)
    before = (out / "index.json").read_text()
    with pytest.raises(ValidationError, match="earlier batch of plugin 'replay'.*use another --out"):
        run_batch("replay", clips[1:2], out, workers=1, deduce=True, treebank=None)
    assert (out / "index.json").read_text() == before


def test_damaged_index_is_refused_before_work(clips, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "index.json").write_text("[]")
    with pytest.raises(ValidationError, match="a batch index is a JSON object, got list"):
        run_batch("replay", clips[:1], out, workers=1, treebank=None)
    assert not (out / "results").exists() and (out / "index.json").read_text() == "[]"


@pytest.mark.parametrize("index, message", [
    ([{"key": "k", "sources": ["a"]}], "a batch index is a JSON object, got list"),
    ({"clips": "abc"}, '"clips" must be a list, got str'),
    ({"clips": [{"key": "k", "status": "done", "result": "results/k.json"}]}, '"sources" must be a non-empty list'),
    ({"clips": [5]}, "clip 1 is a int, expected an object"),
    ({"clips": [{"key": "k", "sources": ["a"], "status": "done", "result": "../../x"}]}, "inside the directory"),
    ({"clips": [{"key": "k", "sources": ["a"], "status": "weird", "result": None}]}, '"status" must be one of'),
    ("{not json", "not valid JSON"),
])
def test_store_damaged_index(index, message, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "index.json").write_text(index if isinstance(index, str) else json.dumps(index))
    db = tmp_path / "tb.sqlite"
    code, text, err = _cli(["batch", "store", out, "--db", db], capsys)
    _clear_error(code, text, err)
    assert message in err and "index.json" in err
    assert not db.exists()     # checked before the bank is created


def test_store_missing_folder_creates_no_bank(tmp_path, capsys):
    code, text, err = _cli(["batch", "store", tmp_path / "nowhere", "--db", tmp_path / "tb.sqlite"], capsys)
    _clear_error(code, text, err)
    assert "no such folder" in err and not (tmp_path / "tb.sqlite").exists()


def _batch_dir(clips, tmp_path):
    """A batch output directory as ``run_batch`` writes it, of two results (built directly: fast)."""
    from reasoner.batch.observe import ClipTask, clip_key, observe_clip, result_path
    out = tmp_path / "out"
    (out / "results").mkdir(parents=True)
    entries = []
    for clip in clips[:2]:
        key = clip_key(clip, "replay")
        result_path(out, key).write_text(json.dumps(observe_clip(ClipTask(key, str(clip), "replay"))))
        entries.append({"key": key, "sources": [str(clip)], "status": "done", "attempts": 1, "error": None,
                        "result": f"results/{key}.json"})
    (out / "index.json").write_text(json.dumps({"mirror_batch_index": 1, "plugin": "replay", "options": {},
                                                "deduce": False, "clips": entries}))
    return out


def test_store_into_locked_bank(clips, tmp_path, monkeypatch, capsys):
    out = _batch_dir(clips, tmp_path)
    db = tmp_path / "tb.sqlite"
    TreeBankDB(db).close()
    other = sqlite3.connect(db)
    other.execute("BEGIN EXCLUSIVE")          # another writer holds the lock
    try:
        monkeypatch.setattr("reasoner.batch.treebank_db.BUSY_TIMEOUT", 0.2)
        code, text, err = _cli(["batch", "store", out, "--db", db], capsys)
        _clear_error(code, text, err)
        assert "database is locked" in err and "another writer" in err
    finally:
        other.rollback()
        other.close()
    with TreeBankDB(db) as bank:
        assert bank.count() == 0               # nothing half-stored
    assert _cli(["batch", "store", out, "--db", db], capsys)[0] == 0   # free again: stores


def test_store_into_read_only_bank(clips, tmp_path):
    out = _batch_dir(clips, tmp_path)
    db = tmp_path / "tb.sqlite"
    TreeBankDB(db).close()
    with TreeBankDB(db, create=False) as bank:   # opened read-only (as a file mode 0444 is for a user)
        with pytest.raises(MirrorError, match="cannot write tree bank .*readonly.*read-only"):
            bank.add_directory(out)
    with TreeBankDB(db) as bank:
        assert bank.count() == 0


def test_malformed_result_file_is_a_clear_error(clips, tmp_path):
    out = _batch_dir(clips, tmp_path)
    result = out / read_index(out)["clips"][0]["result"]
    data = json.loads(result.read_text())
    data["observations"] = [5]
    result.write_text(json.dumps(data))
    with TreeBankDB(tmp_path / "tb.sqlite") as bank:
        with pytest.raises(ValidationError, match="malformed batch result, nothing stored"):
            bank.add_directory(out)
        assert bank.count() == 0


def test_query_missing_bank_creates_nothing(tmp_path, capsys):
    db = tmp_path / "missing.sqlite"
    code, text, err = _cli(["query", "treebank", "exists x. divided(x)", "--db", db], capsys)
    _clear_error(code, text, err)
    assert "no such file" in err and not db.exists()
    (tmp_path / "empty.sqlite").write_bytes(b"")
    code, text, err = _cli(["query", "treebank", "exists x. divided(x)", "--db", tmp_path / "empty.sqlite"], capsys)
    _clear_error(code, text, err)
    assert "no such table" in err


def _bank(tmp_path):
    finals = {"e1": ["divided(cucumber)", "cut(knife,cucumber)", "on(cucumber,plate)"],
              "e2": ["divided(bread)", "cut(knife,bread)"], "e3": ["on(cup,table)"]}
    db = TreeBankDB(tmp_path / "tb.sqlite")
    db.add_many([({"mirror_batch": 1, "key": k, "plugin": "replay", "observations": [],
                   "episode": {"trees": [], "semantics": [], "hidden": [], "final": f}}, f"{k}.txt")
                 for k, f in finals.items()])
    return db


@pytest.mark.parametrize("n", [1, 16, 17, 35, 400])
def test_many_conjuncts(tmp_path, n):
    with _bank(tmp_path) as db:
        same = " & ".join(["cut(knife, y) & divided(y)"] * n)
        assert [r[0] for r in db.query(same).rows] == ["e1", "e2"]
        chain = " & ".join([f"cut(knife, y{i}) & divided(y{i})" for i in range(n)] + ["on(y0, plate)"])
        rows = db.query(chain, limit=None).rows
        assert [r[0] for r in rows] == ["e1"] and set(rows[0][2:]) == {"cucumber"}
        many = " & ".join(f"divided(x{i})" for i in range(n))
        assert [r[0] for r in db.query(many).rows] == ["e1", "e2"]


def test_conjunct_bound(tmp_path):
    from reasoner.batch.treebank_db import MAX_CONJUNCTS
    from reasoner.errors import ResourceLimitError
    with _bank(tmp_path) as db:
        with pytest.raises(ResourceLimitError, match=f"more than the limit of {MAX_CONJUNCTS}"):
            db.query(" & ".join(["divided(x)"] * (MAX_CONJUNCTS + 1)))


def test_cli_query_seventy_conjuncts(tmp_path, capsys):
    _bank(tmp_path).close()
    q = " & ".join(f"divided(x{i})" for i in range(70))
    code, text, err = _cli(["query", "treebank", q, "--db", tmp_path / "tb.sqlite", "--json"], capsys)
    assert code == 0 and "Traceback" not in err
    assert [r[0] for r in json.loads(text)["rows"]] == ["e1", "e2"]


def _unwritable_folder(folder) -> bool:
    import tempfile
    try:
        fd, name = tempfile.mkstemp(dir=folder)
    except OSError:
        return True
    import os
    os.close(fd)
    os.unlink(name)
    return False


@pytest.mark.parametrize("command", ["learn", "batch learn"])
def test_learn_checks_output_before_training(command, tmp_path, monkeypatch, capsys):
    from reasoner.mind import ROOT

    def no_training(*a, **k):
        raise AssertionError("trained before checking the output path")

    monkeypatch.setattr("reasoner.ccg.learner.train", no_training)
    train = ROOT / "corpora" / "maniac" / "train.jsonl"
    seed = ROOT / "corpora" / "maniac" / "seed-syntax.ccg"
    cases = [(tmp_path / "missing" / "out.ccg", "no such folder"), (tmp_path, "is a directory"),
             ("/dev/null", "character device")]
    if _unwritable_folder("/sys"):      # a read-only folder even for root
        cases.append(("/sys/mirror-out.ccg", "cannot write /sys/mirror-out.ccg"))
    for target, message in cases:
        argv = [*command.split(), train, "--seed-lexicon", seed, "-o", target]
        code, text, err = _cli(argv, capsys)
        _clear_error(code, text, err)
        assert message in err
    assert not (tmp_path / "missing").exists()


@pytest.mark.parametrize("clip", ["/dev/zero", "fifo"])
def test_endless_clip_is_refused(clip, tmp_path):
    import os
    if clip == "fifo":
        clip = tmp_path / "pipe.txt"
        os.mkfifo(clip)
    with pytest.raises(ValidationError, match="cannot read clip: .*expected a regular file"):
        run_batch("replay", [clip], tmp_path / "out", workers=1, treebank=None)
    assert not (tmp_path / "out").exists()
