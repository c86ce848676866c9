"""The twelve command triples of SPEC §3's kind on the default kitchen (each on a fresh scene)."""
import pytest

from executors.baxter import BaxterExecutor
from reasoner.observations import Plan

TRIPLES = [
    "Grasp_PoS(LH, Knife); Grasp_PrS(RH, Tofu); Cut(Knife, Tofu)",
    "Grasp_PoS(LH, Knife); Grasp_PrS(RH, Cucumber); Chop(Knife, Cucumber)",
    "Grasp_PoS(LH, Spoon); Grasp_PoL(RH, Bowl); Stir(Spoon, Bowl)",
    "Grasp_PoL(LH, Cup); Grasp_Rest(RH, Bowl); Pour(Cup, Bowl)",
    "Grasp_PoS(LH, Spreader); Grasp_PrL(RH, Bread); Spread(Spreader, Bread)",
    "Grasp_PoS(LH, Whisk); Grasp_PoL(RH, Bowl); Mix(Whisk, Bowl)",
    "Grasp_PoP(LH, Salt); Grasp_Rest(RH, Pan); Sprinkle(Salt, Pan)",
    "Grasp_PoS(LH, Knife); Grasp_PrS(RH, Carrot); Peel(Knife, Carrot)",
    "Grasp_PoS(LH, Spatula); Grasp_Rest(RH, Egg); Transfer(Spatula, Egg)",
    "Grasp_PoS(LH, Tongs); Grasp_Rest(RH, Meat); Grip(Tongs, Meat)",
    "Grasp_PrS(LH, Tomato); Grasp_Rest(RH, Plate); Put(Tomato, Plate)",
    "Grasp_PoS(LH, Spatula); Grasp_Rest(RH, Butter); Push(Spatula, Butter)",
]


@pytest.mark.slow
def test_twelve_triples_succeed_in_simulation():
    failures = []
    for text in TRIPLES:
        report = BaxterExecutor().execute(Plan.parse(text))
        failures += [(c.command, c.reason) for c in report.commands if not c.success]
        assert report.details["consequences"], text
    assert failures == []


@pytest.mark.slow
def test_stick_figure_animation(tmp_path):
    report = BaxterExecutor().execute(Plan.parse(TRIPLES[0]), out=str(tmp_path), gif="true")
    assert report.success
    assert (tmp_path / "arms.gif").read_bytes()[:6] == b"GIF89a"
