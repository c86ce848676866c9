"""The beam chart's memos: each combination of two meanings is made once per chart (skipped
items share their neighbour's meaning objects), with the same chart as without the memo."""
from __future__ import annotations

from collections import Counter

from reasoner.ccg import Lexicon, build_chart
from reasoner.ccg import chart as chart_mod
from reasoner.ccg import semantics as sem
from reasoner.ccg.beam import ChartPolicy

from .test_parse import WEIGHTED

SENTENCE = ("knife", "cut", "cucumber", "before", "spoon", "cut", "knife")


def _listing(ch) -> list:
    return [(span, [(str(it.cat), str(it.sem), round(it.score, 9), it.backs[0].rule)
                    for it in cell.values()])
            for span, cell in sorted(ch.cells.items())]


def test_a_pair_of_meanings_is_combined_once_per_beam_chart(monkeypatch):
    lex = Lexicon.from_text(WEIGHTED)
    policy = ChartPolicy(beam=20, skip=True)
    plain = build_chart(lex, SENTENCE, policy=policy, weights={"SKIP": -0.5})

    calls: Counter = Counter()
    real = sem.combine

    def counting(op, left, right, avoid=None, cache=None):
        calls[(op, id(left), id(right))] += 1
        return real(op, left, right, avoid, cache)

    monkeypatch.setattr(chart_mod.sem, "combine", counting)
    counted = build_chart(lex, SENTENCE, policy=policy, weights={"SKIP": -0.5})
    monkeypatch.undo()
    assert calls and max(calls.values()) == 1     # (without the memo: up to once per skip level)
    assert _listing(counted) == _listing(plain)


def test_the_memo_is_per_chart_and_keeps_ill_formed_combinations_out(monkeypatch):
    lex = Lexicon.from_text(WEIGHTED)
    policy = ChartPolicy(beam=20, skip=True)
    first = build_chart(lex, SENTENCE, policy=policy)

    def failing(op, left, right, avoid=None, cache=None):
        raise ValueError("ill-formed")

    monkeypatch.setattr(chart_mod.sem, "combine", failing)
    broken = build_chart(lex, SENTENCE, policy=policy)   # nothing remembered from `first`
    assert all(it.backs[0].rule in ("lex", "skip") or len(it.backs[0].children) == 1
               for cell in broken.cells.values() for it in cell.values())
    assert any(len(it.backs[0].children) == 2 for cell in first.cells.values()
               for it in cell.values())


def test_equal_meanings_share_one_object_and_a_rule_is_applied_once_per_meaning(monkeypatch):
    lex = Lexicon.from_text(WEIGHTED)      # its unary rule N => NP has no meaning: identity
    from reasoner.ccg.beam import TYPE_SHIFTS
    policy = ChartPolicy(beam=20, skip=True, unary=tuple(TYPE_SHIFTS.values()))
    plain = build_chart(lex, SENTENCE, policy=policy)

    calls: Counter = Counter()
    real = sem.apply_unary

    def counting(fn, term):
        calls[(id(fn), id(term))] += 1
        return real(fn, term)

    monkeypatch.setattr(chart_mod.sem, "apply_unary", counting)
    ch = build_chart(lex, SENTENCE, policy=policy)
    monkeypatch.undo()
    assert calls and max(calls.values()) == 1
    assert _listing(ch) == _listing(plain)
    objects: dict = {}
    for cell in ch.cells.values():
        for it in cell.values():
            objects.setdefault(it.sem, set()).add(id(it.sem))
    assert len(objects) > 1 and all(len(ids) == 1 for ids in objects.values())


def test_equal_categories_from_distinct_objects_make_one_item():
    """The beam chart tells (category, meaning) pairs by the ids of shared objects: an entry of
    the sentence's extra lexicon whose category and meaning equal, as values, a lexicon entry's
    (separate objects) merges with it into one item keeping the better score, and every item's
    category is the interned object."""
    from reasoner.ccg.category import parse_category
    from reasoner.ccg.combinators import intern
    from reasoner.ccg.lexicon import LexicalEntry
    from reasoner.logic import Const

    lex = Lexicon.from_text(WEIGHTED)
    mine = lex.phrase(("knife",))[0]
    twin = LexicalEntry("knife", parse_category("N"), Const("knife"), provenance="twin")
    assert twin.category == mine.category and twin.category is not mine.category
    extra = Lexicon(entries=(twin,), rules=lex.rules)
    policy = ChartPolicy(beam=20, skip=True)
    for w_twin in (5.0, -5.0):
        ch = build_chart(lex, SENTENCE, policy=policy, extra=extra,
                         weights={mine: 0.2, twin: w_twin, "SKIP": -0.5})
        first = [it for it in ch.cells[(0, 1)].values() if str(it.cat) == "N"]
        assert len(first) == 1
        assert first[0].score == max(0.2, w_twin)
        assert first[0].backs[0].entry is (twin if w_twin > 0.2 else mine)
        for cell in ch.cells.values():
            for it in cell.values():
                assert it.cat is intern(it.cat)
                assert it.key == (it.cat, it.sem)


def test_constrained_beam_chart_counts_constants_as_the_sum_of_the_parts():
    """With a target, an item survives only while each constant occurs in its derivation's
    entries no more often than in the target (the counts are packed in one int per item)."""
    from collections import Counter

    from reasoner.ccg.beam import _best_backs
    from reasoner.logic import constant_counts
    from reasoner.logic import parse as parse_term

    lex = Lexicon.from_text(WEIGHTED)
    target = parse_term("before(cut(knife,cucumber) -> divided(cucumber), cut(spoon,knife))")
    limit = constant_counts(target)
    assert limit["knife"] == 2 and limit["cut"] == 2
    ch = build_chart(lex, SENTENCE, policy=ChartPolicy(beam=50, skip=True, target=target))
    tight = build_chart(lex, SENTENCE, policy=ChartPolicy(
        beam=50, skip=True, target=parse_term("cut(knife,cucumber)")))
    for chart, lim in ((ch, limit), (tight, Counter({"cut": 1, "knife": 1, "cucumber": 1}))):
        spans = 0
        for cell in chart.cells.values():
            for it in cell.values():
                used: Counter = Counter()     # every lexical leaf of the derivation
                for b in _best_backs(it):
                    if b.rule == "lex":
                        used.update(constant_counts(b.entry.semantics))
                assert all(used[c] <= lim.get(c, 0) for c in used), (str(it.sem), used)
                spans += 1
        assert spans
    full = [str(it.sem) for it in ch.cell(0, len(SENTENCE)) if not it.features()["SKIP"]]
    assert full                                    # both knives and both cuts fit the target
    assert not [it for it in tight.cell(0, len(SENTENCE)) if not it.features()["SKIP"]]
