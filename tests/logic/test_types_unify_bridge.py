"""Types and inference, pattern matching / inverse-λ, the sympy bridge and the CLI."""
import json

import pytest

from reasoner.errors import LogicTypeError, ParseError, UnificationError
from reasoner.logic import (E, T, FunctionType, Signature, TypeVar, Var, alpha_equivalent, app,
                            equivalent, infer_types, match, normalize, parse, parse_type,
                            simplify, solve_argument, solve_function, unify_pattern, well_typed)

SIG = Signature({"cut": "<e,<e,t>>", "divided": "e -> t", "connected": "<e,<e,t>>"})


def test_type_syntax():
    assert parse_type("<e,<e,t>>") == parse_type("e -> e -> t") == FunctionType(E, FunctionType(E, T))
    assert str(parse_type("(e -> t) -> t")) == "<<e,t>,t>"
    assert parse_type("<<e,t>,t>").arrow() == "(e -> t) -> t"
    assert isinstance(parse_type("?a"), TypeVar)
    with pytest.raises(ParseError) as info:
        parse_type("<e,t")
    assert info.value.column == 5


def test_inference_with_signature():
    r = infer_types(parse(r"\y x.(cut(x,y) -> divided(y))"), SIG)
    assert r.type == parse_type("<e,<e,t>>")
    r = infer_types(parse("cut(knife,cucumber) -> divided(cucumber)"), SIG)
    assert r.type == T and r.constants["knife"] == E and r.constants["cucumber"] == E


def test_inference_of_unknown_constants():
    r = infer_types(parse(r"moved(cup) & on_top(cup,bowl)"))
    assert r.type == T
    cup, bowl = r.constants["cup"], r.constants["bowl"]
    assert isinstance(cup, TypeVar) and isinstance(bowl, TypeVar) and cup != bowl
    assert r.constants["moved"] == FunctionType(cup, T)
    assert r.constants["on_top"] == FunctionType(cup, FunctionType(bowl, T))
    r = infer_types(parse(r"\P Q.exists x.(P(x) & Q(x))"))
    assert str(r.type) == "<<?a,t>,<<?a,t>,t>>"
    assert infer_types(parse(r"\f g.before(f,g)"), {"before": "<t,<t,t>>"}).type == \
        parse_type("<t,<t,t>>")


@pytest.mark.parametrize("text, words", [
    (r"cut(knife)(\x.divided(x))", ["cut(knife)", "<e,t>", "must have type e"]),
    (r"divided(cucumber) & cut(knife)", ["cut(knife)", "'&'", "<e,t>"]),
    (r"-cut(knife)", ["negat", "<e,t>"]),
    (r"\x.x(x)", ["infinite"]),
    (r"divided(cucumber) = cucumber", ["'='", "t", "e"]),
])
def test_type_errors_name_subterm_and_types(text, words):
    with pytest.raises(LogicTypeError) as info:
        infer_types(parse(text), SIG)
    for w in words:
        assert w in info.value.message
    assert not well_typed(parse(text), SIG)


def test_expected_type():
    with pytest.raises(LogicTypeError):
        infer_types(parse("divided(cucumber)"), SIG, expect="e")


def test_match_pattern_fragment():
    sol = match(parse(r"\x.M(x) & Q"), parse(r"\y.cut(y,knife) & Q"), ["M"])
    assert alpha_equivalent(sol[Var("M")], parse(r"\v.cut(v,knife)"))
    sol = match(parse(r"\x y.M(y,x)"), parse(r"\a b.cut(a,b)"), ["M"])
    assert alpha_equivalent(sol[Var("M")], parse(r"\q p.cut(p,q)"))
    assert match(parse(r"\x.M"), parse(r"\a.cut(a,b)"), ["M"]) is None  # x would escape
    assert match(parse("f(M,M)"), parse("f(a,b)"), ["M"]) is None
    assert match(parse("f(M,N)"), parse("f(a,b)"), ["M", "N"]) == {Var("M"): parse("a"), Var("N"): parse("b")}
    with pytest.raises(UnificationError):
        match(parse("M(knife)"), parse("cut(knife,cucumber)"), ["M"])
    with pytest.raises(UnificationError):
        unify_pattern(parse("f(M)"), parse("f(b)"), ["N"])


def test_unify_pattern_either_side():
    sol = unify_pattern(parse("divided(cucumber)"), parse("M(cucumber)"), ["M"], ground_args="abstract")
    assert alpha_equivalent(sol[Var("M")], parse(r"\v.divided(v)"))


def test_inverse_lambda_function():
    h = parse("cut(knife,cucumber) -> divided(cucumber)")
    fs = solve_function(h, parse("cucumber"))
    assert any(alpha_equivalent(f, parse(r"\v.(cut(knife,v) -> divided(v))")) for f in fs)
    fs = solve_function(h, parse(r"\x.(cut(x,cucumber) -> divided(cucumber))"))
    assert any(alpha_equivalent(f, parse(r"\v.v(knife)")) for f in fs)
    for f in fs:
        assert alpha_equivalent(normalize(app(f, parse(r"\x.(cut(x,cucumber) -> divided(cucumber))"))), h)


def test_inverse_lambda_argument():
    h = parse("cut(knife,cucumber) -> divided(cucumber)")
    assert solve_argument(h, parse(r"(\y x.(cut(x,y) -> divided(y)))(cucumber)")) == parse("knife")
    g = solve_argument(h, parse(r"\P.P(knife)"))
    assert alpha_equivalent(g, parse(r"\v.(cut(v,cucumber) -> divided(cucumber))"))
    assert solve_argument(h, parse(r"\x.(cut(knife,x) -> divided(knife))")) is None


def test_equivalent_and_simplify():
    assert equivalent(parse("a -> b"), parse("-a | b"))
    assert equivalent(parse("moved(cup) & on_top(cup,bowl)"), parse("on_top(cup,bowl) & moved(cup)"))
    assert not equivalent(parse("a & b"), parse("a | b"))
    assert equivalent(parse(r"\x.(P(x) & Q(x))"), parse(r"\y.(Q(y) & P(y))"))
    assert equivalent(parse(r"(exists x.P(x)) & Q"), parse(r"Q & exists y.P(y)"))
    assert equivalent(parse(r"(\x.divided(x))(c)"), parse("divided(c)"))
    s = simplify(parse("(divided(c) & moved(a)) | (divided(c) & -moved(a))"))
    assert s == parse("divided(c)")
    assert equivalent(simplify(parse("-(-a | -b) -> c")), parse("-a | -b | c"))


def test_cli(capsys):
    from reasoner.cli import main
    assert main(["normalize", r"(\y x.(cut(x,y) -> divided(y)))(cucumber,knife)"]) == 0
    assert capsys.readouterr().out.strip() == "cut(knife,cucumber) -> divided(cucumber)"
    assert main(["normalize", "--json", r"(\x.moved(x))(cup)"]) == 0
    assert json.loads(capsys.readouterr().out)["normal_form"] == "moved(cup)"
    assert main(["type", r"\y x.cut(x,y)", "--signature", "cut:<e,<e,t>>"]) == 0
    assert capsys.readouterr().out.splitlines()[0].endswith(": <e,<e,t>>")
    assert main(["normalize", "cut(knife"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "1:10" in captured.err
    assert main(["type", "--signature", "cut:<e,<e,t>>", "--", r"-cut(knife)"]) == 2


def test_deep_terms_type_without_recursion():
    n = 10_000
    chain = parse(r"(\x.ff(x))(" * n + "obj" + ")" * n)
    assert infer_types(chain, {"ff": "e -> e"}).type == E
    with pytest.raises(LogicTypeError) as info:
        infer_types(parse("ff(" * n + "obj" + ")" * n + " & moved(obj)"), {"ff": "e -> e", "obj": "e"})
    assert len(info.value.message) < 1000  # huge subterms are abbreviated


def test_subtype_hierarchy():
    sig = {"loc": "<lo,<lo,t>>", "texas": "s", "city": "<c,t>"}
    hierarchy = {"s": "lo", "c": "lo", "lo": "e"}
    assert str(parse_type("<lo,<lo,t>>")) == "<lo,<lo,t>>"
    assert infer_types(parse("loc(texas,x)"), sig, subtypes=hierarchy).type == T
    with pytest.raises(LogicTypeError):
        infer_types(parse("loc(texas,x)"), sig)  # without the hierarchy s is not lo
    with pytest.raises(LogicTypeError):
        infer_types(parse("city(texas)"), sig, subtypes=hierarchy)  # siblings do not agree
