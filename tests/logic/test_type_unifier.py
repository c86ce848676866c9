"""The project's one type unifier (issue 24 §4): ``reasoner.logic.types.unify_types``, used by
type inference, the lexicon's entry check and the CCG chart's incremental type check."""
from reasoner.logic.types import (E, T, BasicType, FunctionType, TypeVar, parse_type,
                                  resolve_type, unify_types)


def test_unifies_and_resolves():
    bind: dict = {}
    a, b = TypeVar("a"), TypeVar("b")
    assert unify_types(FunctionType(a, b), parse_type("<e,<e,t>>"), bind)
    assert resolve_type(FunctionType(b, a), bind) == parse_type("<<e,t>,e>")
    assert unify_types(a, E, bind) and not unify_types(a, T, bind)


def test_occurs_check_and_clash():
    a = TypeVar("a")
    assert not unify_types(a, FunctionType(a, E), {})
    assert not unify_types(parse_type("<e,t>"), parse_type("<t,t>"), {})


def test_a_subtype_hierarchy_lets_basic_types_meet():
    state, loc = BasicType("s"), BasicType("lo")
    assert not unify_types(state, loc, {})
    assert unify_types(state, loc, {}, compatible=lambda x, y: {x.name, y.name} == {"s", "lo"})


def test_every_caller_uses_it():
    from reasoner.ccg import semantics, typecheck
    from reasoner.logic import infer
    assert typecheck.unify_types is unify_types and infer.unify_types is unify_types
    assert semantics.unify_types(TypeVar("q"), E, bind := {}) and bind == {"?q": E}
    # the chart's infos are logic types: a clash there is a clash here
    lex_info = typecheck.from_result(parse_type("<e,t>"), {}, {})
    assert typecheck.combine("app<", lex_info, typecheck.from_result(E, {}, {})).type == T
    assert typecheck.combine("app<", lex_info, typecheck.from_result(T, {}, {})) is None
