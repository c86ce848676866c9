"""The one epoch loop (issue 24: "two training loops"): ``learner.run_epochs`` drives the SGD
and the perceptron updates alike (order, budget, a whole-epoch map), and ``Mind.learn`` keeps
the whole result of the one learner."""
import random

import pytest

from reasoner import Mind
from reasoner.ccg import Lexicon
from reasoner.ccg.learner import LearnConfig, run_epochs, train
from reasoner.ccg.online import RULES, Settings
from reasoner.errors import ValidationError
from reasoner.spf import read_examples, read_lexicon

from .test_one_learner import SEED, TRAIN, H


def _trace(n, epochs, **kw):
    seen, ends = [], []
    stopped = run_epochs(n, epochs, lambda e, pos, i: seen.append((e, pos, i)),
                         lambda e, at: ends.append((e, at)), **kw)
    return seen, ends, stopped


def test_given_order_every_epoch_without_rng():
    seen, ends, stopped = _trace(3, 2)
    assert seen == [(0, 0, 0), (0, 1, 1), (0, 2, 2), (1, 0, 0), (1, 1, 1), (1, 2, 2)]
    assert ends == [(0, None), (1, None)] and stopped is None


def test_rng_shuffles_at_each_epoch_start_as_the_sgd_loop_did():
    seen, _, _ = _trace(5, 2, rng=random.Random(7))
    rng, order, want = random.Random(7), list(range(5)), []
    for _ in range(2):
        rng.shuffle(order)
        want.append(list(order))
    assert [[i for e, _, i in seen if e == k] for k in (0, 1)] == want


def test_budget_stops_before_the_next_example_and_says_where():
    seen, ends, stopped = _trace(4, 3, budget_s=0.0, start=0.0)
    assert seen == [] and ends == [(0, 0)] and stopped == 0


def test_whole_epoch_map_replaces_the_steps():
    orders = []
    stopped = run_epochs(3, 2, lambda *a: pytest.fail("no step with a whole-epoch map"),
                         lambda e, at: None, whole_epoch=lambda e, order: orders.append(list(order)))
    assert orders == [[0, 1, 2], [0, 1, 2]] and stopped is None


def test_sgd_budget_stops_training(seed, small):
    """The SGD update now honours ``budget_s`` through the shared loop (it ignored it)."""
    full = train(small, seed, LearnConfig(epochs=3, generalize=None))
    cut = train(small, seed, LearnConfig(epochs=3, generalize=None), budget_s=0.0)
    assert len(full.epochs) == 3 and len(cut.epochs) == 1


def _geo():
    """The GeoQuery fixture of test_one_learner (one copy of its seed and pairs)."""
    seed = Lexicon(rules=RULES).with_entries(*read_lexicon(SEED, H).items)
    return seed, read_examples(TRAIN, H).items


def test_perceptron_budget_logs_where_it_stopped():
    seed, examples = _geo()
    r = train(examples, seed, LearnConfig(update="perceptron", epochs=2, hierarchy=H,
                                          online=Settings(wordnet=False)), budget_s=0.0)
    assert r.model.log == [{"epoch": 0, "right": 0, "added": 0, "updates": 0, "unreachable": 0,
                            "stopped_at": 0, "unreachable_at": ()}]


def test_mind_learn_keeps_the_one_learners_result():
    seed, examples = _geo()
    config = {"update": "perceptron", "epochs": 2, "hierarchy": H,
              "online": Settings(wordnet=False), "generalize": None}
    want = train(examples, seed, LearnConfig(**config))
    mind = Mind(seed)
    got = mind.learn(examples, **config)
    assert got is mind.lexicon and got.to_text() == want.lexicon.to_text()
    assert mind.learned.model.weights == want.model.weights
    assert mind.learned.model.log == want.model.log


def test_mind_learn_names_an_unknown_option():
    seed, examples = _geo()
    mind = Mind(seed)
    with pytest.raises(ValidationError, match="unknown option 'epoch'.*epochs"):
        mind.learn(examples, epoch=2)
    assert mind.lexicon is seed and mind.learned is None
