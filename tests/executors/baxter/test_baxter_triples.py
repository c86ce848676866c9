"""The twelve command triples of SPEC §3's kind on the default kitchen (each on a fresh scene)."""
import pytest

from executors.baxter import BaxterExecutor
from executors.baxter.scene import spec_triples
from reasoner.observations import Plan

TRIPLES = spec_triples()


@pytest.mark.slow
def test_twelve_triples_succeed_in_simulation():
    failures = []
    for text in TRIPLES:
        report = BaxterExecutor().execute(Plan.parse(text), scene="kitchen")
        failures += [(c.command, c.reason) for c in report.commands if not c.success]
        assert report.details["consequences"], text
    assert failures == []


@pytest.mark.slow
def test_stick_figure_animation(tmp_path):
    report = BaxterExecutor().execute(Plan.parse(TRIPLES[0]), scene="kitchen", out=str(tmp_path), gif="true")
    assert report.success
    assert (tmp_path / "arms.gif").read_bytes()[:6] == b"GIF89a"
