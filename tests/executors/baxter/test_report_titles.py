"""A whole plan as a plot title is wrapped, not cut off at the figure's edge (issue 25, demo report)."""
from executors.baxter.report import _wrapped

PLAN = ("Grasp_PoS(LeftHand, knife); Cut(knife, tomato); Grasp_PoP(RightHand, tomato); "
        "Put_on_top(tomato, plate); Ungrasp(RightHand, tomato); Ungrasp(LeftHand, knife)")


def test_long_plan_title_is_wrapped_at_command_boundaries():
    lines = _wrapped(PLAN).split("\n")
    assert len(lines) >= 2 and all(len(ln) <= 90 for ln in lines)
    assert " ".join(lines) == PLAN              # nothing lost, no command split inside its name
    assert _wrapped("") == "" and _wrapped("Cut(knife, tomato)") == "Cut(knife, tomato)"
