"""The on-line parser: the eggplant example of SPEC §2, hesitation, parallel hands, errors."""
import warnings

import pytest

from reasoner.errors import MACFGError
from reasoner.macfg import MACFG, MACFGWarning, OnlineParser, parse_triplets
from reasoner.macfg.actions import ActionTable, default_action_table, parse_action_table
from reasoner.macfg.generate import simulate_episode
from reasoner.observations import Triplet
from reasoner.streams import triplets_from_text

EGGPLANT = """LeftHand Grasp Knife
RightHand Grasp Eggplant
Knife Cut Eggplant
Knife FinishedCut Eggplant
RightHand Ungrasp Eggplant
LeftHand Ungrasp Knife"""

LEFT = "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))"
RIGHT = "(HP (H RightHand) (AP (A Grasp2) (O Eggplant)))"
EGGPLANT_FORESTS = [
    LEFT,
    f"{LEFT} {RIGHT}",
    f"(HP {LEFT} (AP (A Cut1) {RIGHT}))",
    f"{LEFT} {RIGHT}",
    f"{LEFT} (H RightHand) (O Eggplant)",
    "(H LeftHand) (O Knife) (H RightHand) (O Eggplant)",
]


def stream(text):
    return triplets_from_text(text, fmt="text")


def t(s, a, p):
    return Triplet(subject=s, action=a, patient=p)


def test_eggplant_example_of_spec_section_2_exactly():
    parser = parse_triplets(stream(EGGPLANT))
    assert [f.to_penn() for f in parser.forests()] == EGGPLANT_FORESTS
    assert parser.forest.to_penn(dummy=True) == "(DUMMY (H LeftHand) (O Knife) (H RightHand) (O Eggplant))"


def test_eggplant_ids_are_creation_order_and_stable():
    forests = parse_triplets(stream(EGGPLANT)).forests()
    assert forests[0].to_penn(ids=True) == "(HP.5 (H.1 LeftHand) (AP.4 (A.3 Grasp1) (O.2 Knife)))"
    assert forests[2].to_penn(ids=True).startswith("(HP.13 (HP.5 ")
    assert "(AP.12 (A.11 Cut1) (HP.10 (H.6 RightHand)" in forests[2].to_penn(ids=True)
    assert forests[-1].to_penn(ids=True) == "(H.1 LeftHand) (O.2 Knife) (H.6 RightHand) (O.7 Eggplant)"


def test_history_keeps_every_step():
    parser = parse_triplets(stream(EGGPLANT))
    assert [s.index for s in parser.history] == list(range(6))
    assert str(parser.history[2].observation) == "Knife Cut Eggplant"
    assert all(s.error is None for s in parser.history)


def test_hesitation_grasp_release_grasp_another():
    parser = parse_triplets(stream("LeftHand Grasp Knife\nLeftHand Ungrasp Knife\nLeftHand Grasp Saw\n"
                                   "RightHand Grasp Plank\nSaw Saw Plank\nSaw FinishedSaw Plank"))
    f = [x.to_penn() for x in parser.forests()]
    assert f[1] == "(H LeftHand) (O Knife)"
    assert f[2] == "(HP (H LeftHand) (AP (A Grasp2) (O Saw))) (O Knife)"
    assert f[4] == ("(HP (HP (H LeftHand) (AP (A Grasp2) (O Saw))) (AP (A Saw1) "
                    "(HP (H RightHand) (AP (A Grasp3) (O Plank))))) (O Knife)")
    assert f[5] == "(HP (H LeftHand) (AP (A Grasp2) (O Saw))) (HP (H RightHand) (AP (A Grasp3) (O Plank))) (O Knife)"


def test_two_hands_in_parallel_interleaved():
    parser = parse_triplets(stream("LeftHand Grasp Bowl\nRightHand Grasp Spoon\nLeftHand Ungrasp Bowl\n"
                                   "RightHand Ungrasp Spoon\nRightHand Grasp Cup\nLeftHand Grasp Bowl"))
    f = [x.to_penn() for x in parser.forests()]
    assert f[2] == "(H LeftHand) (O Bowl) (HP (H RightHand) (AP (A Grasp2) (O Spoon)))"
    assert f[5] == "(HP (H LeftHand) (AP (A Grasp4) (O Bowl))) (HP (H RightHand) (AP (A Grasp3) (O Cup))) (O Spoon)"


def test_one_hand_holding_two_objects_and_its_own_ungrasp():
    parser = parse_triplets(stream("RightHand Grasp Nut\nRightHand Grasp Bolt\nRightHand Ungrasp Bolt"))
    f = [x.to_penn() for x in parser.forests()]
    assert f[1] == "(HP (HP (H RightHand) (AP (A Grasp1) (O Nut))) (AP (A Grasp2) (O Bolt)))"
    assert f[2] == "(HP (H RightHand) (AP (A Grasp1) (O Nut))) (O Bolt)"  # the Bolt's grasp, not the Nut's


def test_tool_on_an_object_lying_on_the_table():
    parser = parse_triplets(stream("LeftHand Grasp Knife\nKnife Cut Bread\nKnife FinishedCut Bread"))
    f = [x.to_penn() for x in parser.forests()]
    assert f[1] == "(HP (HP (H LeftHand) (AP (A Grasp1) (O Knife))) (AP (A Cut1) (O Bread)))"
    assert f[2] == "(HP (H LeftHand) (AP (A Grasp1) (O Knife))) (O Bread)"


def test_destruction_below_a_parent_reattaches_the_subject():
    # the left hand lets go of the knife while the cut still stands: H takes the place of its HP
    parser = parse_triplets(stream("LeftHand Grasp Knife\nRightHand Grasp Eggplant\nKnife Cut Eggplant\n"
                                   "LeftHand Ungrasp Knife"))
    assert parser.forest.to_penn() == ("(HP (H LeftHand) (AP (A Cut1) (HP (H RightHand) (AP (A Grasp2) "
                                       "(O Eggplant))))) (O Knife)")


@pytest.mark.parametrize("text, index, message", [
    ("LeftHand Ungrasp Knife", 0, "'LeftHand' is not in the forest"),
    ("LeftHand Grasp Knife\nKnife FinishedCut Eggplant", 1, "without its constructive Cut"),
    ("LeftHand Grasp Knife\nLeftHand FinishedSaw Knife", 1, "without its constructive Saw"),
    ("Knife Cut Eggplant", 0, "neither 'Knife' nor 'Eggplant' is in the forest"),
    ("LeftHand Grasp Knife\nLeftHand Grasp Knife", 1, "already in one tree"),
    ("LeftHand Grasp LeftHand", 0, "subject and patient are both"),
    ("LeftHand Grasp Knife\nEggplant Cut LeftHand", 1, "cannot combine O A HP"),
    ("LeftHand Step2 Knife", 0, "ends in a digit"),
])
def test_errors_name_the_observation_and_leave_the_forest_unchanged(text, index, message):
    triplets = stream(text)
    parser = OnlineParser()
    for tr in triplets[:index]:
        parser.feed(tr)
    before, history = parser.forest, parser.history
    with pytest.raises(MACFGError, match=message) as info:
        parser.feed(triplets[index])
    err = info.value
    assert err.index == index and err.observation == triplets[index]
    assert f"observation {index} ({triplets[index]})" in err.message
    assert parser.forest is before and parser.history == history
    parser.feed(t("RightHand", "Grasp", "Cup"))  # the parser goes on
    assert "Cup" in parser.forest.words()


def test_lenient_mode_records_the_error_and_goes_on():
    parser = OnlineParser(lenient=True)
    forests = parser.feed_all(stream("LeftHand Grasp Knife\nKnife FinishedCut Eggplant\nLeftHand Ungrasp Knife"))
    assert forests[1] == forests[0]
    assert len(parser.errors) == 1 and parser.errors[0].index == 1
    assert parser.history[1].error is parser.errors[0]
    assert forests[2].to_penn() == "(H LeftHand) (O Knife)"


def test_unknown_action_is_constructive_with_a_warning():
    parser = OnlineParser()
    parser.feed(t("LeftHand", "Grasp", "Brush"))
    with pytest.warns(MACFGWarning, match="'Paint' is not in the look-up table"):
        parser.feed(t("Brush", "Paint", "Wall"))
    assert parser.forest.to_penn() == "(HP (HP (H LeftHand) (AP (A Grasp1) (O Brush))) (AP (A Paint1) (O Wall)))"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per action
        parser.feed(t("Brush", "Paint", "Door"))
    assert parser.warnings == ["action 'Paint' is not in the look-up table; treated as constructive"]


def test_table_is_data_and_extensible_at_run_time(tmp_path):
    table = default_action_table()
    assert table.kind("Grasp") == "constructive" and table.kind("Ungrasp") == "destructive"
    assert table.constructive_of("FinishedAssemble") == "Assemble"
    assert parse_action_table(table.to_text()) == table
    parser = OnlineParser()
    parser.add_pair("Paint", "FinishedPaint")
    parser.feed_all(stream("LeftHand Grasp Brush\nBrush Paint Wall\nBrush FinishedPaint Wall"))
    assert parser.forest.to_penn() == "(HP (H LeftHand) (AP (A Grasp1) (O Brush))) (O Wall)"
    path = table.with_pair("Pinch", "Release").save(tmp_path / "a.tsv")
    from reasoner.macfg import load_action_table
    assert load_action_table(path).constructive_of("Release") == "Pinch"
    with pytest.raises(MACFGError):
        ActionTable().with_pair("Grasp", "Ungrasp").with_pair("Ungrasp", "X")


def test_third_effector_by_grammar_extension():
    grammar = MACFG().with_rules("H -> 'Gripper'")
    parser = parse_triplets(stream("Gripper Grasp Knife\nGripper Ungrasp Knife"), grammar=grammar)
    assert parser.forests()[0].to_penn() == "(HP (H Gripper) (AP (A Grasp1) (O Knife)))"
    with pytest.raises(MACFGError, match="neither"):
        parse_triplets(stream("Gripper Grasp Knife"))  # without the rule, Gripper is an object


def test_long_simulated_stream_parses_and_forest_stays_bounded():
    triplets = simulate_episode(3000, seed=7)
    parser = parse_triplets(triplets)
    assert len(parser.history) == 3000 and not parser.errors
    assert max(len(s.forest) for s in parser.history) <= 14
    assert max(max(tr.height() for tr in s.forest) for s in parser.history) <= 6


def test_handover_from_one_hand_to_the_other():
    parser = parse_triplets(stream("LeftHand Grasp Knife\nRightHand Grasp Knife\nLeftHand Ungrasp Knife\n"
                                   "RightHand Ungrasp Knife"))
    f = [x.to_penn() for x in parser.forests()]
    assert f[1] == "(HP (H RightHand) (AP (A Grasp2) (HP (H LeftHand) (AP (A Grasp1) (O Knife)))))"
    # the left hand's H cannot stand under the right hand's AP; the knife takes the place
    assert f[2] == "(HP (H RightHand) (AP (A Grasp2) (O Knife))) (H LeftHand)"
    assert f[3] == "(H RightHand) (O Knife) (H LeftHand)"


def test_bounded_history_for_live_streams():
    parser = OnlineParser(max_history=3)
    parser.feed_all(stream(EGGPLANT))
    assert [s.index for s in parser.history] == [3, 4, 5] and parser.observations_seen == 6
    assert parser.latest.index == 5 and OnlineParser().latest is None
    assert parser.forest.to_penn() == EGGPLANT_FORESTS[-1]
    with pytest.raises(MACFGError):
        OnlineParser(max_history=0)


def test_new_nonterminals_from_a_grammar_file(tmp_path):
    from reasoner.macfg import load_grammar
    path = tmp_path / "robot.macfg"
    path.write_text("start HP\nAP -> A O | A HP | A EP\nHP -> H AP | HP AP\nEP -> E AP | EP AP\n"
                    "H -> @hand\nE -> 'Gripper'\nA -> @action\nO -> @object\n")
    parser = parse_triplets(stream("Gripper Grasp Tofu\nLeftHand Grasp Knife\nKnife Cut Tofu\n"
                                   "Knife FinishedCut Tofu\nGripper Ungrasp Tofu"), grammar=load_grammar(path))
    f = [x.to_penn() for x in parser.forests()]
    assert f[0] == "(EP (E Gripper) (AP (A Grasp1) (O Tofu)))"
    assert f[2] == ("(HP (HP (H LeftHand) (AP (A Grasp2) (O Knife))) (AP (A Cut1) "
                    "(EP (E Gripper) (AP (A Grasp1) (O Tofu)))))")
    assert f[4] == "(HP (H LeftHand) (AP (A Grasp2) (O Knife))) (E Gripper) (O Tofu)"
