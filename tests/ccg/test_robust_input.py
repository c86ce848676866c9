"""Issue 21 for the CCG side: the chart's node bound (§2), shared-subterm meanings in a lexicon
(§2), non-finite weights (§5), byte-order marks, repeated types, empty words, includes and
``mirror parse`` on standard input (§6)."""
import io
import sys
from pathlib import Path

import pytest

from reasoner import ccg
from reasoner.cli import main
from reasoner.errors import LexiconError, NormalizationError, ParseError, ResourceLimitError
from reasoner.ccg import Lexicon, build_chart
from reasoner.ccg.semantics import export_implications
from reasoner.fileio import read_text
from reasoner.logic import parse

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"
BASE = "type N : e\ntype AP : t\n"


@pytest.fixture(scope="module")
def seed():
    return Lexicon.load(SEED)


def chain(n: int) -> str:
    return " then ".join(["knife cut cucumber"] * n)


# ------------------------------------------------------------------ the chart's node bound

def test_node_bound_counts_the_meanings(seed):
    ch = build_chart(seed, chain(3))
    assert ch.roots()
    with pytest.raises(ResourceLimitError, match=r"exceed 200 λ-term nodes for 11 tokens"):
        build_chart(seed, chain(3), max_nodes=200)
    with pytest.raises(ResourceLimitError, match="λ-term nodes"):
        ccg.parse(seed, chain(3), max_nodes=200)


@pytest.mark.slow
def test_twelve_clauses_stop_at_the_default_bound(seed):
    """47 words: 590 s and 1.9 GB before; now the error comes after ~3 s and < 100 MB."""
    with pytest.raises(ResourceLimitError, match="exceed 500,000 λ-term nodes for 47 tokens"):
        ccg.parse(seed, chain(12))


# ------------------------------------------------------------------ shared-subterm meanings

def _nested(depth: int) -> str:
    t = "a"
    for _ in range(depth):
        t = f"(\\x.g(x,x))({t})"
    return t


def test_shared_meaning_in_a_lexicon_is_a_located_error():
    text = BASE + f"boom := N : {_nested(30)}\n"
    with pytest.raises(NormalizationError, match="too large") as info:
        Lexicon.from_text(text, source="boom.ccg")
    assert (info.value.source, info.value.line) == ("boom.ccg", 3)


def test_shared_meaning_within_the_bound_loads_and_parses():
    lex = Lexicon.from_text(BASE + f"boom := N : {_nested(12)}\n")
    (p,) = ccg.parse(lex, "boom")
    assert p.probability == 1.0


def test_deep_implication_chain_is_exported_iteratively():
    t = "z"
    for i in range(3000):
        t = f"p{i}(a) -> ({t})"
    lex = Lexicon.from_text("type N : t\nboom := N : " + t + "\n")
    assert type(lex.entries[0].semantics).__name__ == "Imp"
    assert str(export_implications(parse("a -> (b -> (c -> d))"))) == "a & (b & c) -> d"


# ------------------------------------------------------------------ weights

@pytest.mark.parametrize("line, column", [
    ("k := N : k @ 1e400", 14), ("k := N : k @ -1e400", 14),
    ("unary N => AP : \\x.p(x) @ 1e999", 27), ("rule > @ -1e400", 10)])
def test_non_finite_weights_are_refused(line, column):
    with pytest.raises(LexiconError, match="not a finite number") as info:
        Lexicon.from_text(BASE + line + "\n", source="w.ccg")
    assert (info.value.source, info.value.line, info.value.column) == ("w.ccg", 3, column)


def test_api_weight_must_be_finite():
    with pytest.raises(LexiconError, match="not a finite number"):
        Lexicon.from_text(BASE).add("k", "N", "k", float("inf"))
    assert Lexicon.from_text(BASE).add("k", "N", "k", 1e300).entries[0].weight == 1e300


# ------------------------------------------------------------------ §6 smaller items

def test_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.ccg"
    path.write_bytes(b"\xef\xbb\xbf" + (BASE + "k := N : k\n").encode())
    assert read_text(path).startswith("type N")
    assert [e.word for e in Lexicon.load(path).entries] == ["k"]
    assert [e.word for e in Lexicon.from_text("\ufeff" + BASE + "k := N : k\n").entries] == ["k"]


def test_repeated_type_statement(tmp_path):
    with pytest.raises(LexiconError, match=r"type of N declared again \(first at line 1\)") as info:
        Lexicon.from_text(BASE + "type N : t\n", source="t.ccg")
    assert info.value.line == 3
    (tmp_path / "inc.ccg").write_text("type N : e\n")
    (tmp_path / "ok.ccg").write_text('include "inc.ccg"\ntype N : e\nk := N : k\n')
    assert Lexicon.load(tmp_path / "ok.ccg").types["N"] is not None
    (tmp_path / "bad.ccg").write_text('include "inc.ccg"\ntype N : t\n')
    with pytest.raises(LexiconError, match="first in an included file, as e"):
        Lexicon.load(tmp_path / "bad.ccg")


@pytest.mark.parametrize("word", ['""', '"a\tb"', '"a  b"', '" a"', '"a "'])
def test_words_that_can_never_be_tokens(word):
    with pytest.raises(LexiconError, match="can never be a token") as info:
        Lexicon.from_text(BASE + f"{word} := N : k\n", source="w.ccg")
    assert (info.value.line, info.value.column) == (3, 1)


def test_a_multiword_entry_reads_writes_and_parses():
    lex = Lexicon.from_text('type NP : e\n"new york" := NP : new_york\nbig := NP/NP : \\x.x\n')
    assert [e.words for e in lex.entries] == [("new", "york"), ("big",)] and lex.longest == 2
    assert Lexicon.from_text(lex.to_text()) == lex                  # quoted back, losslessly
    assert [str(p.semantics) for p in ccg.parse(lex, "big new york")] == ["new_york"]


def test_include_error_does_not_echo_the_included_text(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:x:0:0:hunter2:/root:/bin/bash\nmore\n")
    top = tmp_path / "top.ccg"
    top.write_text(f'include "{secret}"\n')
    with pytest.raises(ParseError) as info:
        Lexicon.load(top)
    message = str(info.value)
    assert "hunter2" not in message and "root:x" not in message
    assert message.startswith(f"{secret}:1:5: not a .ccg lexicon")
    assert f"included from {top}:1" in message
    # an error in the file itself still shows the line and a caret
    with pytest.raises(ParseError) as own:
        Lexicon.from_text("k := N : (\n", source="own.ccg")
    assert str(own.value).count("\n") == 2 and "k := N : (" in str(own.value)


# ------------------------------------------------------------------ mirror parse on stdin

def _stdin(monkeypatch, data: bytes):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))


def test_stdin_failing_line_is_named_and_the_others_parsed(monkeypatch, capsys):
    _stdin(monkeypatch, b"\xef\xbb\xbfknife cut cucumber\n\xff\xfe cut\n\nspoon stir bowl\n")
    code = main(["parse", "-l", str(SEED), "--no-derivation"])
    out, err = capsys.readouterr()
    assert code == 1
    assert out.splitlines()[0].startswith("1. cut(knife,cucumber)")
    assert out.splitlines()[1].startswith("1. stir(spoon,bowl)")
    assert err == "mirror: error: <stdin>:2:1: not valid UTF-8 text (byte 19)\n"   # (the mark not counted)


def test_stdin_json_error_records_carry_the_line(monkeypatch, capsys):
    _stdin(monkeypatch, (chain(12) + "\n").encode())
    code = main(["parse", "-l", str(SEED), "--json"])
    out, err = capsys.readouterr()
    assert code == 1 and '"line": 1' in out and "<stdin>:1: chart meanings exceed" in err


def test_parse_help_documents_the_contract(capsys):
    with pytest.raises(SystemExit):
        main(["parse", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "<stdin>:LINE" in text and "after '--'" in text and "caret" in text


def test_tokens_after_double_dash(capsys):
    assert main(["parse", "-l", str(SEED), "--no-derivation", "--", "knife", "cut", "cucumber"]) == 0
    assert capsys.readouterr().out.startswith("1. cut(knife,cucumber)")


def test_tree_output_to_an_ascii_stream(monkeypatch, capsys):
    raw = io.BytesIO()
    monkeypatch.setattr(sys, "stdout", io.TextIOWrapper(raw, encoding="ascii"))
    code = main(["parse", "-l", str(SEED), "--tree", "knife cut cucumber"])
    sys.stdout.flush()
    assert code == 2 and raw.getvalue() == b""
    assert "no --tree" in capsys.readouterr().err
