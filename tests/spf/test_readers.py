"""SPF readers on small inline examples written for these tests."""
import pytest

from reasoner.errors import LogicTypeError, ParseError
from reasoner.logic import And, App, BasicType, Const, Lam, Not, infer_types, parse_type
from reasoner.spf import (TypeHierarchy, check_types, decode_constant, encode_constant,
                          parse_spf_type, read_examples, read_lexicon, read_logical_form,
                          read_ontology, same_meaning, write_logical_form)

TYPES = """(
(i e)   // numbers
(n e)
(lo e)
(s lo)  // state
(c lo)
(r lo)
)"""


@pytest.fixture(scope="module")
def h():
    return TypeHierarchy.parse(TYPES)


def test_hierarchy(h):
    assert h.ancestors("s") == ("s", "lo", "e")
    assert h.is_subtype("c", "e") and not h.is_subtype("e", "c")
    assert h.compatible("lo", "s") and not h.compatible("s", "c")
    with pytest.raises(ParseError):
        TypeHierarchy.parse("(\n(s lo\n)")


def test_type_strings(h):
    ty = parse_spf_type("<lo,<lo,t>>", h)
    assert str(ty) == "<lo,<lo,t>>"
    with pytest.raises(ParseError, match="not in the type hierarchy"):
        parse_spf_type("<zz,t>", h)


def test_constant_names_round_trip():
    for name, ty in [("loc", "<lo,<lo,t>>"), (">", "<i,<i,t>>"), ("winston-salem", "n"),
                     ("0", "i"), ("argmax", "<<e,t>,<<e,i>,e>>")]:
        enc = encode_constant(name, parse_spf_type(ty))
        back = decode_constant(enc)
        assert back[0] == name and str(back[1]) == ty


def test_logical_form_structure(h):
    t = read_logical_form("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 ohio:s)"
                          " (not:<t,t> (major:<lo,t> $0))))", h)
    assert isinstance(t, Lam) and isinstance(t.body, And) and isinstance(t.body.right.right, Not)
    assert isinstance(t.body.left, App)
    text = write_logical_form(t)
    assert same_meaning(read_logical_form(text, h), t)
    assert str(check_types(t, h)) == "<r,t>"   # the variable meets r (river) first


def test_conjunct_order_and_alpha(h):
    a = read_logical_form("(count:<<e,t>,i> (lambda $0:e (and:<t*,t> (river:<r,t> $0) "
                          "(loc:<lo,<lo,t>> $0 ohio:s))))", h)
    b = read_logical_form("(count:<<e,t>,i> (lambda $5:e (and:<t*,t> (loc:<lo,<lo,t>> $5 ohio:s)"
                          " (river:<r,t> $5))))", h)
    c = read_logical_form("(count:<<e,t>,i> (lambda $0:e (and:<t*,t> (river:<r,t> $0) "
                          "(loc:<lo,<lo,t>> $0 iowa:s))))", h)
    assert same_meaning(a, b) and not same_meaning(a, c)


def test_overloaded_constants_stay_distinct(h):
    a = read_logical_form("(population:<lo,i> ohio:s)", h)
    b = read_logical_form("(population:<lo,i> ohio:n)", h)
    assert not same_meaning(a, b)


def test_subtypes_in_inference(h):
    ok = read_logical_form("(lambda $0:e (and:<t*,t> (state:<s,t> $0) (loc:<lo,<lo,t>> $0 x:s)))", h)
    assert str(check_types(ok, h)) == "<s,t>"
    bad = read_logical_form("(state:<s,t> dallas:c)", h)
    with pytest.raises(LogicTypeError):
        check_types(bad, h)
    # the optional subtypes argument of reasoner.logic.infer_types, used directly
    sig = {"f": parse_type("<e,t>")}
    a_s = {"a": BasicType("s")}
    assert str(infer_types(App(Const("f"), Const("a")), {**sig, **a_s},
                           subtypes={"s": "lo", "lo": "e"}).type) == "t"
    with pytest.raises(LogicTypeError):            # no hierarchy: s and e do not meet
        infer_types(App(Const("f"), Const("a")), {**sig, **a_s})


@pytest.mark.parametrize("text,why", [
    ("(state:<s,t> ohio:s", "unbalanced"),
    ("(state:<s,t> ohio)", "untyped constant 'ohio'"),
    ("(state:<q,t> ohio:s)", "not in the type hierarchy"),
    ("(lambda $0:e (state:<s,t> $1))", "unbound variable"),
])
def test_malformed_logical_forms(h, text, why):
    with pytest.raises(ParseError, match=why):
        read_logical_form(text, h, source="f.ccg", line=7)


def test_examples_skip_malformed_with_location(h):
    text = ("rivers in ohio\n(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 ohio:s)))\n\n"
            "bad one\n(state:<s,t> ohio\n\n"
            "untyped\n(state:<s,t> ohio)\n\n"
            "Population of Ohio\n(population:<lo,i> ohio:s)\n")
    r = read_examples(text, h, source="mini.ccg")
    assert [" ".join(e.tokens) for e in r.items] == ["rivers in ohio", "population of ohio"]
    assert r.skipped == 2
    assert [str(p).split(": ")[0] for p in r.problems] == ["mini.ccg:5", "mini.ccg:8"]
    assert r.items[1].location == "mini.ccg:10" and r.items[1].id == "mini.ccg:10"


def test_lexicon_multiword_and_errors(h):
    text = ("// nouns\nrivers :- N : river:<r,t>\n"
            "the buckeye state :- NP : ohio:s\n"
            "in :- PP/NP : (lambda $0:e (lambda $1:e (loc:<lo,<lo,t>> $1 $0)))\n"
            "broken :- NP : (ohio:s\n"
            "wrong :- N : (state:<s,t> dallas:c)\n")
    r = read_lexicon(text, h, source="mini.lex")
    assert [e.word for e in r.items] == ["rivers", "the buckeye state", "in"]
    assert str(r.items[2].category) == "PP/NP"
    assert [p.line for p in r.problems] == [5, 6]


def test_ontology(h):
    o = read_ontology("(\nstate:<s,t>\npopulation:<lo,i>\npopulation:<lo,<i,t>>\n)", h)
    assert len(o) == 3
    with pytest.raises(ParseError):
        read_ontology("(\nstate <s,t>\n)", h)
