"""Issue 21 §2: endless or oversized inputs (``/dev/zero``, a FIFO, a file over the text bound)
reached by ways the CLI contract's file arguments do not cover: an ``include`` inside a lexicon,
a language corpus, the size bound set from the environment. Each is exit 2 with one line."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from reasoner.cli import main

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err.strip()


def _one_error(code, out, err, *says):
    assert code == 2 and out == "" and len(err.splitlines()) == 1, (code, out, err)
    for s in says:
        assert s in err, err


@pytest.mark.parametrize("target", ["/dev/zero", "fifo"])
def test_include_of_an_endless_file(tmp_path, capsys, target):
    if target == "fifo":
        target = tmp_path / "pipe.ccg"
        os.mkfifo(target)
    lexicon = tmp_path / "lex.ccg"
    lexicon.write_text(f'include "{target}"\n', encoding="utf-8")
    code, out, err = _run(["parse", "--lexicon", lexicon, "knife"], capsys)
    _one_error(code, out, err, str(target), "expected a regular file")


def test_language_corpus_dev_zero(capsys):
    pytest.importorskip("perception_plugins.language")
    code, out, err = _run(["language", "build", "--corpus", "/dev/zero"], capsys)
    _one_error(code, out, err, "/dev/zero: is a character device")


def test_text_bound_from_environment(tmp_path, capsys, monkeypatch):
    lexicon = tmp_path / "lex.ccg"
    lexicon.write_text(SEED.read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "100")
    code, out, err = _run(["parse", "--lexicon", lexicon, "knife", "cut", "cucumber"], capsys)
    _one_error(code, out, err, "more than the limit of 100 bytes", "MIRROR_MAX_TEXT_BYTES")
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "lots")
    code, out, err = _run(["parse", "--lexicon", lexicon, "knife"], capsys)
    _one_error(code, out, err, "MIRROR_MAX_TEXT_BYTES must be a whole number")


@pytest.mark.parametrize("argv", [["trees", "-"], ["commands", "-"], ["deduce", "-"]])
def test_stdin_over_the_bound(argv, capsys, monkeypatch):
    import io
    # the bound leaves room for deduce's default lexicon (the seed, 6 KiB), not for the stream
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "16000")
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(b"LeftHand Grasp Knife\n" * 1000), encoding="utf-8"))
    code, out, err = _run(argv, capsys)
    _one_error(code, out, err, "<stdin>: more than the limit of 15.6 KiB")
