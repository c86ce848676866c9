"""The lab's names on the synthetic kitchen episodes: an ASSEMBLE of a tool with its patient
under an abstained name is the tool action's contact.

(A grasp named from the whole touched object region over its first frames, f13b34f, named two
more of the ten 120-frame episodes but abstained on the 72-frame episode of
test_pipelines.test_lab_pipeline_yields_an_ordered_triplet_stream and on one it named before:
reverted, the case stays open in issue 23's note.)"""


def test_a_tool_touching_its_patient_is_the_tool_action_not_an_assemble():
    """Regression (kitchen episodes, consequences on: 22 extra Assemble/FinishedAssemble
    triplets): the tracker's knife blade, its name abstained, touching the cucumber it cuts, and
    the knife's handle tracked apart, were ASSEMBLEs because only {tool, patient} by name matched."""
    from perception_plugins.pipelines.lab import tool_contact
    assert tool_contact({"Knife", "Cucumber"}, "Knife", "Cucumber")
    assert tool_contact({"Cucumber", "unknown_o3_white_long"}, "Knife", "Cucumber")
    assert tool_contact({"unknown_o1_black_long", "Knife"}, "Knife", "Cucumber")
    assert not tool_contact({"Cup", "Cucumber"}, "Knife", "Cucumber")              # a named third object
    assert not tool_contact({"unknown_o1_red_round", "unknown_o2_grey_square"}, "Knife", "Cucumber")
    assert not tool_contact({"Cucumber"}, "Knife", "Cucumber")
