"""The chart's incremental type checking (reasoner.ccg.typecheck): a combination merges the
names of both sides and resolves only the names whose types still have variables (``open``)."""
from __future__ import annotations

from pathlib import Path

from reasoner.ccg import Lexicon, build_chart
from reasoner.ccg import typecheck as tc
from reasoner.logic.types import E, T, FunctionType, TypeVar

MANIAC = Path(__file__).resolve().parents[2] / "corpora" / "maniac"


def _has_var(t) -> bool:
    stack = [t]
    while stack:
        x = stack.pop()
        if isinstance(x, TypeVar):
            return True
        if isinstance(x, FunctionType):
            stack += [x.arg, x.res]
    return False


def test_an_application_grounds_the_names_it_touches():
    a = TypeVar("?a")
    pred = tc.from_result(FunctionType(a, T), {"p": FunctionType(a, T)}, {})
    assert pred.open == {("c", "p")}
    arg = tc.from_result(E, {"k": E}, {})
    got = tc.combine("app<", pred, arg)
    assert got.type == T and got.names == {("c", "p"): FunctionType(E, T), ("c", "k"): E}
    assert got.open == frozenset() and got.vars == frozenset()


def test_a_name_at_two_ground_types_is_a_clash():
    a = TypeVar("?a")
    left = tc.from_result(FunctionType(a, T), {"k": E}, {})
    assert tc.combine("app<", left, tc.from_result(E, {"k": T}, {})) is None
    assert tc.combine("app<", left, tc.from_result(E, {"k": E}, {})).type == T


def test_a_shared_open_name_is_refined_by_the_other_side():
    a = TypeVar("?a")
    left = tc.from_result(FunctionType(a, T), {"k": a}, {})
    got = tc.combine("app<", left, tc.from_result(E, {"k": E}, {}))
    assert got.names[("c", "k")] == E and got.open == frozenset()
    # an argument of the wrong type for the name's refined type clashes
    assert tc.combine("app<", left, tc.from_result(T, {"k": E}, {})) is None


def test_an_entry_used_on_both_sides_is_renamed_apart():
    a = TypeVar("?a")
    ident = tc.from_result(FunctionType(a, a), {}, {})        # \x.x, polymorphic
    got = tc.combine("comp<", ident, ident)
    assert isinstance(got.type, FunctionType) and got.type.arg == got.type.res
    assert got.vars == {got.type.arg}
    # used at two different types on the two sides: still fine (each use has its own ?a)
    app = tc.combine("app<", ident, tc.from_result(E, {}, {}))
    assert app.type == E and tc.combine("app<", ident, tc.from_result(T, {}, {})).type == T


def test_chart_infos_keep_open_exactly_the_names_with_variables():
    lex = Lexicon.load(MANIAC / "seed.ccg")
    ch = build_chart(lex, "knife cut cucumber before spoon stir bowl".split())
    checked = 0
    for it in ch.items:
        info = it.info
        if info is None:
            continue
        assert info.open == {k for k, v in info.names.items() if _has_var(v)}
        for v in list(info.names.values()) + [info.type]:   # vars: a superset of those in use
            stack = [v]
            while stack:
                x = stack.pop()
                if isinstance(x, TypeVar):
                    assert x in info.vars
                elif isinstance(x, FunctionType):
                    stack += [x.arg, x.res]
        checked += 1
    assert checked > 10
