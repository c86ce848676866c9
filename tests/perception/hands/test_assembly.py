from reasoner.macfg import parse_triplets
from reasoner.observations import Consequence, Hand, Triplet
from perception_plugins.pipelines.assembly import (HandEventObs, ToolAction, assemble_triplets, score_triplets,
                                                   with_destructive_partners)


def _events():
    return [HandEventObs(Hand.LEFT, "Grasp", "Knife", 10), HandEventObs(Hand.RIGHT, "Grasp", "Eggplant", 20),
            HandEventObs(Hand.RIGHT, "Ungrasp", "Eggplant", 70), HandEventObs(Hand.LEFT, "Ungrasp", "Knife", 80)]


def test_assembly_orders_and_adds_destructive_partners():
    out = assemble_triplets(_events(), [ToolAction("Knife", "Cut", "Eggplant", 30, 60)])
    assert [str(t) for t in out] == ["LeftHand Grasp Knife", "RightHand Grasp Eggplant", "Knife Cut Eggplant",
                                     "Knife FinishedCut Eggplant", "RightHand Ungrasp Eggplant",
                                     "LeftHand Ungrasp Knife"]
    assert out[2].start == 30 and out[2].end == 60 and out[3].start == 60
    # the stream is what the on-line MACFG parser consumes: it ends with four separate leaves (SPEC §2)
    parser = parse_triplets(out)
    assert len(parser.history) == 6


def test_same_frame_order_and_assemble_from_consequences():
    events = [HandEventObs(Hand.LEFT, "Ungrasp", "Knife", 40), HandEventObs(Hand.LEFT, "Grasp", "Knife", 5)]
    out = assemble_triplets(events, [ToolAction("Knife", "Saw", "Plank", 10, 40)],
                            [Consequence(kind="ASSEMBLE", objects=("PlankA", "PlankB"), start=50, end=55)])
    assert [t.action for t in out] == ["Grasp", "Saw", "FinishedSaw", "Ungrasp", "Assemble", "FinishedAssemble"]


def test_scoring_rules():
    truth = [Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=10, end=10),
             Triplet(subject="Knife", action="Cut", patient="Eggplant", start=30, end=60)]
    full = with_destructive_partners(truth)
    assert [str(t) for t in full][-1] == "Knife FinishedCut Eggplant" and full[-1].start == 60
    det = [Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=24, end=24),
           Triplet(subject="Knife", action="Cut", patient="Eggplant", start=50, end=90),
           Triplet(subject="Knife", action="FinishedCut", patient="Eggplant", start=90, end=90),
           Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=12, end=12)]
    s = score_triplets(det, full, tolerance=15)
    assert (s.correct, s.detected, s.truth) == (2, 4, 3)        # FinishedCut 30 frames late; one Grasp is a duplicate
    assert score_triplets([], full).precision == 0.0
