"""The Python API: observe → query → plan → execute, learn, save/load."""
from pathlib import Path

import pytest

import reasoner
from reasoner import Mind
from reasoner.errors import MirrorError, ValidationError

ROOT = Path(__file__).resolve().parents[2]
EGGPLANT = ROOT / "corpora" / "sequences" / "eggplant.txt"


@pytest.fixture(scope="module")
def observed():
    mind = Mind()
    return mind, mind.observe(EGGPLANT)


def test_observe_gives_trees_semantics_and_state(observed):
    mind, episode = observed
    assert len(episode.triplets) == 6 and len(episode.forests) == 6
    assert str(episode.forests[0]) == "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))"
    assert [str(s) for s in episode.semantics if s is not None] == ["cut(knife,eggplant) -> divided(eggplant)"]
    assert "divided(eggplant)" in episode.final.all
    assert episode.to_json()["observed"] == list(episode.final.observed)


def test_query_bindings_and_why(observed):
    mind, _ = observed
    q = mind.query("divided(x)")
    assert q.holds and q.bindings == [{"x": "eggplant"}]
    assert [f.fact for f in q.why] == ["divided(eggplant)"]
    assert not mind.query("divided(knife)")
    assert mind.query("divided(eggplant)", t=2).bindings == []   # not yet cut after two grasps


def test_query_before_observe_is_an_error():
    with pytest.raises(ValidationError, match="observe"):
        Mind().query("divided(x)")


def test_plan_with_other_objects_and_trees():
    mind = Mind()
    outcome = mind.plan("divided(cucumber) & on_top(cucumber, plate)", objects=["knife", "cucumber", "plate"])
    commands = [str(c) for c in outcome.plan.commands]
    assert "Cut(knife, cucumber)" in commands and outcome.optimal and outcome.steps == len(commands)
    assert len(outcome.forests) >= len(commands)
    report = mind.execute(outcome, executor="log", stream=False)
    assert report.success and len(report.commands) == len(commands)


def test_save_and_load_round_trip(tmp_path):
    mind = Mind()
    path = mind.save(tmp_path / "mind.json")
    again = Mind.load(path)
    assert again.lexicon.entries == mind.lexicon.entries
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(MirrorError, match="bad.json:1"):
        Mind.load(tmp_path / "bad.json")


def test_mind_is_lazy():
    assert "Mind" in reasoner.__all__ and reasoner.Mind is Mind


MIND_CONFIGS = Path(__file__).resolve().parents[1] / "corpus" / "mind_config"


@pytest.mark.parametrize("name, message", [
    ("lexicon-number.json", r'"lexicon" must be a JSON string, not a number \(5\)'),
    ("axioms-number.json", r'"axioms" must be a JSON array of strings \(file names\), not a number \(5\)'),
    ("axioms-string.json", r'"axioms" must be a JSON array of strings .*not a string \("a.lp"\)'),
    ("thesis-string.json", r'"thesis" must be a JSON boolean, not a string \("no"\)'),
    ("commonsense-number.json", r'"commonsense" must be a JSON boolean, not a number \(0\)'),
    ("mirror-boolean.json", r'needs "mirror": 1'),
    ("unknown-key.json", r"unknown key 'comonsense'"),
])
def test_load_checks_each_key(name, message):
    """issue 21: Mind.load read ``"thesis": "no"`` as true and crashed on ``"lexicon": 5``; the
    inputs are the fuzz regression corpus's mind configurations."""
    path = MIND_CONFIGS / name
    with pytest.raises(ValidationError, match=message) as info:
        Mind.load(path)
    assert info.value.source == str(path)


def test_load_keeps_false_switches(tmp_path):
    mind = Mind(thesis=False, commonsense=False)
    again = Mind.load(mind.save(tmp_path / "m.json"))
    assert again.thesis is False and again.commonsense is False and again.axioms == ()
