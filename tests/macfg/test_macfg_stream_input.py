"""``mirror trees`` and ``mirror commands`` read their input a block of lines at a time
(``fileio.text_blocks``/``stdin_blocks``, issue 26): the output does not depend on where the
blocks are cut, and an error is the one reading the whole input first gave (a bad record before
a NUL byte of a later block is still a binary file; stdin past the bound is past the bound)."""
from __future__ import annotations

import io
import itertools
import random

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from reasoner.cli import main
from reasoner.macfg import action_name, random_visual_sentence
from reasoner.macfg.generate import iter_episode


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _sentences(path, n, seed=0):
    rng = random.Random(seed)
    with open(path, "w", encoding="utf-8") as f:
        f.writelines(random_visual_sentence(rng).model_dump_json(exclude={"type"}) + "\n" for _ in range(n))


def _triplets(path, n, seed=0):
    with open(path, "w", encoding="utf-8") as f:
        f.writelines(f"{t.subject} {t.action} {t.patient}\n" for t in iter_episode(n, seed=seed))


@pytest.mark.parametrize("argv", [["commands", "--json"], ["commands", "--k", "2"], ["trees"],
                                  ["trees", "--format", "json"], ["trees", "--commands", "--default-grasp", "PoS"]])
def test_output_does_not_depend_on_the_blocks(tmp_path, capsys, monkeypatch, argv):
    path = tmp_path / "in.txt"
    (_sentences if argv[0] == "commands" else _triplets)(path, 40)
    code, whole, err = run(capsys, *argv[:1], str(path), *argv[1:])
    assert code == 0 and err == "" and whole
    monkeypatch.setattr("reasoner.fileio._BLOCK", 97)   # blocks cut every few lines (some inside a line)
    assert run(capsys, *argv[:1], str(path), *argv[1:]) == (0, whole, "")
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(path.read_bytes()), encoding="utf-8"))
    assert run(capsys, *argv[:1], "-", *argv[1:]) == (0, whole, "")


@pytest.mark.parametrize("command", ["commands", "trees"])
def test_a_bad_record_before_a_nul_of_a_later_block_is_a_binary_file(tmp_path, capsys, monkeypatch, command):
    path = tmp_path / "in.txt"
    (_sentences if command == "commands" else _triplets)(path, 30)
    lines = path.read_bytes().splitlines(keepends=True)
    lines[1] = b"LeftHand Frobnicate\n"          # a bad record on line 2
    path.write_bytes(b"".join(lines) + b"x\x00\n")
    monkeypatch.setattr("reasoner.fileio._BLOCK", 64)
    code, out, err = run(capsys, command, str(path))
    assert (code, out, err) == (2, "", f"mirror: error: {path}: binary file (NUL bytes), expected UTF-8 text\n")
    path.write_bytes(b"".join(lines) + "caf\xe9\n".encode("latin-1"))
    code, out, err = run(capsys, command, str(path))
    assert code == 2 and out == "" and err == f"mirror: error: {path}:31:4: not valid UTF-8 text (byte {len(b''.join(lines)) + 3})\n"
    path.write_bytes(b"".join(lines))              # no error of the file: the record's own
    code, out, err = run(capsys, command, str(path))
    assert code == 2 and out == "" and err == f"mirror: error: {path}:2:1: " + (
        "not valid JSON: Expecting value\n  LeftHand Frobnicate\n  ^\n" if command == "commands" else
        "expected 'Subject Action Patient' (optionally followed by 'start end'), got 2 fields\n")


@pytest.mark.parametrize("command", ["commands", "trees"])
def test_stdin_past_the_bound_after_valid_records(tmp_path, capsys, monkeypatch, command):
    path = tmp_path / "in.txt"
    (_sentences if command == "commands" else _triplets)(path, 30)
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", str(path.stat().st_size - 10))
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(path.read_bytes()), encoding="utf-8"))
    code, out, err = run(capsys, command, "-")
    assert code == 2 and out == "" and err.startswith("mirror: error: <stdin>: more than the limit of") \
        and len(err.splitlines()) == 1
    code, out, err = run(capsys, command, str(path))
    assert code == 2 and out == "" and err.startswith(f"mirror: error: {path}: ") and "more than the limit of" in err


def test_treebank_of_a_streamed_file(tmp_path, capsys, monkeypatch):
    path, bank = tmp_path / "s.txt", tmp_path / "s.treebank"
    _triplets(path, 25)
    monkeypatch.setattr("reasoner.fileio._BLOCK", 50)
    code, out, _ = run(capsys, "treebank", str(path), "-o", str(bank))
    assert code == 0 and "1 episodes, 25 observations" in out
    assert run(capsys, "treebank", "--check", str(bank))[0] == 0


_NUMBERED = __import__("re").compile(r"^(.*?[^0-9])([0-9]+)$")


@settings(max_examples=500, deadline=None)
@given(st.text(alphabet=st.sampled_from("Ga9_0\n12-x٣"), max_size=8))
@example('Grasp12')
@example('12')
@example('Grasp')
@example('Grasp2\n')
@example('a\nb2')
@example('')
def test_action_name_reads_the_numbered_pattern(word):
    """``action_name`` (no cache since a long stream's words are nearly all new) as the pattern reads it."""
    m = _NUMBERED.match(word)
    assert action_name(word) == (m.group(1) if m else word)


def test_a_long_stream_keeps_no_word_of_it():
    """Once its tree is gone an action word (``Grasp31415``) is held nowhere: the on-line parser's
    memory does not grow with the stream (the cache of action_name held 65,536 of them, ~12 MiB)."""
    import gc
    import tracemalloc

    from reasoner.macfg import OnlineParser
    parser = OnlineParser(max_history=1)
    stream = iter_episode(12_000, seed=1)
    tracemalloc.start()
    try:
        for t in itertools.islice(stream, 2000):
            parser.feed(t)
        gc.collect()
        early = tracemalloc.get_traced_memory()[0]
        for t in stream:
            parser.feed(t)
        gc.collect()
        late = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert late - early < 200_000, late - early   # 10,000 more observations; a word kept each was ~2 MB
