"""Terms, syntax, printing, substitution, β/η/α on hand-picked cases."""
import pickle
import sys

import pytest

from reasoner.errors import MirrorError, NormalizationError, ParseError
from reasoner.logic import (All, And, App, Const, Eq, Exists, Iff, Imp, Lam, Not, Or, Var,
                            alpha_equivalent, alpha_key, app, conj, conjuncts, eta_reduce,
                            free_variables, lam, literals, normalize, parse, split_implication,
                            strip_lambdas, strip_quantifiers, substitute, uncurry)

x, y, z = Var("x"), Var("y"), Var("z")
knife, cucumber = Const("knife"), Const("cucumber")
cut, divided = Const("cut"), Const("divided")


def test_curried_application_and_names():
    t = parse("cut(knife,cucumber)")
    assert t == App(App(cut, knife), cucumber)
    assert parse("take_down(object_014, x)") == app("take_down", "object_014", "x")
    assert isinstance(parse("x"), Var) and isinstance(parse("P"), Var)
    assert isinstance(parse("knife"), Const)


@pytest.mark.parametrize("text, expected", [
    (r"\x.P(x) & Q(x)", And(Lam(x, App(Var("P"), x)), App(Var("Q"), x))),
    (r"\x.(P(x) & Q(x))", Lam(x, And(App(Var("P"), x), App(Var("Q"), x)))),
    (r"exists x.P(x) & Q", And(Exists(x, App(Var("P"), x)), Var("Q"))),
    (r"all x.x = y", All(x, Eq(x, y))),
    (r"P -> Q -> R", Imp(Imp(Var("P"), Var("Q")), Var("R"))),
    (r"P | Q & R", Or(Var("P"), And(Var("Q"), Var("R")))),
    (r"P & Q | R", Or(And(Var("P"), Var("Q")), Var("R"))),
    (r"P <-> Q -> R", Iff(Var("P"), Imp(Var("Q"), Var("R")))),
    (r"-P & Q", And(Not(Var("P")), Var("Q"))),
    (r"-a = b", Eq(Not(Var("a")), Var("b"))),
    (r"a != b", Not(Eq(Var("a"), Var("b")))),
    (r"a = b & c", And(Eq(Var("a"), Var("b")), Var("c"))),
    (r"\x.P(x)(a)", App(Lam(x, App(Var("P"), x)), Var("a"))),
    (r"\x y.f(x,y)", Lam(x, Lam(y, App(App(Var("f"), x), y)))),
    (r"P(x)(y)", App(App(Var("P"), x), y)),
])
def test_nltk_precedence(text, expected):
    assert parse(text) == expected


@pytest.mark.parametrize("ascii_, uni", [
    (r"\x.(P(x) & -Q(x))", "λx.(P(x) ∧ ¬Q(x))"),
    (r"all x.(P(x) -> Q(x))", "∀x.(P(x) → Q(x))"),
    (r"exists x.(P(x) | Q(x))", "∃x.(P(x) ∨ Q(x))"),
    (r"P <-> Q", "P ↔ Q"),
    (r"a != b", "a ≠ b"),
])
def test_unicode_notation(ascii_, uni):
    assert parse(ascii_) == parse(uni)
    assert parse(ascii_).unicode() == uni
    assert str(parse(uni)) == ascii_


@pytest.mark.parametrize("text", [
    r"cut(knife,cucumber) -> divided(cucumber)",
    r"\y x.(cut(x,y) -> divided(y))",
    r"connected(tomato,cucumber) & divided(tomato) & divided(cucumber)",
    r"-connected(spoon,bowl)",
    r"all y.(tomato(y) & cut(knife,y) -> divided(y))",
    r"\f g.before(f,g)",
    r"(\x.P(x))(a)",
    r"P & (Q & R)",
    r"(P -> Q) -> R",
    r"P -> (Q -> R)",
    r"-(a = b)",
    r"--P",
    r"P((a & b))",
    r"(exists x.P(x)) & Q(x)",
])
def test_print_parse_round_trip(text):
    t = parse(text)
    assert parse(str(t)) == t
    assert parse(t.unicode()) == t


def test_canonical_strings():
    assert str(parse("cut(knife , cucumber)->divided(cucumber)")) == \
        "cut(knife,cucumber) -> divided(cucumber)"
    assert str(parse(r"\x.\y.sees(x,y)")) == r"\x y.sees(x,y)"
    assert str(parse(r"exists x.exists y.P(x,y)")) == r"exists x y.P(x,y)"
    assert str(parse(r"-(a = b)")) == "a != b"


def test_terms_are_frozen_hashable_picklable():
    t = parse(r"\x.cut(x,cucumber) & divided(cucumber)")
    with pytest.raises(AttributeError):
        t.left = x
    assert {t: 1}[parse(str(t))] == 1
    assert pickle.loads(pickle.dumps(t)) == t
    assert t != parse(r"\x.cut(x,knife) & divided(cucumber)")
    assert repr(Var("x")) == "Var('x')"


@pytest.mark.parametrize("text, line, column, words", [
    ("cut(knife", 1, 10, "unclosed"),
    ("cut(knife))", 1, 11, "unbalanced"),
    ("a + b", 1, 3, "unknown operator"),
    (r"\all.P(all)", 1, 2, "reserved word"),
    (r"\.P(x)", 1, 2, "variable"),
    ("λ.P(x)", 1, 2, "variable"),
    ("P(x) &", 1, 7, "end of input"),
    ("P(x)\n & & Q", 2, 4, "expected"),
    ("", 1, 1, "empty"),
])
def test_parse_errors_have_location(text, line, column, words):
    with pytest.raises(ParseError) as info:
        parse(text, source="lexicon.ccg")
    err = info.value
    assert (err.line, err.column) == (line, column)
    assert words in err.message
    assert err.source == "lexicon.ccg"
    assert "^" in str(err)


def test_free_variables_and_substitution():
    t = parse(r"\x.see(x,y) & P(z)")
    assert free_variables(t) == {y, Var("P"), z}
    assert free_variables(parse(r"\x.see(x, knife)")) == frozenset()
    # capture avoidance: substituting x for y under \x renames the binder
    s = substitute(parse(r"\x.see(x,y)"), y, x)
    assert alpha_equivalent(s, parse(r"\z.see(z,x)"))
    assert substitute(parse(r"\y.see(x,y)"), y, knife) == parse(r"\y.see(x,y)")
    assert substitute(parse("see(x,y)"), "x", knife) == parse("see(knife,y)")


def test_normalize_examples():
    cases = [
        (r"(\y x.(cut(x,y) -> divided(y)))(cucumber)(knife)",
         "cut(knife,cucumber) -> divided(cucumber)"),
        (r"\P.P(mia)(\x.walk(x))", "walk(mia)"),
        (r"(\x.\y.f(x,y))(y)", r"\z.f(y,z)"),
        (r"exists x.(man(x) & (\P.exists x.(woman(x) & P(x)))(\y.love(x,y)))",
         r"exists x.(man(x) & exists y.(woman(y) & love(x,y)))"),
        (r"(\A.\B.exists c.(A(c) & B(c)))(\d.boxer(d),\d.sleep(d))",
         r"exists c.(boxer(c) & sleep(c))"),
    ]
    for src, nf in cases:
        assert alpha_equivalent(normalize(parse(src)), parse(nf)), src
    t = parse("divided(cucumber)")
    assert normalize(t) is t


def test_normalize_church_numerals():
    two = parse(r"\F x.F(F(x))")
    mult = parse(r"\M N F.M(N(F))")
    four = parse(r"\F x.F(F(F(F(x))))")
    assert alpha_equivalent(normalize(app(mult, two, two)), four)


def test_divergent_term_hits_the_bound():
    omega = parse(r"(\x.x(x))(\x.x(x))")
    with pytest.raises(NormalizationError) as info:
        normalize(omega, max_steps=1000)
    assert isinstance(info.value, MirrorError)
    growing = parse(r"(\x.f(x(x)))(\x.f(x(x)))")
    with pytest.raises(NormalizationError):
        normalize(growing, max_steps=10_000)


def test_deep_terms_do_not_recurse():
    n = 10_000
    limit = sys.getrecursionlimit()
    text = r"(\x.f(x))(" * n + "a" + ")" * n
    t = parse(text)
    nf = normalize(t)
    assert str(nf) == "f(" * n + "a" + ")" * n
    assert t == parse(text) and alpha_key(t) == alpha_key(parse(text))
    assert free_variables(t) == {Var("f"), Var("a")}
    assert substitute(t, Var("f"), Const("g")) != t
    assert len(conjuncts(conj(*[Const(f"c{i}") for i in range(n)]))) == n
    assert sys.getrecursionlimit() == limit


def test_alpha():
    assert alpha_equivalent(parse(r"\x.P(x)"), parse(r"\y.P(y)"))
    assert not alpha_equivalent(parse(r"\x.P(x)"), parse(r"\x.P(y)"))
    assert alpha_equivalent(parse(r"\x.\x.x"), parse(r"\y.\z.z"))
    assert not alpha_equivalent(parse(r"\x.\y.x"), parse(r"\y.\x.x"))
    assert alpha_key(parse(r"exists x.P(x)")) != alpha_key(parse(r"all x.P(x)"))


def test_eta():
    assert eta_reduce(parse(r"\x.f(x)")) == parse("f")
    assert eta_reduce(parse(r"\x y.cut(x,y)")) == parse("cut")
    assert eta_reduce(parse(r"\x.f(x,x)")) == parse(r"\x.f(x,x)")
    assert eta_reduce(parse(r"\x y.f(y,x)")) == parse(r"\x y.f(y,x)")


def test_helpers():
    body = parse("cut(x,patient) -> divided(patient)")
    t = lam(["patient", "x"], body)
    assert t == parse(r"\patient x.(cut(x,patient) -> divided(patient))")
    assert uncurry(parse("cut(knife,cucumber)")) == (cut, [knife, cucumber])
    assert conj(parse("a"), parse("b"), parse("c")) == parse("a & b & c")
    goal = parse("connected(tomato,cucumber) & -divided(tomato) & divided(cucumber)")
    assert [p for p, _ in literals(goal)] == [True, False, True]
    assert split_implication(parse("cut(knife,cucumber) -> divided(cucumber)")) == \
        (parse("cut(knife,cucumber)"), parse("divided(cucumber)"))
    assert split_implication(parse("divided(cucumber)")) is None
    vs, b = strip_lambdas(parse(r"\y x.cut(x,y)"))
    assert vs == [y, x] and b == parse("cut(x,y)")
    assert strip_quantifiers(parse(r"all x y.P(x,y)")) == ("all", [x, y], parse("P(x,y)"))
    assert strip_quantifiers(parse("P")) == (None, [], parse("P"))
    with pytest.raises(MirrorError):
        list(literals(parse("a -> b")))
