"""The chart's incremental type checking (reasoner.ccg.typecheck): a combination merges the
names of both sides and resolves only the names whose types still have variables (``open``)."""
from __future__ import annotations

import sys
from pathlib import Path

from reasoner.ccg import Lexicon, build_chart
from reasoner.ccg import typecheck as tc
from reasoner.logic.types import E, FunctionType, T, TypeVar

MANIAC = Path(__file__).resolve().parents[2] / "corpora" / "maniac"


def test_an_application_grounds_the_names_it_touches():
    a = TypeVar("?a")
    pred = tc.from_result(FunctionType(a, T), {"p": FunctionType(a, T)}, {})
    assert set(pred.open) == {("c", "p")}
    arg = tc.from_result(E, {"k": E}, {})
    got = tc.combine("app<", pred, arg)
    assert got.type == T and got.names == {("c", "p"): FunctionType(E, T), ("c", "k"): E}
    assert not got.open and got.vars == frozenset()


def test_a_name_at_two_ground_types_is_a_clash():
    a = TypeVar("?a")
    left = tc.from_result(FunctionType(a, T), {"k": E}, {})
    assert tc.combine("app<", left, tc.from_result(E, {"k": T}, {})) is None
    assert tc.combine("app<", left, tc.from_result(E, {"k": E}, {})).type == T


def test_a_shared_open_name_is_refined_by_the_other_side():
    a = TypeVar("?a")
    left = tc.from_result(FunctionType(a, T), {"k": a}, {})
    got = tc.combine("app<", left, tc.from_result(E, {"k": E}, {}))
    assert got.names[("c", "k")] == E and not got.open
    # an argument of the wrong type for the name's refined type clashes
    assert tc.combine("app<", left, tc.from_result(T, {"k": E}, {})) is None


def test_an_entry_used_on_both_sides_is_renamed_apart():
    a = TypeVar("?a")
    ident = tc.from_result(FunctionType(a, a), {}, {})        # \x.x, polymorphic
    got = tc.combine("comp<", ident, ident)
    assert isinstance(got.type, FunctionType) and got.type.arg == got.type.res
    assert got.vars == {got.type.arg} and got.vnames == {got.type.arg.name}
    # used at two different types on the two sides: still fine (each use has its own ?a)
    app = tc.combine("app<", ident, tc.from_result(E, {}, {}))
    assert app.type == E and tc.combine("app<", ident, tc.from_result(T, {}, {})).type == T


def _variables(t) -> set:
    got, stack = set(), [t]
    while stack:
        x = stack.pop()
        if isinstance(x, TypeVar):
            got.add(x)
        elif isinstance(x, FunctionType):
            stack += [x.arg, x.res]
    return got


def _check_infos(ch) -> int:
    checked = 0
    for it in ch.items:
        info = it.info
        if info is None:
            continue
        # open: exactly the names with variables, each with exactly its variables
        assert info.open == {k: {x.name for x in _variables(v)} for k, v in info.names.items()
                             if _variables(v)}
        used = _variables(info.type).union(*map(_variables, info.names.values()))
        assert info.vars == used and info.vnames == {x.name for x in used}
        checked += 1
    return checked


def test_chart_infos_keep_open_exactly_the_names_with_variables():
    lex = Lexicon.load(MANIAC / "seed.ccg")
    assert _check_infos(build_chart(lex, ["knife", "cut", "cucumber", "before", "spoon", "stir", "bowl"])) > 10
    # a lexicon without a signature: every name stays polymorphic (open) in every item
    sys.path.insert(0, str(MANIAC.parents[1] / "benchmarks"))
    import bench_ccg
    lex = Lexicon.from_text(bench_ccg.lexicon_text(), notation="nltk")
    assert _check_infos(build_chart(lex, bench_ccg.sentence(12))) > 10
