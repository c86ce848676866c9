"""The issue's evidence, end to end on the shipped corpora (slow: the full 120 pairs)."""
import pytest

from reasoner import logic
from reasoner.ccg.evaluation import evaluate, summary
from reasoner.ccg.learner import LearnConfig, train
from reasoner.ccg.training import read_examples

from .conftest import CORPUS, wordnet_or_skip
from .test_learn import EXPECTED, best


@pytest.mark.slow
def test_train_on_maniac_then_parse_every_test_triplet(seed, train_examples):
    wn = wordnet_or_skip()
    res = train(train_examples, seed, LearnConfig(epochs=3))
    for word, term in EXPECTED.items():
        assert logic.alpha_equivalent(best(res.lexicon, word).semantics, logic.parse(term)), word
    outcomes = evaluate(res.lexicon, read_examples(CORPUS / "test_chains.jsonl"), wordnet=wn)
    s = summary(outcomes)
    assert s["parsed"] == 90
    assert s["generalised_examples"] == 21
    assert s["exact"] == 90
