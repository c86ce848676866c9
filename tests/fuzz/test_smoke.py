"""CI smoke fuzzing: a few thousand deterministic near-valid inputs per target, the checked-in
regression corpus, and hypothesis's near-valid strategies. The invariant: success or a
``MirrorError``; never another exception, ``RecursionError`` or a hang; printers round-trip."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from .harness import check_input, inputs, warm_up
from .strategies import any_text, near_valid
from .targets import corpus_inputs, targets

TARGETS = targets()
#: Inputs per target in CI (the slow readers get fewer).
COUNT = {"repl": 200, "ccg_parse": 400, "logic_normalize": 800, "treebank": 800, "asp_boundary": 600}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(TARGETS))
def test_smoke(name):
    target = TARGETS[name]
    warm_up(target)
    broken = {}
    for text in inputs(target, COUNT.get(name, 2000)):
        problem = check_input(target, text)
        if problem is not None:
            broken.setdefault(problem, text)
    assert not broken, "\n".join(f"{p}\n    input {t[:300]!r}" for p, t in broken.items())


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_regression_corpus(name):
    """Every minimised crash input found so far holds the invariant now."""
    for path in corpus_inputs(name):
        text = path.read_bytes().decode("utf-8", "replace")
        warm_up(TARGETS[name])
        assert check_input(TARGETS[name], text) is None, path


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_seeds_hold(name):
    warm_up(TARGETS[name])
    for seed in TARGETS[name].seeds:
        assert check_input(TARGETS[name], seed) is None, seed


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(n for n in TARGETS if n not in ("repl", "ccg_parse")))
def test_near_valid_hypothesis(name):
    @settings(max_examples=60, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(near_valid(name) | any_text())
    def prop(text):
        warm_up(TARGETS[name])
        assert check_input(TARGETS[name], text) is None, text
    prop()
