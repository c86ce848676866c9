"""``reasoner.logic.constant_names`` / ``constant_counts``: the one home for counting constants
(issue 24 §4: spf's own copy found nothing under quantifiers, implications and ``=``)."""
from collections import Counter

from reasoner import logic
from reasoner.logic import Const, Eq


def test_constants_under_quantifiers_implications_and_equality():
    assert logic.constant_names(logic.parse("all x.(dog(x) -> barks(x))")) == ["dog", "barks"]
    assert logic.constant_counts(Eq(Const("a"), Const("b"))) == Counter({"a": 1, "b": 1})
    term = logic.parse(r"\x.(foo(x,bar) & -(baz = qux) | exists y.(zz(y) <-> foo(y,y)))")
    assert logic.constant_names(term) == ["foo", "bar", "baz", "qux", "zz", "foo"]
    assert logic.constant_counts(term)["foo"] == 2
    assert logic.constant_names(logic.parse("x")) == []


def test_the_learner_and_geoquery_adapter_use_the_logic_counts():
    from reasoner.ccg import cooccurrence, factored, online
    from reasoner.spf import errors_kinds, templates
    for module in (cooccurrence, errors_kinds, templates, online):
        assert module.constant_counts is logic.constant_counts
    assert factored.constant_names is logic.constant_names
