"""A query naming a predicate the domain and the episode never mention, or with another number of
arguments, is refused with did-you-mean instead of answering 'no' (issue 23, F item 15)."""
from __future__ import annotations

from pathlib import Path

import pytest

from reasoner import Mind
from reasoner.errors import ParseError, ReasoningError

STREAM = Path(__file__).parents[2] / "corpora" / "sequences" / "sandwich_stack.txt"


@pytest.fixture(scope="module")
def mind():
    m = Mind()
    m.observe(STREAM)
    return m


def test_a_misspelt_predicate_is_refused(mind):
    for query in ("divded(x)", "exists x. divded(x)"):
        with pytest.raises(ReasoningError, match=r"query predicate 'divded' \(divded\(X\)\) is mentioned nowhere "
                                                 r"in the domain or the episode, so it can never hold; did you mean "
                                                 r"divided\? \(known: .*holding.*\)"):
            mind.query(query)


def test_a_wrong_arity_is_refused(mind):
    with pytest.raises(ReasoningError, match=r"query divided\(X,Y\): divided takes 1 argument in the domain, not 2"):
        mind.query("divided(x,y)")


def test_a_syntax_error_names_the_query(mind):
    with pytest.raises(ParseError, match=r"^<query>:1:10: unexpected end of input"):
        mind.query("divided(x")


def test_known_predicates_still_answer(mind):
    assert mind.query("divided(x)").holds
    assert not mind.query("holding(left_hand,x)").holds          # known, just false at the end
    assert mind.episode.world.holds("exists x. divided(x)") == [{}]
