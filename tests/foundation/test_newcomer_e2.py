"""Issue 23 "the first hour", task F items 17 and 19: what a newcomer met in the CLI."""
from __future__ import annotations

import json

from reasoner.cli import main

TRIPLET = {"type": "triplet", "subject": "LeftHand", "action": "Grasp", "patient": "Knife"}
CONSEQUENCE = {"type": "consequence", "kind": "DIVIDE", "objects": ["cucumber"], "start": 3, "end": 5, "score": 0.9}


def run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_replay_reads_a_mixed_stream_whatever_its_first_record(capsys, tmp_path):
    untyped = {k: v for k, v in TRIPLET.items() if k != "type"}
    for name, records in (("t_first", [TRIPLET, CONSEQUENCE]), ("c_first", [CONSEQUENCE, TRIPLET]),
                          ("untyped_first", [untyped, CONSEQUENCE])):
        path = tmp_path / f"{name}.jsonl"
        path.write_text("".join(json.dumps(r) + "\n" for r in records))
        code, out, err = run(capsys, "observe", "replay", str(path))
        assert code == 0, (name, err)
        kinds = [json.loads(line).get("type") for line in out.splitlines()]
        assert sorted(kinds) == ["consequence", "triplet"], (name, out)
    # asked for triplets, a consequence is still refused at its line
    code, out, err = run(capsys, "observe", "replay", str(tmp_path / "t_first.jsonl"), "-o", "format=jsonl")
    assert code == 2 and out == "" and "t_first.jsonl:2" in err
