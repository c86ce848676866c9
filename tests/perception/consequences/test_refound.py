"""An object a hand hid and the tracker found again (issue 23, task D of round 7): the cases the
detector missed on synth2's H.264 scenes (DEFORM_9004, DEFORM_9006, ASSEMBLE_9000), as
per-frame measures."""
import numpy as np

from perception_plugins.consequences import DetectorConfig, decide
from perception_plugins.consequences.detector import FrameMeasures, _held_area, _scenery
from perception_plugins.consequences.shape import elongation

T = np.linspace(0, 2 * np.pi, 32, endpoint=False)
ROUND = np.stack([10 * np.cos(T), 10 * np.sin(T)], axis=1)


def _ellipse(a):
    return np.stack([10 * a * np.cos(T), 10 / a * np.sin(T)], axis=1)


def _hist(k, n=64):
    h = np.zeros(n)
    h[k] = 1.0
    return h


def _kinds(found):
    return sorted((c.kind.value, c.objects) for c in found)


def _hidden_and_found(new_desc, released=None, at=34):
    """o1 lost under a hand at frame 10, found again as o2 at frame 30 (``new_desc``: what the
    tracker's first segment of it shows); ``released``: o2's first whole view apart from the hand."""
    ms = [FrameMeasures(i) for i in range(60)]
    ms[10] = FrameMeasures(10, (("CONSUME", ("o1",), 9, 1.0),),
                           descriptors={"o1": (_hist(3), (20.0, 20.0), 10.0, ROUND)}, handled=frozenset({"o1"}))
    ms[30] = FrameMeasures(30, (("CREATE", ("o2",), 29, 0.1),), descriptors={"o2": new_desc})
    if released is not None:
        ms[at] = FrameMeasures(at, released={"o2": released})
    return ms


def test_found_again_under_the_hand_is_compared_once_let_go_of():
    """DEFORM_9006 (H.264): the pressed object was found again while the hand still lay on it, a
    partial segment off its centre (half its size, moved 0.8 of it); let go of, it lies in place,
    flattened."""
    partial = (_hist(3), (28.0, 20.0), 5.0, _ellipse(1.05))
    flat = (_hist(3), (21.0, 21.0), 10.0, _ellipse(1.5))
    assert _kinds(decide(_hidden_and_found(partial))) == []
    assert _kinds(decide(_hidden_and_found(partial, flat))) == [("DEFORM", ("o1",))]
    # let go of as it was, it was not deformed; a view let go of long after (past reid_frames) is not its
    assert _kinds(decide(_hidden_and_found(partial, (_hist(3), (21.0, 21.0), 10.0, ROUND)))) == []
    ms = _hidden_and_found(partial) + [FrameMeasures(i) for i in range(60, 140)]
    ms[130] = FrameMeasures(130, released={"o2": flat})
    assert _kinds(decide(ms)) == []


def test_proportions_changed_in_place_are_a_deform():
    """DEFORM_9004 (H.264): pressed flat, found again in place, its shape-context cost 0.34 under
    ``deform``; its proportions changed 1.46 times."""
    pressed = (_hist(3), (21.0, 21.0), 10.0, _ellipse(1.2))
    assert elongation(_ellipse(1.2)) > 1.4
    assert _kinds(decide(_hidden_and_found(pressed))) == [("DEFORM", ("o1",))]
    assert _kinds(decide(_hidden_and_found(pressed), DetectorConfig(deform_aspect=1.0))) == []
    # as round as it was (within the tracker's jitter): the hand only passed over it
    assert _kinds(decide(_hidden_and_found((_hist(3), (21.0, 21.0), 10.0, _ellipse(1.05))))) == []


def test_a_one_frame_leak_does_not_make_an_object_scenery():
    """ASSEMBLE_9000 (H.264): B, found at frame 6 (1,060 pixels; A at the first frame 616), is
    1,840 pixels for one frame as the hand sets A against it: an object, not a patch of table."""
    a = {"o1": 616 ** 0.5}
    sizes = [1060.0] * 60
    sizes[55] = 1840.0
    ms = [FrameMeasures(0, location={"o1": (10.0, 10.0)}, size=a)]
    ms += [FrameMeasures(i, location={"o1": (10.0, 10.0), "o2": (60.0, 10.0)}, size={**a, "o2": s ** 0.5})
           for i, s in enumerate(sizes, start=6)]
    assert _scenery(ms, DetectorConfig(), {}) == set()
    assert _held_area(sizes) == 1060.0
    # a patch of table that kept 1,840 pixels for 5 frames and more is scenery
    sizes[50:56] = [1840.0] * 6
    ms = ms[:1] + [FrameMeasures(i, location={"o1": (10.0, 10.0), "o2": (60.0, 10.0)}, size={**a, "o2": s ** 0.5})
                   for i, s in enumerate(sizes, start=6)]
    assert _scenery(ms, DetectorConfig(), {}) == {"o2"}
