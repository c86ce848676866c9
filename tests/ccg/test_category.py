import pytest

from reasoner.ccg import Atom, CatVar, Functor, parse_category, semantic_type
from reasoner.ccg.category import arity, innermost, unify
from reasoner.errors import ParseError
from reasoner.logic.types import E, T, parse_type
from reasoner.ccg import semantics as S


@pytest.mark.parametrize("text, canonical", [
    ("(AP\\NP)/NP", "(AP\\NP)/NP"),
    ("AP\\NP/NP", "(AP\\NP)/NP"),            # slashes associate to the left
    ("S[dcl]\\NP", "S[dcl]\\NP"),
    ("((S\\NP)/NP)/NP", "((S\\NP)/NP)/NP"),
    ("(N\\N)/(S/NP)", "(N\\N)/(S/NP)"),
    ("var\\.,var/.,var", "(var\\.,var)/.,var"),
    (" NP ", "NP"),
])
def test_parse_and_print(text, canonical):
    cat = parse_category(text)
    assert str(cat) == canonical
    assert parse_category(str(cat)) == cat
    assert hash(parse_category(str(cat))) == hash(cat)


def test_structure():
    cat = parse_category("(AP\\NP)/NP")
    assert isinstance(cat, Functor) and cat.slash == "/" and cat.arg == Atom("NP")
    assert cat.result == Functor(Atom("AP"), "\\", Atom("NP"))
    assert arity(cat) == 2 and innermost(cat) == cat.result
    assert parse_category("S[dcl,pl]").features == ("dcl", "pl")
    assert isinstance(parse_category("var"), CatVar)
    with pytest.raises(AttributeError):
        cat.slash = "\\"


@pytest.mark.parametrize("bad, column", [("(AP\\NP", 7), ("AP\\/NP", 4), ("NP)", 3), ("", 1)])
def test_malformed_category_has_position(bad, column):
    with pytest.raises(ParseError) as err:
        parse_category(bad, source="x.ccg", line=3, column=1)
    assert err.value.line == 3 and err.value.column == column
    assert "x.ccg:3:" in str(err.value)


def test_semantic_type():
    types = {"NP": E, "N": E, "AP": T}
    fresh = lambda k: S.fresh_type()  # noqa: E731
    assert semantic_type(parse_category("(AP\\NP)/NP"), types, fresh) == parse_type("<e,<e,t>>")
    assert semantic_type(parse_category("AP\\AP"), types, fresh) == parse_type("<t,t>")
    assert str(semantic_type(parse_category("N"), types, fresh)) == "e"


def test_unification_features_and_variables():
    # an argument pattern's features must be on the target; a bare pattern accepts any
    assert unify(parse_category("VP"), parse_category("VP[ing]")) == {}
    assert unify(parse_category("VP[ing]"), parse_category("VP")) is None
    assert unify(parse_category("S/NP"), parse_category("S\\NP")) is None
    s = unify(CatVar(1), parse_category("S\\NP"))
    assert s == {1: parse_category("S\\NP")}
