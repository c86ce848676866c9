"""Differential test of the two λ-term readers (issue 26): the hand-written reader
(``reasoner.logic.reader.read``) and lark's LALR parser of the grammar it implements
(``syntax.lark`` / ``syntax_wide.lark``, the specification). On every text — NLTK's logic.doctest
expressions, the fuzz corpus and seeds, hypothesis-generated terms (printed ASCII and Unicode) and
near-valid edits of them — both scopes must give the same tree, or both reject the text; a
rejected text's ``ParseError`` is lark's error (same words, line and column) and names no grammar
terminal."""
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lark.exceptions import UnexpectedInput

from reasoner.errors import ParseError
from reasoner.logic import parse
from reasoner.logic.parser import _error, _parser, _word_operator_hint
from reasoner.logic.reader import read

from .test_properties import terms

ROOT = Path(__file__).resolve().parents[2]
SCOPES = ("nltk", "wide")
TERMINAL = ("NAME", "_LPAR", "_RPAR", "$END", "__ANON", "Token(")


def _lark(text, scope):
    try:
        return _parser(scope).parse(text), None
    except UnexpectedInput as exc:
        return None, exc


def agree(text: str) -> None:
    for scope in SCOPES:
        ours = read(text, scope == "wide")
        theirs, exc = _lark(text, scope)
        if exc is None:
            assert ours is not None, f"{scope}: lark accepts {text!r}, the reader refuses it"
            assert ours == theirs and repr(ours) == repr(theirs), f"{scope}: trees differ for {text!r}"
            assert parse(text, scope=scope) == theirs
            continue
        assert ours is None, f"{scope}: lark refuses {text!r}, the reader builds {ours!r}"
        if not text.strip():
            continue   # parse() reports an empty term itself
        want = _word_operator_hint(_error(exc, text, "<t>"), text)
        with pytest.raises(ParseError) as info:
            parse(text, "<t>", scope=scope)
        got = info.value
        assert (got.message, got.line, got.column) == (want.message, want.line, want.column), text
        assert not any(t in got.message for t in TERMINAL), got.message


def _nltk_corpus():
    pytest.importorskip("nltk")
    from .test_nltk_differential import CORPUS
    return CORPUS


def test_nltk_doctest_expressions():
    corpus = _nltk_corpus()
    assert len(corpus) > 100
    for text in corpus:
        agree(text)


def _fuzz_texts():
    texts = [p.read_text(encoding="utf-8") for p in sorted((ROOT / "tests/corpus/logic_term").glob("*"))]
    from tests.fuzz.targets import targets
    for name in ("logic_term", "logic_normalize"):
        texts += list(targets()[name].seeds)
    return texts


def test_fuzz_corpus_and_seeds():
    texts = _fuzz_texts()
    assert texts
    for text in texts:
        agree(text)


# the shapes where precedence decides: prefix operators before applications, binders' scope,
# chains of one level, '!=' among '=', keywords where names belong, empty and unbalanced lists
TRICKY = [
    "-f(x)", "-(f)(x)", "-f(x)(y)", r"\x.f(x)(y)", r"\x.(f)(y)", r"all x.f(x)(y) & q", "a != b = c",
    r"a = all x.b = c & d", r"\x y.P(x,y)", r"\P.P(x)", r"\P x.P(x) & Q", "a <-> b -> c | d & e = f",
    "(a)", "f(x, g(y))(z)", "f( x , y )", "f(x)(y)(z)", "--a", "-\\x.a & b", r"exists x y.a -> b",
    "∀x.∃y.R(x,y)", "λx.¬P(x) ∧ Q ∨ R → S ↔ T", "a ≠ b", "a^b", "a=>b<=>c", "f(all)", "f(x,all)",
    "\\x all.a", "f(a)b", "a(b)(c", "((a)", "(a))", "(a,b)", "f()", "f(,)", "a b", "all", "\\.x",
    "x.", "f(x) g", "a = = b", "a -> ", "\\x f(x).a", "\\f(x).a", "a\tb", "a\v", " a ", "allx(y)",
    "some x.P(x)", "exist x.P", "forall x.P", "P(x')", "?x", "@a", "a-b", "a!b", "a !b", "!a", "¬¬a",
    "f(x)(", "#", "{x}", "x and y", "not(x)", "\\x.\\y.f(x)(y) = g", "a & b = c & d | e -> f <-> g",
    "all x.-P(x) = Q", "-all x.P(x) & Q", "(\\x.f(x))(a)", r"(\x.(p(x) & q(x)))(obj)",
    # runs of one operator (read at once), the characters no token covers, repeated predications
    "a & b & c(d) & e", "p(x) & q(x) = r & s", "a & all & b", "a & b(c)(d) & e", "a & b ( c ) & d",
    r"f(x) & \x.g(x) & h", "a & b | c & d & e", "a != b != c", "a = b = c != d = e", "a & b & -c & d",
    "a & f(all) & b", "a & f(x, exists) & b", "x & y(", "a & b # & c", "p(x)\v & q", "a &", "& a",
    "a & & b", "f(x) & f(x) & f(x)", "f(x)(f(x))", "p( x )& q(y ,z)&r", "a\u00a0& b", "a & b'", "'a & b",
    "a<-b", "a<=b", "a-->b", "a!=>b", "a<->>b", "a<=>=b", "x & y & all x.p(x) & z",
    # a name and its '(' as one token
    "a & f( & b", "a & f ( & b", "f (g(x))", "f(g (x), h(y))(z)", "all(x)", "f(all(x))", "\\x y(.a",
    "-f (x) & g", "f ( ", "f(", "(f)(x)", "a & f(g(x)) & b", "x(y)(z)(w)", "F(F(F(x)))",
    # a run of predications joined by '&' as one token
    "-p(x) & q(x)", "\\x.p(x) & q(x) & r(x)", "a = p(x) & q(x) & r(x) = b", "p(x) & q(x)(y) & r(x)",
    "p(x) & all(x) & q(y)", "p(x) & q(x) | r(x) & s(x)", "p(x)&q(x)&", "p(x) & q(x) & (r(x))",
    "p(x) ^ q(x) & r(x)", "p(x) & q(x) -> r(x) & s(x)", "all x.p(x) & q(x) & r(x)", "a != p(x) & q(x)",
    "p(x) & q(x, all) & r(x)", "(p(x) & q(x)) & r(x) & s(x)", "a & p(x) & q(x)", "p( x ) &\tq(y ,z) & r()",
    "exists y.p(y) & q(y) & r(y)", "p(x) & q(x) = r(x) & s(x)", "f(p(x) & q(x), r(x) & s(x))", "p(x) && q(x)",
    # a chain of unary predications with its ')'s as one token, and runs of ')'
    "f(g(h(x)))", "f(g(h(x))))", "(f(g(x)))", "((f(g(x))))", "f(g(h(x)), y)", "f(g(h(x)),", "f(g(h(x))",
    "f(a, g(h(x)))", "f(g(h(x)))(y)", "(\\x.f(g(x)))(a)", "a | f(g(x)) | b", "a & f(g(x)) & b & c",
    "f(g(all))", "all(g(x))", "f(some(x))", "f(g(x')))", "F(F(x)) & G(G(y)) & z", "f(g(x)) = h(k(y))",
    "\\x.F(F(x)))", "-f(g(x))", "f(g(x)) g(x)", "(\\M N F.M(N(F)))(\\F x.F(F(x)),\\F x.F(F(F(x))))",
    "f(" * 40 + "x" + ")" * 40, "f(" * 40 + "x" + ")" * 41, "(" * 40 + "x" + ")" * 40, "(" * 40 + "x" + ")" * 39,
    "f(" * 5 + "x" + ")" * 3 + ", y" * 2 + ")" * 2, "((x)) )", ") )", "x ))", "f(x) )",
    # a λ and its variables as one token
    "\\ x  y .f(x)", "\\all.x", "\\x y", "\\x.", "\\x..", "λx y.f(x)(y)", "\\x\\y.x", "\\x y z.\\w.f(x)",
    "\\x'.x'", "\\P.P(\\x.x)", "a & \\x.f(x) & b", "\\x.\\y.", "f(\\x.x)", "\\x. x . y", "f \\x.x",
    "\\x some.x", "\\knife.cut(knife)", "\\x\t\ny.\tf(x,y)", "(\\x.x)(\\y.y)", "\\x.-\\y.x", "-\\x.p(x)",
    "\\exists.x", "\\x(y).z", "\\ .x", "λ.x",
    # a chain closed in its token shared within the parse; open chains and other heads not
    "F(F(x)) & F(F(x))", "(F(F(x))) & F(F(x)) & ((F(F(x))))", "f(g(x)) & f(g(x), y) & f(g(x))",
    "f(g(h(x))) = f(g(h(y)))", "f(g(x))) & f(g(x))", "\\F.F(F(x)) & \\F.F(F(x))", "F(F(all)) & F(F(x))",
    # characters no token covers (a match of the tokens either side of them), at every place
    "#f(x)", "f(x)#", "f(x) # g(x)", "\\x #.x", "f(#)", "F(F(x)))#", "x\u2028", "\u00a0x", "p(x) &\v q(x)",
]


@pytest.mark.parametrize("text", TRICKY)
def test_tricky_texts(text):
    agree(text)


SETTINGS = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(terms())
def test_generated_terms(t):
    agree(str(t))
    agree(t.unicode())


@SETTINGS
@given(st.lists(st.sampled_from(list("\\λx yPQab().,&|-!=<>^¬∧∨→↔∀∃≠\t") + [
    "all ", "exists ", "->", "=>", "<=>", "<->", "!=", "knife", "f(x)", "g(x, y)", "some", "x'"]),
    max_size=30).map("".join))
def test_random_token_texts(text):
    agree(text)


@SETTINGS
@given(st.data())
def test_near_valid_edits(data):
    from tests.fuzz.strategies import near_valid
    agree(data.draw(near_valid("logic_term")))


def test_long_white_space_runs():
    """A run of white space no token follows is one match: the reader is linear in it (40,000
    trailing spaces took 46 s when findall tried the run from each of its characters)."""
    assert parse("x" + " " * 40_000) == parse("x")
    assert parse("f(" + " " * 40_000 + "x" + " " * 40_000 + ")") == parse("f(x)")
    assert read("x" + " " * 40_000 + "<") is None and read("p(x)" + " \t" * 20_000 + "&") is None
    for text in ("x" + " " * 300 + "<", "  \n\t ", "a" + " " * 200 + "#" + " " * 200 + "b", "f(x) " * 50):
        agree(text)


def test_repeated_predications_share_only_small_terms():
    """A predication repeated in one text is one term when small; a large one (type inference
    remembers large subterms by identity) is made at each place, as the same text may stand under
    different binders."""
    small = parse(r"(\x.f(x)) & (\x.f(x))")
    assert small.left.body is small.right.body
    args = ",".join(["x"] * 16)
    large = parse(rf"(\x.f({args})) & (\x.f({args}))")
    assert large.left.body == large.right.body and large.left.body is not large.right.body
    assert large.left.body._size >= 32


def test_closed_chains_are_shared_within_one_parse():
    """A chain of unary predications closed within its token (``F(F(F(x)))`` and the ')'s after
    it) is one term wherever its text recurs in the parse, as a predication of names is; a chain
    whose heads wait for further arguments is made at each place. Equal trees either way (the
    differential cases above), and nothing is shared from one parse to the next."""
    church = r"(\F x." + "F(" * 6 + "x" + ")" * 6 + ")"
    t = parse(rf"(\M N F.M(N(F)))({church},{church})")
    first, second = t.fn.arg, t.arg
    assert first == second and first is not second        # the binders are made at each place
    assert first.body.body is second.body.body             # F(F(F(F(F(F(x)))))) once
    assert parse(church).body.body is not first.body.body  # a new parse, new terms
    open_ = parse("f(g(h(x)), y) & f(g(h(x)), y)")
    assert open_.left == open_.right and open_.left.fn.arg is not open_.right.fn.arg
