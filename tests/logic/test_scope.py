"""Wide binder scope (``parse(text, scope="wide")``): the notation of lexicon files, axioms and
goals, where a binder's body extends as far right as possible; and printing that reads back the
same under both scopes."""
import pytest
from hypothesis import given, settings

from reasoner.logic import All, Imp, Lam, parse

from .test_properties import terms


@pytest.mark.parametrize("text, wide", [
    (r"\y.\x.cut(x,y) -> divided(y)", r"\y x.(cut(x,y) -> divided(y))"),
    (r"all y.(tomato(y) & cut(knife,y)) -> divided(y)", r"all y.(tomato(y) & cut(knife,y) -> divided(y))"),
    (r"\x.P(x) & Q", r"\x.(P(x) & Q)"),
    (r"exists x.P(x) | Q(x)", r"exists x.(P(x) | Q(x))"),
    (r"-\x.f(x) & g", r"-\x.(f(x) & g)"),
    (r"(\x.f(x))(a) & b", r"(\x.f(x))(a) & b"),
    (r"λy.λx.cut(x,y) → divided(y)", r"\y x.(cut(x,y) -> divided(y))"),
])
def test_wide_scope_reading(text, wide):
    assert str(parse(text, scope="wide")) == wide


def test_nltk_scope_is_the_default():
    t = parse(r"\y.\x.cut(x,y) -> divided(y)")
    assert type(t) is Imp and type(t.left) is Lam
    t = parse(r"all x.P(x) -> Q(x)", scope="wide")
    assert type(t) is All and type(t.body) is Imp
    with pytest.raises(ValueError):
        parse("a", scope="narrowest")


@pytest.mark.parametrize("text", [r"-\x.f(x) & g", r"(a & \x.f(x)) -> c", r"(\x.P(x)) & Q",
                                  r"-(exists x.P(x)) | Q(x)", r"a & (all x.P(x)) & b"])
def test_printing_reads_back_under_both_scopes(text):
    t = parse(text)
    assert parse(str(t)) == t and parse(str(t), scope="wide") == t
    assert parse(t.unicode(), scope="wide") == t


@settings(max_examples=150, deadline=None)
@given(terms())
def test_printed_terms_read_back_with_wide_scope(t):
    assert parse(str(t), scope="wide") == t
