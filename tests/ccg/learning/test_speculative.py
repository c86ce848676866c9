"""The perceptron's epoch loop on two processes (reasoner.ccg.speculative): every step is
computed on the state the serial loop gives it, and committed in the serial order."""
import os
import time

import pytest

from reasoner.ccg import Lexicon, online
from reasoner.ccg import speculative as spec
from reasoner.ccg.learner import LearnConfig, train
from reasoner.ccg.online import RULES, Settings
from reasoner.spf import read_examples, read_lexicon

from .test_one_learner import SEED, TRAIN, H

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork: the loop runs serially")


class _Toy:
    """A state that steps read and some change: a step's record holds the state it saw, so a
    step computed on any other state than the serial loop's shows in the records."""

    def __init__(self, pattern, pause=0.0):
        self.applied = ()
        self.pattern, self.pause = pattern, pause
        self.committed, self.ends = [], []

    def compute(self, i):
        if self.pause and i % 3 == 0:
            time.sleep(self.pause)     # (interleavings vary; the assertions do not depend on it)
        return (i, self.applied, self.pattern(i, len(self.applied)))

    def changed(self, rec):
        return rec[2]

    def apply(self, rec):
        token = self.applied
        self.applied = self.applied + (rec[0],)
        return token

    def undo(self, token):
        self.applied = token

    def commit(self, epoch, pos, i, rec):
        self.committed.append((epoch, pos, rec))
        if rec[2]:
            self.apply(rec)

    def end(self, epoch, stopped):
        self.ends.append((epoch, stopped, len(self.committed)))

    def serial(self, n, epochs):
        for e in range(epochs):
            for pos in range(n):
                self.commit(e, pos, pos, self.compute(pos))
            self.end(e, None)

    def speculative(self, n, epochs):
        return spec.run_speculative(n, epochs, compute=self.compute, changed=self.changed,
                                    commit=self.commit, apply=self.apply, undo=self.undo,
                                    end_epoch=self.end)


PATTERNS = {
    "none": lambda i, k: False,
    "every": lambda i, k: True,
    "state-dependent": lambda i, k: (i * 7 + k) % 5 == 0,
    "first epoch only": lambda i, k: k < 6 and i % 2 == 0,
    "rare": lambda i, k: (i + k) % 11 == 3 and k < 9,
    # changes where the recent steps made none (M's results past a worker's change are redone)
    "unexpected": lambda i, k: (i == 20 and k == 0) or (i == 25 and k == 1),
    "scattered": lambda i, k: (i * 5 + k) % 13 == 0 and k < 6,
}


class _SlowWorker(_Toy):
    """The worker's steps take longer than the main process's, so M runs past them."""

    def compute(self, i):
        if os.getpid() != self.pid:
            time.sleep(0.003)
        return super().compute(i)


@needs_fork
@pytest.mark.parametrize("name", sorted(PATTERNS))
@pytest.mark.parametrize("kind", ["even", "pauses", "slow worker"])
def test_speculative_loop_commits_what_the_serial_loop_does(name, kind):
    one = _Toy(PATTERNS[name])
    two = (_SlowWorker(PATTERNS[name]) if kind == "slow worker"
           else _Toy(PATTERNS[name], 0.002 if kind == "pauses" else 0.0))
    two.pid = os.getpid()
    one.serial(30, 3)
    counts = two.speculative(30, 3)
    assert two.committed == one.committed and two.ends == one.ends
    assert two.applied == one.applied
    assert counts["main"] + counts["worker"] >= 90


def test_no_steps_and_a_lost_worker(monkeypatch):
    toy = _Toy(PATTERNS["state-dependent"])
    assert toy.speculative(0, 3)["main"] == 0 and toy.committed == []
    monkeypatch.setattr(spec, "_start_worker", lambda *a: (None, None))   # no fork: serial
    want = _Toy(PATTERNS["state-dependent"])
    want.serial(5, 2)
    counts = toy.speculative(5, 2)
    assert toy.committed == want.committed and counts["worker"] == 0 and counts["main"] == 10


@needs_fork
def test_a_failing_worker_leaves_the_main_process_to_finish():
    class Failing(_Toy):
        def compute(self, i):
            if os.getpid() != self.pid:
                raise RuntimeError("worker broke")
            return super().compute(i)

    toy, want = Failing(PATTERNS["none"]), _Toy(PATTERNS["none"])
    toy.pid = os.getpid()
    want.serial(6, 3)
    counts = toy.speculative(6, 3)
    assert toy.committed == want.committed and counts["worker"] == 0


@needs_fork
def test_perceptron_on_two_processes_learns_the_same_lexicon_and_weights():
    seed = Lexicon(rules=RULES).with_entries(*read_lexicon(SEED, H).items)
    examples = read_examples(TRAIN, H).items
    config = {"update": "perceptron", "epochs": 3, "hierarchy": H,
              "online": Settings(wordnet=False)}
    one = train(examples, seed, LearnConfig(**config))
    seen = []
    real = spec.run_speculative

    def counted(*a, **k):
        seen.append(real(*a, **k))
        return seen[-1]

    with pytest.MonkeyPatch.context() as m:
        m.setattr(online, "run_speculative", counted)
        two = train(examples, seed, LearnConfig(**config, workers=2))
    assert seen and seen[0]["worker"] > 0 and seen[0]["main"] > 0    # both processes stepped
    assert two.model.log == one.model.log
    assert list(two.model.weights.items()) == list(one.model.weights.items())   # order too
    assert two.lexicon == one.lexicon
    assert [(e.word, str(e.category), str(e.semantics), e.weight, e.provenance)
            for e in two.lexicon.entries] == [(e.word, str(e.category), str(e.semantics),
                                               e.weight, e.provenance) for e in one.lexicon.entries]
