"""NLTK users' habits (issue 25): nltk.sem.logic Expressions are accepted by parse/normalize,
and NLTK's word operators (and, or, not, implies, iff) get a hint naming the symbol to write.

The word operators are not accepted as operators: they are names in this notation (``not(x)``
applies a constant ``not``; the seed lexicon's generators make constants of words such as "and"),
so reading ``not (x)`` as a negation would change what existing text means."""
import pytest

from reasoner.errors import ParseError
from reasoner.logic import normalize, parse

nltk_logic = pytest.importorskip("nltk.sem.logic", reason="nltk is not installed")


def test_parse_and_normalize_take_an_nltk_expression():
    e = nltk_logic.Expression.fromstring(r"(\x.(dog(x) and not cat(x)))(fido)")
    assert parse(e) == parse(str(e))
    assert str(normalize(e)) == "dog(fido) & -cat(fido)"
    binders = nltk_logic.Expression.fromstring(r"\x y.(P(x) -> all z.Q(z,y))")
    assert parse(binders) == parse(r"\x y.(P(x) -> all z.Q(z,y))")
    with pytest.raises(TypeError, match="needs a str"):
        parse(42)
    with pytest.raises(TypeError, match=r"parse\(text\) makes one"):
        normalize("dog(fido)")


@pytest.mark.parametrize("text, word, symbol", [
    ("dog(x) and cat(x)", "and", "&"), ("p or q", "or", "|"), ("not dog(x)", "not", "-"),
    ("p implies q", "implies", "->"), ("p iff q", "iff", "<->")])
def test_word_operators_get_a_hint(text, word, symbol):
    for scope in ("nltk", "wide"):
        with pytest.raises(ParseError) as info:
            parse(text, scope=scope)
        assert f"NLTK's word operators are symbols here: write {word!r} as {symbol!r}" in str(info.value)


def test_names_that_look_like_word_operators_still_parse():
    assert str(parse("not(x) & and(p,q)")) == "not(x) & and(p,q)"
    with pytest.raises(ParseError) as info:
        parse("android & f(")   # no hint for a name that merely starts with a word operator
    assert "word operators" not in str(info.value)
