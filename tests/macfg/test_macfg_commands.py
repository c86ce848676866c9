"""Reverse parsing trees into commands, and triplets ⇄ commands."""
import pytest

from reasoner.errors import MACFGError
from reasoner.macfg import (OnlineParser, commands_from_forests, commands_from_triplets, parse_tree,
                            parse_triplets, reverse_parse, triplets_from_commands, viterbi_parse)
from reasoner.observations import Command, RobotGrasp, VisualSentence
from reasoner.streams import triplets_from_text

EGGPLANT = ("LeftHand Grasp Knife\nRightHand Grasp Eggplant\nKnife Cut Eggplant\nKnife FinishedCut Eggplant\n"
            "RightHand Ungrasp Eggplant\nLeftHand Ungrasp Knife")


def strs(cmds):
    return [str(c) for c in cmds]


def test_reverse_parse_of_the_spec_example():
    tree = parse_tree("(HP (HP (H LeftHand) (AP (G1 PoS) (O1 Knife))) (AP (A Cut) (HP (H RightHand) (AP (G2 PrS) (O2 Tofu)))))")
    cmds = reverse_parse(tree)
    assert strs(cmds) == ["Grasp_PoS(LeftHand, Knife)", "Grasp_PrS(RightHand, Tofu)", "Cut(Knife, Tofu)"]
    assert cmds[0].grasp is RobotGrasp.POWER_SMALL and cmds[1].grasp is RobotGrasp.PRECISION_SMALL
    assert [Command.parse(str(c)) for c in cmds] == cmds  # commands round-trip to and from text


def test_viterbi_tree_to_commands():
    vs = VisualSentence(left_grasp={"PoL": 0.9, "PrS": 0.1}, left_object={"spoon": 1}, action={"Stir": 1},
                        right_grasp={"PoP": 1}, right_object={"bowl": 1})
    assert strs(reverse_parse(viterbi_parse(vs).tree)) == ["Grasp_PoL(LeftHand, spoon)", "Grasp_PoP(RightHand, bowl)",
                                                           "Stir(spoon, bowl)"]


def test_full_command_sequence_of_the_eggplant_forests():
    parser = parse_triplets(triplets_from_text(EGGPLANT))
    cmds = commands_from_forests(parser.forests(), default_grasp="PoS")
    assert strs(cmds) == ["Grasp_PoS(LeftHand, Knife)", "Grasp_PoS(RightHand, Eggplant)", "Cut(Knife, Eggplant)",
                          "Ungrasp(RightHand, Eggplant)", "Ungrasp(LeftHand, Knife)"]
    # per-grasp types by action leaf, or by hand:object
    cmds = commands_from_forests(parser.forests(), grasp_types={"Grasp1": "PrS", "RightHand:Eggplant": "PoL"})
    assert strs(cmds)[:2] == ["Grasp_PrS(LeftHand, Knife)", "Grasp_PoL(RightHand, Eggplant)"]
    with pytest.raises(MACFGError, match="no grasp type for Grasp1"):
        commands_from_forests(parser.forests())


def test_on_line_tree_reverse_parses_like_the_probabilistic_one():
    forest = parse_triplets(triplets_from_text(EGGPLANT)).forests()[2]
    assert strs(reverse_parse(forest, default_grasp="PoS")) == [
        "Grasp_PoS(LeftHand, Knife)", "Grasp_PoS(RightHand, Eggplant)", "Cut(Knife, Eggplant)"]


def test_commands_to_triplets_to_commands_round_trip():
    plan = ["Grasp_PoS(LH, Knife)", "Grasp_PrL(RightHand, Bread)", "Cut(Knife, Bread)", "Ungrasp(RH, Bread)",
            "Grasp_PrS(RightHand, Spreader)", "Spread(Spreader, Jelly)", "Ungrasp(RightHand, Spreader)",
            "Ungrasp(LeftHand, Knife)"]
    triplets = triplets_from_commands(plan)
    assert [str(t) for t in triplets][:4] == ["LeftHand Grasp Knife", "RightHand Grasp Bread", "Knife Cut Bread",
                                             "Knife FinishedCut Bread"]
    assert [t.start for t in triplets] == list(range(len(triplets)))
    assert strs(commands_from_triplets(triplets)) == strs(Command.parse(c) for c in plan)
    parser = OnlineParser()
    parser.feed_all(triplets)
    assert parser.grasp_types["Grasp1"] is RobotGrasp.POWER_SMALL


def test_triplets_without_finish_and_bad_commands():
    assert [str(t) for t in triplets_from_commands(["Cut(Knife, Bread)"], finish=False)] == ["Knife Cut Bread"]
    with pytest.raises(MACFGError, match="two-argument"):
        triplets_from_commands(["Wave(LeftHand)"])


def test_hesitation_yields_grasp_and_ungrasp_commands():
    text = "LeftHand Grasp Knife\nLeftHand Ungrasp Knife\nLeftHand Grasp Saw\nSaw Saw Plank\nSaw FinishedSaw Plank"
    cmds = commands_from_triplets(triplets_from_text(text), default_grasp=RobotGrasp.POWER_LARGE)
    assert strs(cmds) == ["Grasp_PoL(LeftHand, Knife)", "Ungrasp(LeftHand, Knife)", "Grasp_PoL(LeftHand, Saw)",
                          "Saw(Saw, Plank)"]


def test_forests_from_a_planned_command_sequence():
    from reasoner.macfg import forests_from_commands
    plan = ["Grasp_PoS(LeftHand, Knife)", "Grasp_PrS(RightHand, Eggplant)", "Cut(Knife, Eggplant)",
            "Ungrasp(RightHand, Eggplant)", "Ungrasp(LeftHand, Knife)"]
    forests = forests_from_commands(plan)
    assert [f.to_penn() for f in forests] == [
        "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))",
        "(HP (H LeftHand) (AP (A Grasp1) (O Knife))) (HP (H RightHand) (AP (A Grasp2) (O Eggplant)))",
        "(HP (HP (H LeftHand) (AP (A Grasp1) (O Knife))) (AP (A Cut1) (HP (H RightHand) (AP (A Grasp2) (O Eggplant)))))",
        "(HP (H LeftHand) (AP (A Grasp1) (O Knife))) (HP (H RightHand) (AP (A Grasp2) (O Eggplant)))",
        "(HP (H LeftHand) (AP (A Grasp1) (O Knife))) (H RightHand) (O Eggplant)",
        "(H LeftHand) (O Knife) (H RightHand) (O Eggplant)"]
