"""Properties of the on-line parser over simulated episodes (hypothesis)."""
from hypothesis import given, settings, strategies as st

from reasoner.errors import MACFGError
from reasoner.macfg import (MACFG, OnlineParser, commands_from_triplets, parse_triplets, simulate_episode,
                            triplets_from_commands)
from reasoner.observations import Triplet

GRAMMAR = MACFG()
RULES = {(r.lhs, tuple(s.name for s in r.rhs)) for r in GRAMMAR.binary}
PRETERMINALS = {"H", "A", "O"}


def grammatical(tree) -> bool:
    if tree.is_preterminal:
        return tree.label in PRETERMINALS
    return (tree.label, tuple(c.label for c in tree.children)) in RULES and all(grammatical(c) for c in tree.children)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 120))
def test_every_forest_is_grammatical_and_holds_each_entity_once(seed, n):
    parser = parse_triplets(simulate_episode(n, seed=seed))
    for step in parser.history:
        leaves = [w for t in step.forest for w in t.leaves()]
        assert len(leaves) == len(set(leaves))
        assert all(grammatical(t) for t in step.forest)
        entities = {step.observation.subject, step.observation.patient}
        assert entities <= set(leaves)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 80), st.data())
def test_a_rejected_observation_changes_nothing(seed, n, data):
    triplets = simulate_episode(n, seed=seed)
    cut = data.draw(st.integers(0, n))
    parser = OnlineParser()
    parser.feed_all(triplets[:cut])
    before = (parser.forest, parser.history, parser.grasp_types)
    bad = data.draw(st.sampled_from([Triplet(subject="Ghost", action="FinishedCut", patient="Knife"),
                                     Triplet(subject="LeftHand", action="FinishedSaw", patient="Nowhere"),
                                     Triplet(subject="Alpha", action="Cut", patient="Beta")]))
    try:
        parser.feed(bad)
    except MACFGError:
        assert (parser.forest, parser.history, parser.grasp_types) == before
    else:  # only a hand's FinishedSaw can be legal, when that hand's tree holds a Saw
        assert bad.subject == "LeftHand"
        return
    parser.feed_all(triplets[cut:])  # the parser goes on as if the bad observation never came
    assert parser.forests() == parse_triplets(triplets).forests()


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 100))
def test_commands_triplets_commands_round_trip(seed, n):
    commands = commands_from_triplets(simulate_episode(n, seed=seed), default_grasp="PoS")
    again = commands_from_triplets(triplets_from_commands(commands))
    assert [str(c) for c in again] == [str(c) for c in commands]
