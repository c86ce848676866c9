"""Differential test against nltk.ccg on the lexicons and sentences of NLTK's own doctests:
for the same rule set, our set of meanings (α-equivalence) equals NLTK's; for lexicons
without semantics, our set of derivation trees (categories, modulo rule names) equals NLTK's.

NLTK's category unification compares a slash's modes but not its direction, so ``S/NP``
unifies with ``S\\NP`` there; one doctest sentence (the Spanish one) gets extra derivations
from that. The equality test runs NLTK with the direction compared too (one method patched);
a second test checks, against NLTK as shipped, that ours are a subset."""
from __future__ import annotations

import pytest

nltk = pytest.importorskip("nltk")

from reasoner import logic  # noqa: E402
from reasoner.ccg import Lexicon, build_chart, derivations, parse  # noqa: E402
from reasoner.ccg import semantics as S  # noqa: E402
from reasoner.ccg.pccg import parses as chart_parses  # noqa: E402

from .nltk_cases import doctest_path, nltk_clean, nltk_text, our_rules, record  # noqa: E402

DOCTESTS = ["ccg.doctest", "ccg_semantics.doctest"]
CASES = [c for name in DOCTESTS for c in record(name)]


def _nltk_tree_key(t):
    lab = t.label()
    if isinstance(lab, tuple) and lab[1] == "Leaf":
        return ("lex", nltk_clean(str(lab[0].categ())))
    return (nltk_clean(str(lab[0].categ())), tuple(_nltk_tree_key(c) for c in t))


def _our_tree_key(d):
    if d.rule == "lex":
        return ("lex", nltk_text(d.category))
    return (nltk_text(d.category), tuple(_our_tree_key(c) for c in d.children))


def test_doctests_found():
    for name in DOCTESTS:
        assert doctest_path(name) is not None, f"nltk ships {name}"
    assert len(CASES) >= 15
    assert any(c.semantics for c in CASES) and any(not c.semantics for c in CASES)
    # 'that is the dough ... without cooking' has no parse without substitution (as in NLTK)
    assert sum(1 for c in CASES if c.tokens[-1] == "cooking") == 2



def _params():
    out = []
    for c in CASES:  # the two long 'persuade' sentences enumerate thousands of NLTK trees
        marks = [pytest.mark.slow] if "persuade" in c.tokens else []
        out.append(pytest.param(c, marks=marks, id=f"{c.doctest}:{' '.join(c.tokens)}"))
    return out


PARAMS = _params()


@pytest.fixture
def nltk_direction_checked(monkeypatch):
    from nltk.ccg import api
    shipped = api.Direction.can_unify

    def can_unify(self, other):
        if self.dir() != other.dir():
            return None
        return shipped(self, other)

    monkeypatch.setattr(api.Direction, "can_unify", can_unify)


def _ours_and_theirs(case):
    from nltk.ccg import chart, lexicon
    nlex = lexicon.fromstring(case.lexicon, case.semantics)
    ntrees = list(chart.CCGChartParser(nlex, list(case.nltk_rules), max_time=None).parse(list(case.tokens)))
    ours = Lexicon.from_text(case.lexicon, notation="nltk")
    rules = our_rules(case.nltk_rules)
    if case.semantics:
        theirs = {S.key(S.normalize(logic.parse(str(t.label()[0].semantics())))) for t in ntrees}
        mine = {S.key(p.semantics) for p in parse(ours, case.tokens, k=None, rules=rules)}
    else:
        ch = build_chart(ours, case.tokens, rules=rules)
        mine = {_our_tree_key(d) for r in ch.roots() for d in derivations(ch, r, limit=100_000)}
        theirs = {_nltk_tree_key(t) for t in ntrees}
        assert bool(chart_parses(ch)) == bool(mine)
    return mine, theirs


@pytest.mark.parametrize("case", PARAMS)
def test_same_parses_as_nltk(case, nltk_direction_checked):
    mine, theirs = _ours_and_theirs(case)
    assert mine == theirs


@pytest.mark.parametrize("case", PARAMS)
def test_subset_of_nltk_as_shipped(case):
    mine, theirs = _ours_and_theirs(case)
    assert mine <= theirs
