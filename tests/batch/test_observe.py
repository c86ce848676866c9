"""Batch observation on the local backend: results, index, resume, retries, worker death."""
import json

import pytest

from reasoner.batch import ClipTask, clip_key, observe_clip, read_result, run_batch
from reasoner.batch.observe import result_path
from reasoner.errors import ValidationError


def _results(out):
    return {p.name: p.read_text() for p in sorted((out / "results").glob("*.json"))}


@pytest.mark.slow
def test_batch_equals_each_clip_alone(clips, tmp_path):
    out = tmp_path / "out"
    report = run_batch("replay", clips, out, workers=2, deduce=True)
    assert report.count("done") == 3 and not report.failed
    index = json.loads((out / "index.json").read_text())
    assert [c["sources"] for c in index["clips"]] == [[str(c)] for c in clips]
    for clip in clips:
        key = clip_key(clip, "replay", {}, True)
        alone = observe_clip(ClipTask(key, str(clip), "replay", (), True))
        assert read_result(result_path(out, key)) == json.loads(json.dumps(alone, sort_keys=True))
    egg = read_result(result_path(out, clip_key(clips[0], "replay", {}, True)))
    assert "divided(eggplant)" in egg["episode"]["final"]


def test_resume_skips_done_clips(clips, tmp_path):
    out = tmp_path / "out"
    run_batch("replay", clips[:2], out, workers=1)
    first = _results(out)
    # an interrupted run leaves a partial temp file at most (atomic writes); it is not a result
    (out / "results" / "junk.json.tmp").write_text("{")
    report = run_batch("replay", clips, out, workers=1)
    assert [o.status for o in report.outcomes] == ["skipped", "skipped", "done"]
    after = _results(out)
    assert {k: after[k] for k in first} == first and len(after) == 3


def test_content_hash_not_path(clips, tmp_path):
    copy = tmp_path / "elsewhere.txt"
    copy.write_bytes(clips[0].read_bytes())
    assert clip_key(copy, "replay") == clip_key(clips[0], "replay")
    assert clip_key(copy, "replay") != clip_key(copy, "replay", deduce=True)
    report = run_batch("replay", [clips[0], copy], tmp_path / "out", workers=1)
    assert len(report.outcomes) == 1 and report.outcomes[0].sources == (str(clips[0]), str(copy))


def test_failed_clip_reported_after_bounded_retries(clips, tmp_path):
    msgs = []
    report = run_batch("batch_plugins:AlwaysFails", clips[:1], tmp_path / "out", workers=1, retries=2,
                       progress=msgs.append)
    (failed,) = report.failed
    assert failed.attempts == 3 and "PerceptionError: cannot see anything in eggplant.txt" in failed.error
    assert sum("retrying" in m for m in msgs) == 2
    index = json.loads((tmp_path / "out" / "index.json").read_text())
    assert index["clips"][0]["status"] == "failed" and index["clips"][0]["result"] is None


@pytest.mark.slow
def test_killed_worker_is_recovered_locally(clips, tmp_path):
    markers = tmp_path / "markers"
    markers.mkdir()
    out = tmp_path / "out"
    report = run_batch("batch_plugins:KillOnce", clips, out, workers=2, retries=2,
                       options={"marker_dir": str(markers)})
    assert report.count("done") == 3 and not report.failed
    assert len(_results(out)) == 3
    plain = run_batch("replay", clips, tmp_path / "plain", workers=1)
    for a, b in zip(report.outcomes, plain.outcomes):
        assert read_result(result_path(out, a.key))["observations"] == \
            read_result(result_path(tmp_path / "plain", b.key))["observations"]


def test_bad_input(clips, tmp_path):
    with pytest.raises(ValidationError, match="cannot read clip"):
        run_batch("replay", [tmp_path / "missing.txt"], tmp_path / "out")
    with pytest.raises(ValidationError, match="retries"):
        run_batch("replay", clips, tmp_path / "out", retries=-1)
    with pytest.raises(ValidationError, match="unknown backend"):
        run_batch("replay", clips, tmp_path / "out", backend="spark")


def test_cli_observe_then_query(clips, tmp_path, capsys):
    from reasoner.cli import main
    out = tmp_path / "out"
    argv = ["batch", "observe", "replay", *map(str, clips), "--out", str(out), "--workers", "1", "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["done"] == 3 and summary["failed"] == []
    assert main(argv) == 0 and json.loads(capsys.readouterr().out)["skipped"] == 3
    db = str(out / "treebank.sqlite")
    assert main(["query", "treebank", "which episodes contain Cut", "--db", db, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert sorted(r[1] for r in rows) == sorted(str(c) for c in clips[:2])
    assert main(["query", "treebank", "what action usually follows Grasp of a Knife", "--db", db]) == 0
    assert "Cut" in capsys.readouterr().out
