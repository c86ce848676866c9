"""No error message names a grammar's internals (issue 25).

Every ``*.lark`` grammar of the project has a reader here, fed a set of malformed inputs; the
message each raises must be in the notation's own words: none of the grammar's terminal names
(``__ANON_2``, ``_NL``, ``LPAR``, ``NAME``, ...), no ``$END``, no ``Token('...')``. A grammar file
without a reader below fails the test, so a new format cannot skip the check.
"""
import re
from pathlib import Path

import pytest

from reasoner.errors import MirrorError, lark_expected, lark_found, lark_terminal_words

ROOT = Path(__file__).resolve().parents[2]

LOGIC = ["f(", "f(x", ")", "\\.x", "f(x,,y)", "all x.", "x &", "x y z", "f(x) g", "a = = b", "#",
         "\\x", "-", "x and y", "not x", "all", "f(x))", "(((", "1 ->", "x implies y", "x iff y",
         ",", "f(,)", "\\x y", "exists .x", "a <-> ", "{x}", "\\x.", "f(x)(", "a != "]


def _db(tmp_path):
    from reasoner.batch.treebank_db import open_treebank
    return open_treebank(str(tmp_path / "tb.sqlite"))


def _readers():
    """grammar file (relative to reasoner/) -> (the lark parser getter, reader, bad inputs)."""
    from reasoner.batch import treebank_db
    from reasoner.ccg import Lexicon, category, lexicon
    from reasoner.logic import parse, types
    from reasoner.logic import parser as logic_parser
    from reasoner.macfg import grammar, tree, treebank
    from reasoner.spf import logical_form
    from reasoner.spf import types as spf_types

    def lexicon_reader(notation):
        return lambda t: Lexicon.from_text(t, source="<t>", notation=notation)

    return {
        "logic/syntax.lark": (lambda: logic_parser._parser("nltk"),
                              lambda t: parse(t, source="<t>"), LOGIC),
        "logic/syntax_wide.lark": (lambda: logic_parser._parser("wide"),
                                   lambda t: parse(t, source="<t>", scope="wide"), LOGIC),
        "logic/types.lark": (types._type_parser, types.parse_type,
                             ["<e,", "e ->", "<e t>", "(", ")", "E", "<e,t", "e e", "->", "<,>", "e,t",
                              "<e,t>>", "?a ?b"]),
        "ccg/category.lark": (category.category_parser, category.parse_category,
                              ["(AP\\NP", "AP\\", "/NP", "AP NP", "()", "AP\\\\NP", "[x]", "AP[", "(",
                               "AP)", "AP/[f]"]),
        "ccg/lexicon.lark": (lexicon._ccg_parser, lexicon_reader("ccg"),
                             ["Cut := (AP\\NP", "Cut :=", "type AP", "combinators", "start",
                              "unary N =>", "rule >T", "include", "generator /x/", "kind",
                              "argkinds a", ":= NP", "Cut := NP @", "Cut := NP @ x", "Cut NP",
                              "Cut := (AP\\NP)/NP : \\x.(f(x)", "type AP :", "include foo", "rule",
                              "unary", "Cut := / NP", "Cut := NP NP", "kind a <",
                              "generator x := N", "\"x", "Cut := NP[", "Cut := ) NP",
                              "Cut := NP : x @ 1 2", "generalize"]),
        "ccg/nltk_lexicon.lark": (lexicon._nltk_parser, lexicon_reader("nltk"),
                                  [":-", "Det ::", "the =>", "the => NP {", ":- S,", "the => (NP",
                                   ":- S\nthe => S/", "Det :: (", "x", ":- S NP", "the => NP NP",
                                   ":- S\nthe => S {\\x.}"]),
        "macfg/grammar_file.lark": (grammar._parser, lambda t: grammar.parse_grammar(t, "<t>"),
                                    ["start", "A ->", "A -> B [", "A -> B [x]", "sentence", "@",
                                     "A B", "A -> 'x' [0.5", "start A B", "A -> | B", "'x'", "->",
                                     "start A\nA -> @", "A -> B [0.5] [1]"]),
        "macfg/penn.lark": (tree._penn, tree.parse_forest, ["(", ")", "(A", "()", "(A (B)", "A)"]),
        "macfg/treebank.lark": (treebank._parser, treebank.parse_treebank,
                                ["episode", "episode x\n0 a b", "episode x\nend x", "x",
                                 "episode x\n0 a b c =>", "episode x\nmeta a\nend",
                                 "episode x\n0 a b c ! => (A\nend"]),
        "batch/query.lark": (treebank_db._grammar, None,
                             ["which episodes contain", "what action follows", "which foo bar",
                              "what object follows cut of of"]),
        "spf/spf.lark": (logical_form._parser, logical_form.read_logical_form,
                         ["(lambda", "(", ")", "(lambda $0:e", "()", "(a:e", "$0:e",
                          "(lambda x:e y:e)"]),
        "spf/spf_type.lark": (spf_types._type_parser, spf_types.parse_spf_type,
                              ["<e,", "<e", "e*,", "<>", "e t", "*", "<e,t>>"]),
    }


def _internal_names(parser) -> set[str]:
    return {t.name for t in parser.terminals} | {"$END", "_NL"}


def _leaks(message: str, names: set[str], text: str) -> list[str]:
    """Terminal names in ``message`` that are not simply part of the input ``text``."""
    found = []
    for name in names:
        word = re.compile(rf"(?<![A-Za-z0-9_$]){re.escape(name)}(?![A-Za-z0-9_])")
        if word.search(message) and not word.search(text):
            found.append(name)
    for generic in ("__ANON", "Token(", "$END"):
        if generic in message and generic not in text:
            found.append(generic)
    return sorted(set(found))


def test_every_grammar_has_a_reader_here():
    grammars = {str(p.relative_to(ROOT / "reasoner")) for p in (ROOT / "reasoner").rglob("*.lark")}
    assert grammars <= set(_readers()), f"grammars without a reader in this test: {sorted(grammars - set(_readers()))}"


@pytest.mark.parametrize("grammar", sorted(_readers()))
def test_no_terminal_name_in_error_messages(grammar, tmp_path):
    get_parser, reader, inputs = _readers()[grammar]
    if reader is None:  # the tree bank's questions
        db = _db(tmp_path)
        reader = db.query
    names = _internal_names(get_parser())
    raised = 0
    for text in inputs:
        try:
            reader(text)
        except MirrorError as exc:
            raised += 1
            leaks = _leaks(str(exc), names, text)
            assert not leaks, f"{grammar}: {text!r} -> {exc} names grammar internals {leaks}"
    assert raised >= len(inputs) // 2, f"{grammar}: most malformed inputs should be refused"


def test_the_helpers_never_return_a_terminal_name():
    from reasoner.ccg.lexicon import _ccg_parser
    parser = _ccg_parser()
    for t in parser.terminals:
        words = lark_terminal_words(t.name, parser)
        assert t.name not in words or t.name.lower() in words, (t.name, words)
    assert lark_terminal_words("__ANON_7") == "another token"
    assert lark_terminal_words("$END") == "end of input"
    assert lark_terminal_words("_NL") == "end of line"
    assert lark_expected({"__ANON_2"}, parser) == "expected ':='"
    assert lark_expected(set()) == ""

    class Stop:  # an UnexpectedCharacters-like error at '{'
        pos_in_stream = 2
    assert lark_found(Stop(), "a {b}") == "character '{'"


@pytest.mark.parametrize("grammar, text, words", [
    ("ccg/lexicon.lark", "Cut NP", "unexpected 'NP' in lexicon; expected ':='"),
    ("ccg/lexicon.lark", "Cut := (AP\\NP", "expected one of ')', a slash ('/' or '\\')"),
    ("ccg/nltk_lexicon.lark", ":- S NP", "expected one of ',', end of line"),
    ("macfg/grammar_file.lark", "A B", "unexpected 'B'; expected '->'"),
    ("macfg/grammar_file.lark", "A -> B [x]", "expected a probability"),
    ("macfg/penn.lark", "A)", "bad bracketed tree: unexpected 'A'; expected '('"),
    ("macfg/treebank.lark", "x", "unexpected 'x'; expected one of 'episode', end of line"),
    ("logic/types.lark", "e,t", "unexpected ','; expected end of type"),
    ("spf/spf_type.lark", "<>", "expected one of '<', a type name"),
])
def test_errors_say_what_was_expected_in_the_notations_words(grammar, text, words):
    reader = _readers()[grammar][1]
    with pytest.raises(MirrorError) as info:
        reader(text)
    assert words in str(info.value)
