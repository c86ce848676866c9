"""The Viterbi parser: NLTK's ViterbiParser is the oracle (same best tree, probability to 1e-9)."""
import itertools
import math
import random

import pytest

nltk = pytest.importorskip("nltk")

from reasoner.errors import MACFGError, ValidationError
from reasoner.macfg import (Position, ViterbiParser, kbest_parse, nltk_equivalent, parse_grammar,
                            random_visual_sentence, sentence_positions, viterbi_parse)
from reasoner.macfg.generate import Vocabulary, default_vocabulary
from reasoner.macfg.viterbi import from_nltk_tree
from reasoner.observations import Belief, VisualSentence


def nltk_best(pcfg, tokens):
    parses = list(nltk.ViterbiParser(pcfg).parse(tokens))
    return parses[0] if parses else None


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b))


def test_vocabulary_is_the_spec_one():
    v = default_vocabulary()
    assert len(v.objects) == 48 and len(v.actions) == 10 and len(v.grasps) == 6
    assert "peanutbutter" in v.objects and "Sprinkle" in v.actions


def test_known_sentence_tree_probability_and_layout():
    vs = VisualSentence(left_grasp={"PoS": 0.7, "PrS": 0.3}, left_object={"Knife": 0.8, "Spoon": 0.2},
                        action={"Cut": 0.6, "Stir": 0.4}, right_grasp={"PrS": 0.9, "PoL": 0.1},
                        right_object={"Tofu": 0.5, "Bowl": 0.5})
    best = viterbi_parse(vs)
    assert best.tree.to_penn() == ("(HP (HP (H LeftHand) (AP (G1 PoS) (O1 Knife))) (AP (A Cut) "
                                   "(HP (H RightHand) (AP (G2 PrS) (O2 Bowl)))))")  # tie: alphabetical first
    # HP -> HP AP, HP -> H AP, H -> LeftHand, AP -> G1 O1, beliefs, AP -> A HP, A, HP -> H AP, H, AP -> G2 O2, beliefs
    expected = 0.5 * 0.5 * 0.5 * 0.25 * 0.7 * 0.8 * 0.25 * 0.6 * 0.5 * 0.5 * 0.25 * 0.9 * 0.5
    assert best.probability == pytest.approx(expected, rel=1e-12)
    assert best.log_probability == pytest.approx(math.log(expected), rel=1e-12)


def test_grasp_labels_accept_short_codes_and_names():
    vs = VisualSentence(left_grasp={"power_small": 0.3, "PoS": 0.3, "PrS": 0.4}, left_object={"Knife": 1},
                        action={"Cut": 1}, right_grasp={"precision_large": 1}, right_object={"Tofu": 1})
    positions = sentence_positions(vs)
    assert positions[1].belief.p == pytest.approx({"PoS": 0.6, "PrS": 0.4})
    assert "(G1 PoS)" in viterbi_parse(vs).tree.to_penn() and "(G2 PrL)" in viterbi_parse(vs).tree.to_penn()
    bad = VisualSentence(left_grasp={"Claw": 1}, left_object={"Knife": 1}, action={"Cut": 1},
                         right_grasp={"PoS": 1}, right_object={"Tofu": 1})
    with pytest.raises(ValidationError, match="left_grasp: unknown robot grasp type 'Claw'"):
        viterbi_parse(bad)


@pytest.mark.parametrize("seed", range(40))
def test_differential_against_nltk_on_random_visual_sentences(seed):
    rng = random.Random(seed)
    vs = random_visual_sentence(rng)
    ours = viterbi_parse(vs)
    pcfg, tokens = nltk_equivalent(vs)
    theirs = nltk_best(pcfg, tokens)
    assert from_nltk_tree(theirs) == ours.tree
    assert rel(theirs.prob(), ours.probability) < 1e-9
    # the labels we chose are NLTK's best reading too
    leaves = [w for w in ours.tree.leaves() if w not in ("LeftHand", "RightHand")]
    pcfg2, tokens2 = nltk_equivalent(vs, labels=leaves)
    assert tokens2 == tokens


def test_differential_over_every_reading_of_a_small_lattice():
    rng = random.Random(11)
    vocab = Vocabulary(objects=("knife", "bowl", "tofu"), actions=("Cut", "Stir"), grasps=("PoS", "PrS"))
    for _ in range(3):
        vs = random_visual_sentence(rng, vocab)
        pcfg, _ = nltk_equivalent(vs)
        best = None
        for g1, o1, a, g2, o2 in itertools.product(vocab.grasps, vocab.objects, vocab.actions, vocab.grasps, vocab.objects):
            _, tokens = nltk_equivalent(vs, labels=[g1, o1, a, g2, o2])
            t = nltk_best(pcfg, tokens)
            if t is not None and (best is None or t.prob() > best.prob()):
                best = t
        ours = viterbi_parse(vs)
        assert from_nltk_tree(best) == ours.tree and rel(best.prob(), ours.probability) < 1e-9


AMBIGUOUS = """start HP
AP -> G1 O1 [0.25] | G2 O2 [0.25] | A O2 [0.25] | A HP [0.25]
HP -> H AP [0.5] | HP AP [0.5]
H -> 'LeftHand' [0.5] | 'RightHand' [0.5]
G1 -> 'PoS' [{g1}] | 'PrS' [{g1c}]
G2 -> 'PoS' [{g2}] | 'PrS' [{g2c}]
O1 -> 'knife' [{o1}] | 'bowl' [{o1c}]
O2 -> 'knife' [{o2}] | 'bowl' [{o2c}]
A -> 'Cut' [{a}] | 'Stir' [{ac}]
"""


def sample(grammar, rng, symbol="HP", depth=0):
    rules = grammar.rules_for(symbol)
    if depth > 6:
        rules = [r for r in rules if r.is_lexical or "HP" not in [s.name for s in r.rhs]] or rules
    r = rng.choices(rules, weights=[x.prob for x in rules])[0]
    if r.is_lexical:
        return [r.rhs[0].name]
    return [w for s in r.rhs for w in sample(grammar, rng, s.name, depth + 1)]


def test_differential_against_nltk_on_structurally_ambiguous_sentences():
    rng = random.Random(5)
    checked = 0
    while checked < 25:
        ps = {k: round(rng.uniform(0.05, 0.95), 6) for k in ("g1", "g2", "o1", "o2", "a")}
        text = AMBIGUOUS.format(**ps, **{k + "c": round(1 - v, 6) for k, v in ps.items()})
        grammar = parse_grammar(text)
        words = sample(grammar, rng)
        if not 7 <= len(words) <= 13:
            continue
        parses = ViterbiParser(grammar).parse(words, k=2)
        pcfg, tokens = nltk_equivalent(words, grammar)
        theirs = nltk_best(pcfg, tokens)
        assert rel(theirs.prob(), parses[0].probability) < 1e-9
        if len(parses) == 1 or rel(parses[0].probability, parses[1].probability) > 1e-9:
            assert from_nltk_tree(theirs) == parses[0].tree  # unique best: same tree
        checked += 1


def test_kbest_is_ordered_distinct_and_starts_with_the_viterbi_tree():
    vs = random_visual_sentence(random.Random(3))
    top = kbest_parse(vs, 10)
    assert len(top) == 10
    assert top[0].tree == viterbi_parse(vs).tree
    probs = [p.probability for p in top]
    assert probs == sorted(probs, reverse=True)
    assert len({p.tree for p in top}) == 10
    # the second best changes exactly one slot to its runner-up label
    assert sum(a != b for a, b in zip(top[0].tree.leaves(), top[1].tree.leaves())) == 1


def test_kbest_on_an_ambiguous_sentence_matches_brute_force_enumeration():
    grammar = parse_grammar(AMBIGUOUS.format(g1=0.6, g1c=0.4, g2=0.3, g2c=0.7, o1=0.5, o1c=0.5, o2=0.2, o2c=0.8,
                                             a=0.9, ac=0.1))
    words = "LeftHand PoS knife Cut RightHand PrS bowl Stir bowl".split()
    pcfg, tokens = nltk_equivalent(words, grammar)
    everything = sorted((t.prob() for t in nltk.InsideChartParser(pcfg).parse(tokens)), reverse=True)
    ours = [p.probability for p in ViterbiParser(grammar).parse(words, k=len(everything) + 3)]
    assert len(ours) == len(everything)
    assert all(rel(a, b) < 1e-9 for a, b in zip(ours, everything))


def test_log_space_keeps_tiny_probabilities():
    grammar = parse_grammar("start S\nS -> S S [0.5] | X Y [0.5]\nX -> @x\nY -> @y\n")
    flat = Belief({f"l{i}": 1.0 for i in range(1000)})
    positions = [Position(flat, "x" if i % 2 == 0 else "y") for i in range(120)]
    best = ViterbiParser(grammar).parse(positions)[0]
    assert best.probability == 0.0 and math.isfinite(best.log_probability)
    assert best.log_probability < -800


def test_beam_is_optional_and_exact_by_default():
    vs = random_visual_sentence(random.Random(8))
    parser = ViterbiParser()
    assert parser.parse(vs, beam=50.0)[0] == parser.parse(vs)[0]


def test_no_parse_and_bad_arguments():
    grammar = parse_grammar("start S\nS -> X Y [1]\nX -> @x\nY -> @y\n")
    with pytest.raises(MACFGError, match="no parse"):
        viterbi_parse([Position(Belief.certain("a"), "y"), Position(Belief.certain("b"), "x")], grammar)
    with pytest.raises(MACFGError, match="probabilistic"):
        from reasoner.macfg import MACFG
        ViterbiParser(MACFG())
    with pytest.raises(MACFGError, match="k must be"):
        kbest_parse(random_visual_sentence(random.Random(1)), 0)


def test_an_uncertain_literal_position_weighs_rule_and_belief():
    grammar = parse_grammar("start HP\nHP -> H O [1]\nH -> 'LeftHand' [0.5] | 'RightHand' [0.5]\nO -> @object\n")
    hand = Position(Belief({"LeftHand": 0.2, "RightHand": 0.8}))
    obj = Position(Belief({"cup": 0.6, "bowl": 0.4}), "object")
    top = kbest_parse([hand, obj], 4, grammar)
    assert [p.tree.to_penn() for p in top] == ["(HP (H RightHand) (O cup))", "(HP (H RightHand) (O bowl))",
                                               "(HP (H LeftHand) (O cup))", "(HP (H LeftHand) (O bowl))"]
    assert [p.probability for p in top] == pytest.approx([0.5 * 0.8 * 0.6, 0.5 * 0.8 * 0.4, 0.5 * 0.2 * 0.6,
                                                          0.5 * 0.2 * 0.4])
    assert viterbi_parse([hand, obj], grammar).probability == pytest.approx(0.24)
