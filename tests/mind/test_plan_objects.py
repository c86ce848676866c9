"""Mind.plan checks the goal's objects as mirror plan and the REPL do (issue 23, F item 7):
one home, reasoner.axioms.diagnose.check_plan_objects."""
from __future__ import annotations

import warnings

import pytest

from reasoner import Mind
from reasoner.axioms.domain import ReasoningWarning
from reasoner.errors import ReasoningError


@pytest.fixture(scope="module")
def mind():
    return Mind()


def test_a_misspelt_goal_object_is_refused(mind):
    with pytest.raises(ReasoningError, match=r"the goal names an object the lexicon does not know: tomatoo "
                                             r"\(did you mean tomato\?\); declare an object that is present "
                                             r"with objects=\[\.\.\.\]"):
        mind.plan("divided(tomatoo)", objects=["knife", "tomato"])


def test_an_unknown_declared_object_is_planned_with_a_warning(mind):
    with pytest.warns(ReasoningWarning, match=r"object 'knif' \(objects\) is not in the lexicon; planned as a "
                                              r"plain object; did you mean knife\?"):
        outcome = mind.plan("divided(tomato)", objects=["knif", "tomato"])
    assert str(outcome.plan.commands[-1]) == "Cut(knif, tomato)"


def test_known_and_declared_objects_plan_silently(mind):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert mind.plan("divided(tomato)", objects=["knife"]).plan.commands      # tomato: the lexicon's
        assert mind.plan("divided(mangosteen)", init=["on_top(mangosteen,plate)"], objects=["knife"]).plan.commands
