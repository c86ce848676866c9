"""GENLEX learns a word that only a generator covers (issue 23, F item 4).

``corpora/maniac/seed.ccg`` (Mind()'s lexicon) ends in catch-all templated generators, so every
word parses; a generator is the parser's fallback, not knowledge of the word: GENLEX treats a
word only a generator covers as unknown, and a run where no example was derivable says so."""
from __future__ import annotations

import json
import warnings

import pytest

from reasoner import Mind, logic
from reasoner.ccg import Lexicon
from reasoner.ccg.genlex import generated_tokens, genlex
from reasoner.ccg.learn_cli import cmd_learn

from .conftest import CORPUS

SLICING = r"\y.\x.(slicing(x,y) -> divided(y))"
PAIRS = [(["knife", "slicing", "bread"], "slicing(knife,bread) -> divided(bread)"),
         (["knife", "slicing", "apple"], "slicing(knife,apple) -> divided(apple)"),
         (["knife", "slicing", "cucumber"], "slicing(knife,cucumber) -> divided(cucumber)")]


@pytest.fixture(scope="module")
def full_seed():
    return Lexicon.load(CORPUS / "seed.ccg")


def _write(path, pairs):
    path.write_text("".join(json.dumps({"tokens": t, "semantics": m}) + "\n" for t, m in pairs))
    return path


def test_a_generated_word_is_learnt_by_genlex(full_seed):
    assert not full_seed.entries_for("slicing") and full_seed.lookup("slicing")   # only generated
    assert generated_tokens(full_seed, ["knife", "slicing", "bread"]) == ["slicing"]
    r = genlex(full_seed, *PAIRS[0])
    assert r.reason is None
    assert any(e.word == "slicing" and logic.alpha_equivalent(e.semantics, logic.parse(SLICING))
               for e in r.entries)


def test_why_a_generated_word_is_not_learnt(full_seed):
    # 'stirring' has a written entry (no 'mixed'); 'soup' only generated ones, which cannot help
    r = genlex(full_seed, ["spoon", "stirring", "soup"], "stirring(spoon,soup) -> mixed(soup)")
    assert r.entries == ()
    assert "'soup' only a generated one" in r.reason and "generator /" in r.reason


def test_mind_learn_learns_a_new_verb_from_the_default_seed(tmp_path):
    mind = Mind()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mind.learn(_write(tmp_path / "t.jsonl", PAIRS))
    [entry] = mind.lexicon.entries_for("slicing")
    assert logic.alpha_equivalent(entry.semantics, logic.parse(SLICING))
    assert mind.learned.underivable == ()
    plan = mind.plan("divided(apple)", objects=["knife", "apple"], actions=["slicing"]).plan
    assert [c.action for c in plan.commands][-1] == "Slicing"


def test_learning_nothing_warns_and_mirror_learn_exits_1(tmp_path, capsys):
    bad = _write(tmp_path / "bad.jsonl", [(["spoon", "stirring", "soup"], "stirring(spoon,soup) -> mixed(soup)")])
    with pytest.warns(UserWarning, match=r"learned nothing: all 1 examples are underivable \(first: .*bad.jsonl:1"):
        Mind().learn(bad)

    class Args:
        train, seed_lexicon, output = str(bad), str(CORPUS / "seed.ccg"), str(tmp_path / "l.ccg")
        epochs, rate, decay, l2, seed, prune_margin, workers = 2, 1.0, 0.5, 0.001, 0, 2.0, 1
        no_generalize, update = True, "sgd"
    with pytest.warns(UserWarning, match="learned nothing"):
        assert cmd_learn(Args) == 1
    assert "underivable annotations: 1" in capsys.readouterr().out
    Args.train = str(_write(tmp_path / "good.jsonl", PAIRS))
    assert cmd_learn(Args) == 0
