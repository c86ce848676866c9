"""Issue 21: terms with shared subterms (§2), the λ-calculus subcommands' edge cases (§4, §6).

A 30-deep ``(\\x.g(x,x))(…)`` is 392 bytes of text whose normal form is a tree of 2³² nodes;
every test here would run for hours (or exhaust memory) if a walk over that tree were made."""
import io
import sys

import pytest

from reasoner.cli import main
from reasoner.errors import LogicTypeError, NormalizationError, ParseError, ResourceLimitError
from reasoner.logic import (And, App, Const, Lam, Signature, Var, infer_types, is_normal, normalize,
                            parse, size, to_ascii)
from reasoner.logic.printer import MAX_PRINT_SIZE

g, a, b = Const("g"), Const("a"), Const("b")


def doubling(depth: int, leaf=a):
    """``g(t, t)`` nested ``depth`` times, each level sharing one object: 2**depth leaves."""
    t = leaf
    for _ in range(depth):
        t = App(App(g, t), t)
    return t


def nested_text(depth: int) -> str:
    t = "a"
    for _ in range(depth):
        t = f"(\\x.g(x,x))({t})"
    return t


def test_size_is_the_tree_size_and_cached():
    assert size(parse("g(a,a)")) == 5
    # s(0) = 1, s(k) = 3 + 2 s(k-1)  =>  s(k) = 2**(k+2) - 3
    assert size(doubling(40)) == 2 ** 42 - 3


def test_equality_and_hash_of_shared_terms_are_not_exponential():
    one, two = doubling(60), doubling(60)
    assert one is not two
    assert one == two and hash(one) == hash(two)
    assert one != doubling(60, leaf=b)
    assert doubling(59) != one
    # equal hashes and sizes but different structure deep down still compare unequal
    left = App(App(g, doubling(30)), doubling(30, leaf=b))
    right = App(App(g, doubling(30, leaf=b)), doubling(30))
    assert left != right


def test_equality_with_two_partners_per_shared_subterm():
    # b's level k has two distinct (equal) objects, both over b's level k-1 pair: every shared
    # node of ``a`` is met with two partners, alternately; each pair is still compared once
    p = q = a
    for _ in range(60):
        p, q = App(App(g, p), q), App(App(g, p), q)
    assert p is not q and doubling(60) == p and q == doubling(60)
    assert doubling(60, leaf=b) != p


def test_normal_form_over_the_size_bound_is_refused():
    term = parse(nested_text(30))
    with pytest.raises(NormalizationError, match=r"too large: 4294967293 nodes.*2,000,000"):
        normalize(term)
    small = normalize(parse(nested_text(3)))
    assert str(small) == "g(g(g(a,a),g(a,a)),g(g(a,a),g(a,a)))"
    with pytest.raises(NormalizationError, match="size bound of 20"):
        normalize(parse(nested_text(4)), max_size=20)


def test_shared_normal_terms_are_walked_by_identity():
    big = doubling(50)
    assert is_normal(big)
    assert normalize(big) is big
    result = infer_types(big)
    assert str(result.type) == "?a" and str(result.constants["g"]) == "<?a,<?a,?a>>"
    with pytest.raises(LogicTypeError, match="type clash"):
        infer_types(App(doubling(50), a), {"g": "<e,<e,e>>", "a": "e"})


def test_shared_subterms_with_binders_are_typed_at_each_occurrence():
    # one λ object used where its variable must be e and where it must be t
    shared = Lam(Var("y"), doubling(6))
    term = And(App(Const("p"), shared), App(Const("q"), shared))
    sig = {"p": "<<e,e>,t>", "q": "<<t,e>,t>", "g": "<e,<e,e>>", "a": "e"}
    assert str(infer_types(term, sig).type) == "t"


def test_printing_is_bounded():
    big = doubling(30)
    with pytest.raises(ResourceLimitError, match=f"too large to print.*{MAX_PRINT_SIZE:,}"):
        str(big)
    with pytest.raises(ResourceLimitError):
        big.unicode()
    assert "too large to print" in repr(big)
    assert to_ascii(big, limit=20).startswith("g(g(g(g(g(g(g(")
    assert len(to_ascii(big, limit=20)) <= 21
    assert to_ascii(parse("f(a,b)"), limit=100) == "f(a,b)"


def _cli(argv, capsys, stdout=None, monkeypatch=None):
    if stdout is not None:
        monkeypatch.setattr(sys, "stdout", stdout)
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_normalize_shared_term_is_a_clear_error(capsys):
    code, out, err = _cli(["normalize", nested_text(30)], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "β-normal form too large" in err


def test_cli_term_starting_with_dash(capsys):
    assert _cli(["normalize", "--", "-p(x)"], capsys)[1] == "-p(x)\n"
    assert _cli(["type", "--", "-p(x)"], capsys)[1].startswith("-p(x) : t")
    with pytest.raises(SystemExit):
        main(["normalize", "--help"])
    assert "after '--'" in capsys.readouterr().out
    with pytest.raises(SystemExit) as stop:
        main(["normalize", "-p(x)"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and "goes after '--': mirror normalize -- '-p(x)'" in err


def test_cli_unicode_to_an_ascii_output(capsys, monkeypatch):
    raw = io.BytesIO()
    ascii_out = io.TextIOWrapper(raw, encoding="ascii")
    code, _, err = _cli(["normalize", "--unicode", "\\x.x"], capsys, ascii_out, monkeypatch)
    ascii_out.flush()
    assert code == 2 and raw.getvalue() == b""
    assert "output encoding ascii" in err and "no --unicode" in err and "Traceback" not in err
    code, _, _ = _cli(["normalize", "\\x.x"], capsys, ascii_out, monkeypatch)
    ascii_out.flush()
    assert code == 0 and raw.getvalue() == b"\\x.x\n"


def test_cli_max_steps_must_be_positive(capsys):
    code, out, err = _cli(["normalize", "--max-steps", "-1", "(\\x.x)(a)"], capsys)
    assert code == 2 and out == "" and "--max-steps must be at least 1" in err


def test_signature_names_given_twice():
    with pytest.raises(ParseError, match="'x' is given a type twice") as info:
        Signature.parse("x:e, y:t, x:e", source="--signature")
    assert info.value.column == 11
    assert Signature.parse("x:e, y:t")["y"] == parse_type_t()


def parse_type_t():
    from reasoner.logic import parse_type
    return parse_type("t")


def test_cli_signature_duplicate(capsys):
    code, out, err = _cli(["type", "cut(x,y)", "--signature", "cut:<e,<e,t>>,cut:<e,t>"], capsys)
    assert code == 2 and out == "" and "given a type twice" in err


def test_parse_error_contract_is_the_documented_one(capsys):
    """docs/cli.md: message line, source line indented by two, caret under the column."""
    from pathlib import Path
    doc = (Path(__file__).resolve().parents[2] / "docs" / "cli.md").read_text(encoding="utf-8")
    block = doc.split("$ mirror normalize '\\x.(f(x)'\n", 1)[1].split("```", 1)[0]
    code, out, err = _cli(["normalize", "\\x.(f(x)"], capsys)
    assert code == 2 and out == ""
    assert err == block
    assert err.splitlines()[2].index("^") == 2 + 8   # column 9, under the end of the input


def test_cli_type_of_one_name_prints_it_once_and_errors_name_the_term(capsys):
    code, out, err = _cli(["type", "knife"], capsys)
    assert code == 0 and out == "knife : ?a\n"
    code, out, err = _cli(["type", "cut(knife,x)"], capsys)
    assert code == 0 and out.splitlines() == ["cut(knife,x) : ?a", "  cut : <?b,<?c,?a>>", "  knife : ?b", "  x : ?c"]
    code, out, err = _cli(["type", "knife(knife)"], capsys)
    assert code == 2 and out == "" and err.startswith("mirror: error: <term>: type clash in knife(knife)")
    code, out, err = _cli(["normalize", "--max-steps", "3", "(\\x.x(x))(\\x.x(x))"], capsys)
    assert code == 2 and out == "" and err.startswith("mirror: error: <term>: β-normalisation exceeded 3 steps")
