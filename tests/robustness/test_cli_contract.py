"""The CLI contract over every ``mirror`` subcommand: bad arguments, missing, unreadable, empty
and binary files, FIFOs and devices (``/dev/zero``) give exit status 2, one ``error:`` line on
stderr, and nothing on stdout.

Commands run in-process through ``reasoner.cli.main`` (the same code path as the console
script, minus interpreter start-up)."""
from __future__ import annotations

import argparse
import os
import re
from pathlib import Path

import pytest

from reasoner.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
SEED = str(ROOT / "corpora" / "maniac" / "seed.ccg")
BREAD = str(ROOT / "corpora" / "sequences" / "bread.txt")
TRAIN = str(ROOT / "corpora" / "maniac" / "train.jsonl")

#: Per subcommand, invocations with one file argument ``{F}`` under test.
FILE_CASES = {
    "observe": [["observe", "replay", "{F}"]],
    "execute": [["execute", "log", "{F}"], ["execute", "baxter", "--scene", "{F}", "--commands", "Cut(Knife, Tofu)"]],
    "evaluate": [["evaluate", "{F}", TRAIN]],
    "parse": [["parse", "--lexicon", "{F}", "knife", "cut", "cucumber"]],
    "learn": [["learn", "--seed-lexicon", SEED, "-o", "{OUT}", "{F}"],
              ["learn", "--seed-lexicon", "{F}", "-o", "{OUT}", TRAIN]],
    "trees": [["trees", "{F}"], ["trees", "--grammar", "{F}", BREAD], ["trees", "--actions", "{F}", BREAD]],
    "treebank": [["treebank", "{F}", "-o", "{OUT}"], ["treebank", "--check", "{F}"]],
    "grammar": [["grammar", "{F}"]],
    "commands": [["commands", "{F}"], ["commands", "--grammar", "{F}", "-"]],
    "deduce": [["deduce", "{F}"], ["deduce", "--lexicon", "{F}", BREAD], ["deduce", "--axioms", "{F}", BREAD]],
    "plan": [["plan", "--lexicon", "{F}", "--goal", "divided(cucumber)"],
             ["plan", "--lexicon", SEED, "--axioms", "{F}", "--goal", "divided(cucumber)"]],
    "asp": [["asp", "--lexicon", "{F}"], ["asp", "--axioms", "{F}"]],
    "repl": [["repl", "--script", "{F}"], ["repl", "--lexicon", "{F}", "--script", "{EMPTY}"]],
    "describe": [["describe", "{F}"]],
    "hands": [["hands", "{F}"], ["hands", "--json", "{F}"]],
    "query": [["query", "treebank", "--db", "{F}", "which episodes contain Cut"]],
    "batch": [["batch", "store", "--db", "{OUT}", "{F}"]],
    "instruct": [["instruct", "--lexicon", "{F}", "cut the tomato"]],
}

#: Bad arguments (no file involved) per subcommand.
BAD_ARGS = {
    "plugins": [["plugins", "--frobnicate"]],
    "observe": [["observe", "no_such_plugin", BREAD], ["observe", "replay", BREAD, "--option", "novalue"]],
    "execute": [["execute", "no_such_executor", "--commands", "Cut(Knife, Tofu)"],
                ["execute", "log", "--commands", "Cut(Knife"]],
    "evaluate": [["evaluate"]],
    "schema": [["schema", "no_such_model"]],
    "demo": [["demo", "--seed", "many"], ["demo", "--frobnicate"]],
    "normalize": [["normalize", "(\\x."], ["normalize", "f(x)", "--max-steps", "many"],
                  ["normalize", "f(x)", "--max-steps", "-1"],
                  ["normalize", "".join(["(\\x.g(x,x))("] * 30) + "a" + ")" * 30]],
    "type": [["type", "f(f)"], ["type", "x", "--signature", "cut<e"], ["type", "x", "--signature", "x:e,x:t"]],
    "parse": [["parse"], ["parse", "--lexicon", SEED, "-k", "-3", "knife"], ["parse", "--lexicon", SEED, "--rules", "%%", "knife"],
              ["parse", "--lexicon", SEED, " then ".join(["knife cut cucumber"] * 12)]],
    "learn": [["learn", TRAIN], ["learn", "--seed-lexicon", SEED, "-o", "{OUT}", "--epochs", "-1", TRAIN],
              # an unwritable output is refused before training (issue 21 §6)
              ["learn", "--seed-lexicon", SEED, "-o", "{OUT}/no_such_folder/out.ccg", TRAIN],
              ["learn", "--seed-lexicon", SEED, "-o", "/dev/null", TRAIN]],
    "trees": [["trees"], ["trees", BREAD, "--format", "xml"], ["trees", BREAD, "--commands", "--default-grasp", "Hold"]],
    "treebank": [["treebank", "--frobnicate"]],
    "grammar": [["grammar", "no_such_grammar_name"]],
    "commands": [["commands"], ["commands", BREAD, "--k", "zero"]],
    "deduce": [["deduce"], ["deduce", BREAD, "--at", "-5"]],
    "plan": [["plan", "--lexicon", SEED], ["plan", "--lexicon", SEED, "--goal", "divided(("],
             ["plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--horizon", "-1"]],
    "asp": [["asp", "--frobnicate"]],
    "repl": [["repl", "--frobnicate"]],
    "describe": [["describe"]],
    "hands": [["hands"], ["hands", BREAD, "--frobnicate"]],
    "language": [["language", "no_such_subcommand"]],
    "batch": [["batch", "no_such_action"],
              ["batch", "learn", TRAIN, "--seed-lexicon", SEED, "-o", "{OUT}/no_such_folder/out.ccg"]],
    "query": [["query", "no_such_store"]],
    "synth": [["synth", "no_such_kind", "{OUT}"], ["synth", "all", "{OUT}", "--size", "0x0"],
              ["synth", "divide", "{OUT}", "--frames", "0"], ["synth", "divide", "{OUT}", "--fps", "nan"],
              ["synth", "all", "{OUT}", "--noise", "-1"]],
    "instruct": [["instruct"], ["instruct", ""], ["instruct", "cut the tomato the plate", "--execute", "log"],
                 ["instruct", "put it on the plate", "--execute", "log"], ["instruct", "cut the zorg"],
                 ["instruct", "cut the tomato", "--objects", "knif", "--execute", "log"],
                 ["instruct", "cut the tomato", "--execute", "no_such_executor"],
                 ["instruct", "cut the tomato", "--time-limit", "soon"]],
}


#: Empty files that are a valid empty input (an empty stream, no extra axioms, an empty script or
#: lexicon): these commands succeed (0) or report a failed result (1) instead of exit 2.
EMPTY_ACCEPTED = {
    "observe replay": "an empty observation stream: no observations",
    "trees {F}": "an empty triplet stream: no forests",
    "commands {F}": "no visual sentences: no commands",
    "treebank {F}": "an episode with no observations",
    "treebank --check": "a bank with no episodes",
    "asp --lexicon": "an empty lexicon: a program without actions",
    "asp --axioms": "no extra axioms",
    "deduce --axioms": "no extra axioms",
    "plan --lexicon " + SEED + " --axioms": "no extra axioms",
    "repl --script": "an empty script",
    "repl --lexicon": "an empty lexicon",
    "evaluate {F}": "an empty lexicon covers nothing: a failed result (exit 1)",
    "learn --seed-lexicon {F}": "learning from an empty seed (see the robustness report: questionable)",
    "deduce {F}": "an empty episode: no actions, the initial state (as trees and commands read an empty stream)",
}


#: Known deviations from the contract, reported to the part's owner (xfail while they stand).
KNOWN_DEVIATIONS: dict = {}


def _known(key: str, kind: str) -> str | None:
    for (prefix, k), why in KNOWN_DEVIATIONS.items():
        if key.startswith(prefix) and k in (None, kind):
            return why
    return None


def subcommands() -> list[str]:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sorted(sub.choices)


def _run(argv, capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", open(os.devnull))
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _assert_contract(argv, code, out, err):
    lines = [ln for ln in err.splitlines() if re.match(r"(mirror|usage)[^:]*: error", ln) or "error:" in ln]
    assert code == 2, f"{argv}: exit {code}, stderr {err!r}, stdout {out[:300]!r}"
    assert out == "", f"{argv}: stdout {out[:300]!r}"
    assert len(lines) == 1, f"{argv}: stderr {err!r}"
    assert "Traceback" not in err


def _bad_file(kind: str, tmp: Path) -> Path:
    p = tmp / f"bad_{kind}.txt"
    if kind == "missing":
        return tmp / "no_such_file.txt"
    if kind == "directory":
        p.mkdir()
    elif kind == "empty":
        p.write_bytes(b"")
    elif kind == "binary":
        p.write_bytes(bytes(range(256)) * 4)
    elif kind == "latin1":
        p.write_bytes("caf\xe9 knife\n".encode("latin-1"))
    elif kind == "garbage":
        p.write_text("}{ ((( ;; := @@ \\x. -> ]]\n" * 3, encoding="utf-8")
    elif kind == "fifo":           # a named pipe nobody writes to: must not hang the reader
        os.mkfifo(p)
    elif kind == "device":         # endless input (issue 21 §2)
        return Path("/dev/zero")
    elif kind == "unreadable":
        p.write_text("LeftHand Grasp Knife\n", encoding="utf-8")
        p.chmod(0)
    return p


KINDS = ["missing", "directory", "empty", "binary", "latin1", "garbage", "fifo", "device", "unreadable"]


def test_every_subcommand_is_covered():
    assert set(subcommands()) <= set(FILE_CASES) | set(BAD_ARGS)


@pytest.mark.slow
@pytest.mark.parametrize("argv", [a for cases in BAD_ARGS.values() for a in cases], ids=lambda a: " ".join(a)[:60])
def test_bad_arguments(argv, tmp_path, capsys, monkeypatch):
    argv = [a.replace("{OUT}", str(tmp_path / "out")) for a in argv]
    _assert_contract(argv, *_run(argv, capsys, monkeypatch))


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("argv", [a for cases in FILE_CASES.values() for a in cases], ids=lambda a: " ".join(a)[:60])
def test_bad_files(argv, kind, tmp_path, capsys, monkeypatch):
    if kind == "unreadable" and os.geteuid() == 0:
        pytest.skip("root reads mode-000 files")
    bad = _bad_file(kind, tmp_path)
    (tmp_path / "empty_script").write_text("")
    template = argv
    argv = [a.replace("{F}", str(bad)).replace("{OUT}", str(tmp_path / "out.ccg"))
            .replace("{EMPTY}", str(tmp_path / "empty_script")) for a in argv]
    key = " ".join(template)
    code, out, err = _run(argv, capsys, monkeypatch)
    if kind == "empty" and any(key.startswith(k) for k in EMPTY_ACCEPTED):
        assert code in (0, 1) and "Traceback" not in err, (argv, code, err)
        return
    try:
        _assert_contract(argv, code, out, err)
        assert not (tmp_path / "out.ccg").exists(), "a failed command wrote its output file"
    except AssertionError:
        why = _known(key, kind)
        if why:
            pytest.xfail(why)
        raise


# --------------------------------------------------------------------------- issue 21: bad records

CORPUS = ROOT / "tests" / "corpus"

#: (argv with {F}, a regression input of the fuzz corpus, what the one error line must say).
BAD_RECORDS = [
    (["deduce", "{F}"], "episode/parses-item-string.jsonl", ":1: 'parses[0]' is a JSON string, not an object"),
    (["deduce", "{F}"], "episode/parses-object.jsonl", ":1: 'parses' is a JSON object, not a list"),
    (["deduce", "{F}"], "episode/parses-string.jsonl", ":1: 'parses' is a JSON string, not a list"),
    (["deduce", "{F}"], "episode/parses-item-null.jsonl", ":1: 'parses[0]' is a JSON null"),
    (["deduce", "{F}"], "episode/parses-empty.jsonl", ":1: 'parses' is empty"),
    (["deduce", "{F}"], "episode/parses-semantics-number-line2.jsonl", ":2: 'parses[0]' has 'semantics' as a JSON number"),
    (["deduce", "{F}"], "episode/semantics-array.jsonl", ":1: 'semantics' is a JSON array, not a string"),
    (["deduce", "{F}"], "episode/record-array-line2.jsonl", ":2: record is a JSON array"),
    (["plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--init", "{F}"], "episode/parses-item-null.jsonl",
     ":1: 'parses[0]' is a JSON null"),
    (["commands", "{F}"], "visual_sentences/belief-mass-string.jsonl",
     ":1: invalid VisualSentence: field 'left_grasp': belief mass of 'PoS' is a JSON string (\"1\"), not a number"),
    (["commands", "{F}"], "visual_sentences/belief-mass-boolean.jsonl",
     "field 'left_grasp': belief mass of 'PoS' is a JSON boolean (true), not a number"),
    (["commands", "{F}"], "visual_sentences/belief-mass-infinite.jsonl",
     "field 'left_grasp': belief mass of 'PoS' is inf, not a finite number"),
    (["commands", "{F}"], "visual_sentences/action-ends-in-digit.jsonl", "sentence 1: action 'Cut2' ends in a digit"),
    # a JSON integer past Python's 4300-digit limit was a ValueError traceback
    (["commands", "{F}"], "visual_sentences/number-too-many-digits.jsonl", ":1: not valid JSON: a number has more than"),
    (["trees", "{F}"], "triplets/number-too-many-digits.jsonl", ":1: not valid JSON: a number has more than"),
    (["deduce", "{F}"], "episode/number-too-many-digits.jsonl", ":1: not valid JSON: a number has more than"),
]


@pytest.mark.parametrize("argv, name, says", BAD_RECORDS, ids=lambda v: v if isinstance(v, str) and "/" in v else "")
def test_bad_records(argv, name, says, capsys, monkeypatch):
    """Each input of issue 21 §4-5: exit 2, one error line naming the record, nothing on stdout."""
    path = CORPUS / name
    assert path.is_file(), f"the regression input {name} is missing"
    argv = [a.replace("{F}", str(path)) for a in argv]
    code, out, err = _run(argv, capsys, monkeypatch)
    _assert_contract(argv, code, out, err)
    assert f"{path}{says}" in err or says in err, err


def test_truncated_video(tmp_path, capsys, monkeypatch):
    """A cut video file: exit 2 and one line saying how many frames were read (it exited 0 with
    no observations and raw FFmpeg lines)."""
    np = pytest.importorskip("numpy")
    video = pytest.importorskip("perception_plugins.video")
    whole = video.write_video(tmp_path / "whole.avi", [np.random.default_rng(i).integers(0, 255, (48, 64, 3), np.uint8)
                                                       for i in range(16)], fps=8)
    cut = tmp_path / "cut.avi"
    cut.write_bytes(whole.read_bytes()[:whole.stat().st_size // 2])
    argv = ["observe", "consequences", str(cut)]
    code, out, err = _run(argv, capsys, monkeypatch)
    _assert_contract(argv, code, out, err)
    assert re.search(r"the video file ended early: \d+ of the 16 frames its header announces were read", err), err
