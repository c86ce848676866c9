import math

import pytest

from reasoner.ccg import Lexicon, expected_features
from reasoner.ccg.learner import sgd_step

TEXT = r"""
combinators > < >B <B >T <T
type N : e
type NP : e
type AP : t
start AP
unary N => NP
knife := N : knife
tomato := N : tomato
cut := (AP\NP)/NP : \y.\x.(cut(x,y) -> divided(y))
cut := (AP\NP)/NP : \y.\x.(cut(x,y) -> divided(knife))
"""
TARGET = "cut(knife,tomato) -> divided(tomato)"


def test_one_step_against_the_hand_computed_gradient():
    lex = Lexicon.from_text(TEXT)
    good, bad = [e for e in lex.entries if e.word == "cut"]
    exp = expected_features(lex, "knife cut tomato", TARGET)
    # θ = 0 and both entries have the same derivations: P(target) = 1/2, so
    # ∂/∂θ_good = 1 − 1/2, ∂/∂θ_bad = 0 − 1/2, objects 1 − 1 = 0.
    assert exp.log_probability == pytest.approx(math.log(0.5))
    theta = sgd_step({}, exp, rate=1.0, l2=0.0)
    assert theta[good] == pytest.approx(0.5) and theta[bad] == pytest.approx(-0.5)
    knife = next(e for e in lex.entries if e.word == "knife")
    assert theta.get(knife, 0.0) == pytest.approx(0.0)
    # second step at θ = (0.5, −0.5), rate 0.5, L2 0.1: p = σ(1), grad = 1 − p (resp. −(1 − p))
    lex2 = lex.with_weights(theta)
    good2, bad2 = [e for e in lex2.entries if e.word == "cut"]
    exp2 = expected_features(lex2, "knife cut tomato", TARGET)
    p = 1 / (1 + math.exp(-1.0))
    assert math.exp(exp2.log_probability) == pytest.approx(p)
    t2 = sgd_step({good2: 0.5, bad2: -0.5}, exp2, rate=0.5, l2=0.1)
    assert t2[good2] == pytest.approx(0.5 + 0.5 * ((1 - p) - 0.1 * 0.5))
    assert t2[bad2] == pytest.approx(-0.5 + 0.5 * (-(1 - p) + 0.1 * 0.5))
