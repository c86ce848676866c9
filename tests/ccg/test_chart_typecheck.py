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
    assert _check_infos(build_chart(lex, ["knife", "cut", "cucumber", "before", "spoon", "stir", "bowl"],
                                    typecheck=True)) > 10
    # a lexicon without a signature: every name stays polymorphic (open) in every item
    sys.path.insert(0, str(MANIAC.parents[1] / "benchmarks"))
    import bench_ccg
    lex = Lexicon.from_text(bench_ccg.lexicon_text(), notation="nltk")
    assert _check_infos(build_chart(lex, bench_ccg.sentence(12), typecheck=True)) > 10


# ------------------------------------------------- a lexicon-wide typing: no per-item checks

def _chart_items(ch) -> list:
    """Every meaning item as (span, category, α-key, derivation count of its backs), sorted."""
    from reasoner.ccg import semantics as S
    return sorted((it.start, it.end, str(it.cat), repr(S.key(it.sem)), str(it.sem),
                   len(it.backs)) for it in ch.items)


def test_a_consistent_lexicon_needs_no_per_item_check():
    """Where one typing fits every entry (tc.consistent), the chart skips the type check of
    each combination: the same meaning items, with the same backs, as the checked chart, and
    none rejected (the benchmark's chained grammar under NLTK's rules, a weighted grammar with
    raising, composition and a unary rule, with and without pruning)."""
    from tests.ccg.test_chart_normal_form import CHAINED, CHAINED_SENTENCES
    from tests.ccg.test_parse import WEIGHTED
    chained = Lexicon.from_text(CHAINED, notation="nltk")
    weighted = Lexicon.from_text(WEIGHTED)
    cases = [(chained, s.split()) for s in CHAINED_SENTENCES]
    more = ("knife cut cucumber", "spoon cut knife before knife cut cucumber", "cucumber cut spoon")
    cases += [(weighted, s.split()) for s in more]
    for lex in (chained, weighted):
        assert tc.consistent(lex.entries, lex.unary, lex.types)
    for lex, toks in cases:
        for prune in (True, False):
            fast = build_chart(lex, toks, prune=prune)
            checked = build_chart(lex, toks, prune=prune, typecheck=True)
            assert fast.items and all(it.info is None for it in fast.items)   # (no check made)
            assert all(it.info is not None for it in checked.items)
            assert checked.rejected == fast.rejected == 0
            assert _chart_items(fast) == _chart_items(checked), " ".join(toks)


def test_an_inconsistent_lexicon_is_checked_per_item():
    """One constant at two types (``p`` a predicate and an entity): no lexicon-wide typing,
    so each combination is checked and the ill-typed one is rejected. The MANIAC seed has
    such names (``apple`` an NP and a CN): its charts are checked per item."""
    lex = Lexicon.from_text("a := S/NP : \\x.p(x)\nb := NP : p\n")
    assert not tc.consistent(lex.entries, lex.unary, lex.types)
    ch = build_chart(lex, "a b", rules=[">"])
    assert ch.rejected == 1 and ch.roots() == []
    ok = Lexicon.from_text("a := S/NP : \\x.p(x)\nb := NP : q\n")
    assert tc.consistent(ok.entries, ok.unary, ok.types)
    assert [str(r.sem) for r in build_chart(ok, "a b", rules=[">"]).roots()] == ["p(q)"]
    seed = Lexicon.load(MANIAC / "seed.ccg")
    assert not tc.consistent(seed.entries, seed.unary, seed.types)
    assert all(it.info is not None for it in build_chart(seed, ["knife", "cut", "cucumber"]).items)


def test_consistency_covers_category_variables_and_unary_rules():
    # a category variable (coordination) is polymorphic: checked per item
    conj = Lexicon.from_text("and := (var\\var)/var : \\p q.(p & q)\nx := S : x\n")
    assert not tc.consistent(conj.entries, conj.unary, conj.types)
    # a unary rule's meaning using a constant at another type than an entry does
    text = "type N : e\ntype NP : e\nunary N => NP : \\x.f(x)\na := NP : f\nb := N : b\n"
    clash = Lexicon.from_text(text)
    assert not tc.consistent(clash.entries, clash.unary, clash.types)
    assert tc.consistent(clash.entries[1:], clash.unary, clash.types)
    # an entry a generator makes for an unknown word is not covered: that chart is checked
    gen = Lexicon.from_text("type NP : e\ntype S : t\ngenerator /obj_.*/ := NP : <token>\n"
                            "p := S\\NP : \\x.p(x)\n")
    ch = build_chart(gen, ["obj_1", "p"])
    assert [str(r.sem) for r in ch.roots()] == ["p(obj_1)"]
    assert all(it.info is not None for it in ch.items)
