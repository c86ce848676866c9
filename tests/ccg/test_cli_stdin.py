"""``mirror parse`` reading standard input line by line: a line that is not UTF-8 is an error of
its own, named ``<stdin>:LINE:COLUMN`` with its byte offset exactly as ``fileio.read_text``
names the first bad byte of the same bytes (byte-order mark, indentation, multi-byte
characters, CRLF), the later lines are still parsed; a line over the line bound stops the
reading with ``fileio``'s message; and a line is answered before standard input ends."""
from __future__ import annotations

import io
import json
import os
import select
import subprocess
import sys
from pathlib import Path

import pytest

from reasoner.cli import main
from reasoner.errors import MirrorError
from reasoner.fileio import read_text

SEED = str(Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg")


def _run(monkeypatch, capsys, data: bytes, *extra):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))
    code = main(["parse", "-l", SEED, "--no-derivation", *extra])
    return (code, *capsys.readouterr())


BAD = [
    b"knife cut cucumber\n\xff\xfe cut\nspoon stir bowl\n",
    b"\xef\xbb\xbfknife cut cucumber\n    knife cut \xc3\xa9\xe2\x82\xacx\xffcucumber\nspoon stir bowl\n",
    b"knife cut cucumber\r\n\tspoon stir bowl\r\n  knife cut cu\xc3cumber\r\nspoon stir bowl\r\n",
    b"\xc3\xa9 knife cut\n\n\nknife cut cucumber\xe2\x82\n",
]


@pytest.mark.parametrize("data", BAD)
def test_a_bad_line_is_named_as_read_text_names_it(data, monkeypatch, capsys, tmp_path):
    path = tmp_path / "in.txt"
    path.write_bytes(data)
    with pytest.raises(MirrorError) as info:
        read_text(path)
    expected = str(info.value).replace(str(path), "<stdin>", 1)
    code, out, err = _run(monkeypatch, capsys, data)
    assert code == 1
    first = next(line for line in err.splitlines() if "UTF-8" in line)
    assert first == f"mirror: error: {expected}"
    # the other lines are parsed as they are without the bad one
    lines = data.splitlines(keepends=True)
    del lines[info.value.line - 1]
    assert (out, err.replace(first + "\n", "")) == _run(monkeypatch, capsys, b"".join(lines))[1:]


def test_every_bad_line_is_reported_with_its_own_column(monkeypatch, capsys):
    code, out, err = _run(monkeypatch, capsys, b"ab\xffc\n  knife cut cucumber\n\xe2\x82\xac\xff\n")
    assert code == 1 and out.startswith("1. cut(knife,cucumber)")
    assert err.splitlines() == ["mirror: error: <stdin>:1:3: not valid UTF-8 text (byte 2)",
                                "mirror: error: <stdin>:3:2: not valid UTF-8 text (byte 29)"]


def test_json_records_of_bad_lines_carry_the_message(monkeypatch, capsys):
    code, out, err = _run(monkeypatch, capsys, b"knife cut cucumber\nx\xff\n", "--json")
    records = [json.loads(line) for line in out.splitlines()]
    assert code == 1 and records[1] == {"line": 2, "tokens": [], "parses": [],
                                        "error": "not valid UTF-8 text (byte 20)"}
    assert err == "mirror: error: <stdin>:2:2: not valid UTF-8 text (byte 20)\n"


def test_a_line_over_the_bound_stops_with_fileios_message(monkeypatch, capsys):
    monkeypatch.setattr("reasoner.fileio.MAX_LINE_BYTES", 24)   # (the text bound would refuse the lexicon)
    code, out, err = _run(monkeypatch, capsys, b"knife cut cucumber\n" + b"x" * 30 + b"\nknife cut cucumber\n")
    assert code == 2 and out.startswith("1. cut(knife,cucumber)") and len(out.splitlines()) == 1
    assert err == "mirror: error: <stdin>:2: a line longer than the limit of 24 bytes for a line of text " \
                  "(docs/limits.md)\n"


def test_a_line_is_answered_before_stdin_ends():
    """Interactive use: each line's result comes while standard input is still open (a reader
    waiting for a whole block would give nothing until it closes)."""
    proc = subprocess.Popen([sys.executable, "-m", "reasoner.cli", "parse", "-l", SEED, "--no-derivation"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        proc.stdin.write(b"knife cut cucumber\n")
        proc.stdin.flush()
        ready, _, _ = select.select([proc.stdout], [], [], 120)
        assert ready, "no answer while stdin is open"
        assert os.read(proc.stdout.fileno(), 4096).startswith(b"1. cut(knife,cucumber)")
    finally:
        proc.stdin.close()
        proc.wait(timeout=120)
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == 0


SMALL = ("type NP : e\ntype AP : t\nstart AP\nknife := NP : knife\ncucumber := NP : cucumber\n"
         "cut := (AP\\NP)/NP : \\y.\\x.cut(x,y)\n\"cutting board\" := NP : board\n")


@pytest.mark.parametrize("data,where,caret,parsed", [
    (b"knife cut cucumber\n  knife  zork cucumber\n", "2:10", "    knife  zork cucumber\n           ^", 1),
    (b"\xef\xbb\xbfzork cut knife\nknife cut knife\n", "1:1", "  zork cut knife\n  ^", 1),  # (the mark not counted)
    (b"knife cut cucumber\r\n\xc3\xa9\xe2\x82\xac cut knife\r\n", "2:1", "  \u00e9\u20ac cut knife\n  ^", 1),
    (b"knife cut \xc3\xa9\xe2\x82\xacx\r\n", "1:11", "  knife cut \u00e9\u20acx\n            ^", 0),  # columns in characters
])
def test_a_token_with_no_entry_is_named_by_line_and_column_with_a_caret(data, where, caret, parsed, monkeypatch,
                                                                      capsys, tmp_path):
    lexicon = tmp_path / "small.ccg"
    lexicon.write_text(SMALL)
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))
    code = main(["parse", "-l", str(lexicon), "--no-derivation"])
    out, err = capsys.readouterr()
    assert code == 1
    head, rest = err.split("\n", 1)
    assert head.startswith(f"mirror: error: <stdin>:{where}: no lexical entry for ")
    assert rest == caret + "\n"
    assert len(out.splitlines()) == parsed and out.count("1. cut(knife,") == parsed   # the others parsed


def test_a_token_inside_a_multi_word_entry_is_no_error_and_json_keeps_the_message(monkeypatch, capsys,
                                                                                tmp_path):
    from reasoner.ccg import Lexicon, parse
    from reasoner.ccg.chart import UnknownTokenError
    from reasoner.errors import CCGParseError
    lexicon = tmp_path / "small.ccg"
    lexicon.write_text(SMALL)
    lex = Lexicon.load(lexicon)
    assert parse(lex, ["knife", "cut", "cutting", "board"])      # 'board' alone has no entry
    with pytest.raises(UnknownTokenError) as info:
        parse(lex, ["knife", "cut", "cucumbr"])
    assert isinstance(info.value, CCGParseError) and (info.value.token, info.value.index) == ("cucumbr", 2)
    assert info.value.line is None and "near matches: cucumber" in info.value.message
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"knife cut cucumbr\n"), encoding="utf-8"))
    assert main(["parse", "-l", str(lexicon), "--json"]) == 1
    out, err = capsys.readouterr()
    record = json.loads(out)
    assert record["line"] == 1 and record["error"] == info.value.message
    assert err.startswith("mirror: error: <stdin>:1:11: no lexical entry for 'cucumbr'")
