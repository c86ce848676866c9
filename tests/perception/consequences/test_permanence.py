"""Object permanence and edge stability in the consequence decider (issue 23, item 7): the cases
the detector got wrong on the second generator's dev scenes, as per-frame measures."""
from dataclasses import replace

import numpy as np

from perception_plugins.consequences import DetectorConfig, decide
from perception_plugins.consequences.detector import FrameMeasures, Measurer
from perception_plugins.tracking import TrackFrame, hue_saturation
from perception_plugins.tracking.colour import HSV_BINS
from perception_plugins.tracking.tracker import TrackedObject, TrackEvent

SQUARE = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)


def _hist(k, n=64):
    h = np.zeros(n)
    h[k] = 1.0
    return h


def _fm(i, topo=(), desc=None, loc=None, size=None, prox=None, apart=None, handled=()):
    loc = loc or {}
    return FrameMeasures(i, tuple(topo), proximity=prox or {}, location=loc,
                         size=size if size is not None else {k: 10.0 for k in loc},
                         descriptors=desc or {}, handled=frozenset(handled), apart=apart)


def _kinds(found):
    return sorted((c.kind.value, c.objects) for c in found)


def test_lost_and_new_in_place_of_other_colours_is_one_deform_chain():
    """The tracker lost an object changing colour and took it for a new one, twice: one DEFORM."""
    ms = [_fm(i, loc={"o1": (20.0, 20.0)}) for i in range(10)] + [_fm(i) for i in range(10, 60)]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)})
    ms[14] = _fm(14, [("CREATE", ("o2",), 13, 1.0)], {"o2": (_hist(9), (21.0, 20.0), 10.0, SQUARE)})
    ms[22] = _fm(22, [("CONSUME", ("o2",), 21, 1.0)], {"o2": (_hist(10), (21.0, 20.0), 10.0, SQUARE)})
    ms[24] = _fm(24, [("CREATE", ("o3",), 24, 1.0)], {"o3": (_hist(11), (20.0, 21.0), 10.0, SQUARE)})
    found = decide(ms)
    assert _kinds(found) == [("DEFORM", ("o1",))]
    assert found[0].start == 9 and found[0].end == 24
    # far from its place it is another object: a CONSUME and a CREATE (nothing took the first up)
    ms[14] = _fm(14, [("CREATE", ("o2",), 13, 1.0)], {"o2": (_hist(9), (90.0, 20.0), 10.0, SQUARE)})
    ms[22] = ms[24] = _fm(22)
    ms[24] = _fm(24)
    assert _kinds(decide(ms)) == [("CONSUME", ("o1",)), ("CREATE", ("o2",))]


def test_hidden_then_found_in_place_changed_is_a_deform_only_after_a_hand():
    shape2 = np.array([[0, 0], [20, 0], [20, 4], [0, 4]], float)
    ms = [_fm(i) for i in range(40)]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)},
                 handled=("o1",))
    ms[30] = _fm(30, [("CREATE", ("o2",), 29, 0.1)], {"o2": (_hist(3), (21.0, 21.0), 10.0, shape2)})
    assert _kinds(decide(ms)) == [("DEFORM", ("o1",))]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)})
    assert _kinds(decide(ms)) == []          # no hand hid it: the tracker lost and found it again
    # a partial first view (a hand still over it) is no evidence of a new shape
    ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)},
                 handled=("o1",))
    ms[30] = _fm(30, [("CREATE", ("o2",), 29, 0.1)], {"o2": (_hist(3), (21.0, 21.0), 5.0, shape2)})
    assert _kinds(decide(ms)) == []


def test_a_new_piece_of_an_object_that_shrank_for_good_is_a_divide():
    """A hand broke a piece off and carried it away under it; the piece appears far away."""
    big, small = 20.0, 20.0 / np.sqrt(2)
    ms = [_fm(i, loc={"o1": (50.0, 50.0)}, size={"o1": big if i < 30 else small}) for i in range(70)]
    ms[60] = _fm(60, [("CREATE", ("o2",), 59, 0.9)],
                 {"o2": (_hist(3), (200.0, 50.0), small, SQUARE), "o1": (_hist(3), (50.0, 50.0), small, SQUARE)},
                 loc={"o1": (50.0, 50.0), "o2": (200.0, 50.0)}, size={"o1": small, "o2": small})
    found = decide(ms)
    assert _kinds(found) == [("DIVIDE", ("o1", "o2"))]
    assert found[0].start == 30
    # one of another colour is a CREATE; an object that only dipped (a hand over it) gave no piece
    ms[60] = _fm(60, [("CREATE", ("o2",), 59, 0.9)],
                 {"o2": (_hist(8), (200.0, 50.0), small, SQUARE), "o1": (_hist(3), (50.0, 50.0), small, SQUARE)},
                 loc={"o1": (50.0, 50.0), "o2": (200.0, 50.0)}, size={"o1": small, "o2": small})
    assert _kinds(decide(ms)) == [("CREATE", ("o2",))]
    ms = [_fm(i, loc={"o1": (50.0, 50.0)}, size={"o1": small if 30 <= i < 40 else big}) for i in range(70)]
    ms[60] = _fm(60, [("CREATE", ("o2",), 59, 0.9)],
                 {"o2": (_hist(3), (200.0, 50.0), small, SQUARE), "o1": (_hist(3), (50.0, 50.0), big, SQUARE)},
                 loc={"o1": (50.0, 50.0), "o2": (200.0, 50.0)}, size={"o1": big, "o2": small})
    assert _kinds(decide(ms)) == [("CREATE", ("o2",))]


def test_both_hidden_and_found_next_to_each_other_is_an_assemble():
    """A hand put A next to B and hid B while doing it: both were lost and found again."""
    ms = [_fm(i, loc={"o1": (20.0, 20.0), "o2": (120.0, 20.0)}) for i in range(10)] + [_fm(i) for i in range(10, 50)]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)})
    ms[20] = _fm(20, [("CONSUME", ("o2",), 19, 1.0)], {"o2": (_hist(7), (120.0, 20.0), 10.0, SQUARE)})
    ms[30] = _fm(30, [("CREATE", ("o3",), 29, 0.9)], {"o3": (_hist(3), (105.0, 20.0), 10.0, SQUARE)},
                 loc={"o3": (105.0, 20.0)})
    for i in range(32, 40):
        ms[i] = _fm(i, [("CREATE", ("o4",), 31, 0.1)] if i == 32 else (),
                    {"o4": (_hist(7), (120.0, 20.0), 10.0, SQUARE)} if i == 32 else None,
                    loc={"o3": (105.0, 20.0), "o4": (120.0, 20.0)}, prox={("o3", "o4"): 0.8})
    found = decide(ms)
    assert ("ASSEMBLE", ("o1", "o2")) in _kinds(found)
    assert [k for k, _ in _kinds(found)].count("ASSEMBLE") == 1
    a = next(c for c in found if c.kind.value == "ASSEMBLE")
    assert a.start == 9                     # from when A went out of sight


def test_a_flickering_edge_is_one_assemble_and_survives_unseen_frames():
    prox = [0.3, 0.5, 0.7, 0.92, 0.85, 0.95, 0.84, None, None, 0.93, 0.82, 0.95, 0.88, 0.84, 0.92, 0.86, 0.95, 0.84]
    ms = []
    for i, p in enumerate(prox):
        loc = {"o1": (10.0, 10.0)} if p is None else {"o1": (10.0, 10.0), "o2": (30.0, 10.0)}
        ms.append(_fm(i, loc=loc, prox={} if p is None else {("o1", "o2"): p}))
    found = decide(ms, DetectorConfig(settle_frames=0))
    assert _kinds(found) == [("ASSEMBLE", ("o1", "o2"))]
    # without the hysteresis band, each dip under the threshold restarted the count
    assert _kinds(decide(ms, DetectorConfig(edge_hysteresis=0.0, settle_frames=0))) == []


def _moving(apart_from):
    return [FrameMeasures(t, (), speed={"o1": 1.0}, location={"o1": (10.0 + 5 * t, 10.0)}, size={"o1": 5.0},
                          apart=frozenset({"o1"} if t >= apart_from else ())) for t in range(12)]


def test_a_segment_never_apart_from_a_hand_is_not_carried_or_consumed():
    """A pale arm or a hand's shadow the tracker took for an object moves and vanishes with the hand."""
    assert _kinds(decide(_moving(100))) == []
    assert _kinds(decide(_moving(0))) == [("TRANSFER", ("o1",))]
    none = frozenset()
    lost = [_fm(i, loc={"o1": (10.0, 10.0)}, apart=none) for i in range(10)] + [_fm(i, apart=none)
                                                                                for i in range(10, 120)]
    lost[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (10.0, 10.0), 10.0, None)}, apart=none)
    assert _kinds(decide(lost)) == []
    lost[2] = _fm(2, loc={"o1": (10.0, 10.0)}, apart=frozenset({"o1"}))
    assert _kinds(decide(lost)) == [("CONSUME", ("o1",))]


def _obj(oid, mask, hist, occluded=0.0, touching=False, missing=False, born=0):
    ys, xs = np.nonzero(mask)
    return TrackedObject(oid, mask, (float(xs.mean()), float(ys.mean())), float(mask.sum()),
                         (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1), hist, (), born, 1.0,
                         occluded, touching, hist, missing)


def test_a_lost_object_is_remembered_by_its_last_whole_view():
    """Its colours under a hand's edge and shadow are not what re-identifies it."""
    nb = int(np.prod(HSV_BINS))
    whole, shaded = np.zeros(nb), np.zeros(nb)
    whole[5] = 1.0
    shaded[5], shaded[nb - 1] = 0.5, 0.5
    mask = np.zeros((60, 80), bool)
    mask[20:40, 20:40] = True
    half = mask.copy()
    half[:, 30:] = False
    m = Measurer((80, 60))
    m.add(TrackFrame(0, (_obj("o1", mask, whole),), ()))
    m.add(TrackFrame(1, (_obj("o1", half, shaded, occluded=0.5, touching=True),), ()))
    fm = m.add(TrackFrame(2, (), (TrackEvent("lost", ("o1",), (), 2, 1),)))
    hist, _, size, _ = fm.descriptors["o1"]
    assert np.allclose(hist, hue_saturation(whole))
    assert size == 20.0                     # its size before the hand hid part of it
    assert "o1" in fm.handled               # a hand touched it just before it was lost


def test_edges_of_a_settling_segment_do_not_count():
    """A new segment grows to its object's outline over its first frames (on the real clips it
    touched and left its neighbours: ASSEMBLE/DIVIDE in the first 30 frames)."""
    prox = [0.3] * 6 + [0.95] * 6 + [0.3] * 30 + [0.95] * 6
    ms = [_fm(i, loc={"o1": (10.0, 10.0), "o2": (30.0, 10.0)}, prox={("o1", "o2"): p}) for i, p in enumerate(prox)]
    found = decide(ms)
    assert _kinds(found) == [("ASSEMBLE", ("o1", "o2"))] and found[0].start == 42
    assert len(decide(ms, DetectorConfig(settle_frames=0))) == 3


def test_touches_border():
    from perception_plugins.consequences.detector import touches_border
    from reasoner.observations import Consequence
    ms = [FrameMeasures(i, (), border=frozenset({"o2"} if i == 5 else ())) for i in range(10)]
    assert touches_border(Consequence(kind="TRANSFER", objects=("o2",), start=3, end=6), ms)
    assert not touches_border(Consequence(kind="TRANSFER", objects=("o2",), start=6, end=9), ms)
    assert not touches_border(Consequence(kind="TRANSFER", objects=("o1",), start=0, end=9), ms)
    mask = np.zeros((60, 80), bool)
    mask[0:10, 30:40] = True                     # at the top border
    m = Measurer((80, 60))
    fm = m.add(TrackFrame(0, (_obj("o1", mask, np.ones(int(np.prod(HSV_BINS))) / 256),), ()))
    assert fm.border == {"o1"}


def _pair(prox, apart):
    """Two objects whose edge appears after they settled; ``apart``: the ids seen with no hand."""
    return [_fm(i, loc={"o1": (10.0, 10.0 + (2 * i if i < 30 else 60)), "o2": (30.0, 80.0)},
                prox={("o1", "o2"): p}, apart=frozenset(apart)) for i, p in enumerate(prox)]


def test_an_edge_of_a_segment_never_apart_from_a_hand_is_the_hands():
    """Real clips (a laptop's screen and keyboard on a skin-coloured table, a sliver of background
    beside an arm): an edge appearing or vanishing beside a segment no one saw apart from a hand
    is no ASSEMBLE or DIVIDE of objects."""
    prox = [0.3] * 30 + [0.95] * 10
    assert _kinds(decide(_pair(prox, {"o1", "o2"}))) == [("ASSEMBLE", ("o1", "o2"))]
    assert _kinds(decide(_pair(prox, {"o1"}))) == []
    vanish = [0.95] * 30 + [0.3] * 10
    assert _kinds(decide(_pair(vanish, {"o1", "o2"}))) == [("DIVIDE", ("o1", "o2"))]
    assert _kinds(decide(_pair(vanish, {"o2"}))) == []


def _changing(apart):
    return [FrameMeasures(t, (), appearance={"o1": 0.0 if t < 10 else 0.6}, location={"o1": (10.0, 10.0)},
                          size={"o1": 5.0}, apart=frozenset(apart)) for t in range(30)]


def test_a_deform_needs_the_object_seen_apart_from_a_hand():
    assert _kinds(decide(_changing({"o1"}))) == [("DEFORM", ("o1",))]
    assert _kinds(decide(_changing(()))) == []


def test_a_create_needs_the_new_object_seen_apart_from_a_hand():
    """A pale arm the skin model missed, cut into segments that come and go with the hand, is
    no CREATE: a hand sets down what it brings and lets go of it."""
    def scene(apart_from):
        ms = [_fm(i, apart=frozenset()) for i in range(10)]
        ms += [_fm(i, loc={"o2": (40.0, 40.0)}, apart=frozenset({"o2"} if i >= apart_from else ()))
               for i in range(10, 40)]
        ms[12] = _fm(12, [("CREATE", ("o2",), 10, 0.9)], {"o2": (_hist(4), (40.0, 40.0), 10.0, SQUARE)},
                     {"o2": (40.0, 40.0)}, apart=frozenset())
        return ms
    assert _kinds(decide(scene(20))) == [("CREATE", ("o2",))]
    assert _kinds(decide(scene(100))) == []


def test_a_merge_of_a_settling_segment_is_no_assemble():
    """Real clip (letter blocks on a gridded mat): segments leaking over the mat merged in a
    cascade (o4 + o5 -> o11 at frame 5, o1 + o11 -> o12 at frame 7); nothing was put together."""
    def scene(born):
        ms = [_fm(i, loc={"o1": (10.0, 10.0)} | ({"o2": (20.0, 10.0)} if i >= born else {}))
              for i in range(60)]
        ms[born + 25] = _fm(born + 25, [("ASSEMBLE", ("o1", "o2", "o3"), born + 24, 1.0)],
                            loc={"o3": (15.0, 10.0)})
        return ms
    assert _kinds(decide(scene(0))) == [("ASSEMBLE", ("o1", "o2", "o3"))]      # both there from the start
    assert _kinds(decide(scene(10))) == [("ASSEMBLE", ("o1", "o2", "o3"))]     # o2 tracked 24 frames
    late = scene(10)
    late[20] = _fm(20, [("ASSEMBLE", ("o1", "o2", "o3"), 19, 1.0)], loc={"o3": (15.0, 10.0)})
    late[35] = _fm(35, loc={"o3": (15.0, 10.0)})
    assert _kinds(decide(late)) == []                                         # o2 tracked 9 frames


def test_a_piece_or_merge_is_not_seen_apart_in_the_frame_it_is_born_in():
    """The tracker makes a split's pieces and a merge with no hand test (synth2 dev: a pale arm's
    segments merged read as 'apart' for one frame, and then carried and consumed)."""
    hist = np.ones(int(np.prod(HSV_BINS))) / 256
    mask = np.zeros((60, 80), bool)
    mask[20:40, 20:40] = True
    m = Measurer((80, 60))
    assert m.add(TrackFrame(0, (_obj("o1", mask, hist, born=0),), ())).apart == {"o1"}     # in view at the start
    fm = m.add(TrackFrame(1, (_obj("o1", mask, hist, born=0), _obj("o2", mask, hist, born=1)), ()))
    assert fm.apart == {"o1"}
    assert m.add(TrackFrame(2, (_obj("o2", mask, hist, born=1),), ())).apart == {"o2"}


def test_what_was_never_let_go_of_was_not_created_nor_carried():
    """A segment that appeared with the hand and moved with it (the cups clip's ball, still
    held as the cup was lifted) is neither created nor carried: the created objects' exemption
    from the apart test holds for CREATEs that count only."""
    def scene(apart):
        ms = [FrameMeasures(i, (), apart=frozenset()) for i in range(10)]
        ms += [FrameMeasures(i, (), speed={"o2": 1.0}, location={"o2": (10.0 + 5 * i, 10.0)}, size={"o2": 5.0},
                             apart=frozenset(apart)) for i in range(10, 30)]
        ms[10] = FrameMeasures(10, (("CREATE", ("o2",), 9, 1.0),), location={"o2": (60.0, 10.0)}, size={"o2": 5.0},
                               descriptors={"o2": (_hist(4), (60.0, 10.0), 5.0, SQUARE)}, apart=frozenset(apart))
        return ms
    assert _kinds(decide(scene({"o2"}))) == [("CREATE", ("o2",)), ("TRANSFER", ("o2",))]
    assert _kinds(decide(scene(()))) == []


def test_a_pair_found_again_after_an_assemble_is_not_assembled_twice():
    """synth2 dev (MJPG 15): a hand put A to B and hid both; re-found as new segments (one
    ASSEMBLE), whose edge then appeared once they settled, 20 frames later: the same two objects,
    still attached, not a second ASSEMBLE."""
    ms = [_fm(i, loc={"o1": (20.0, 20.0), "o2": (120.0, 20.0)}) for i in range(10)] + [_fm(i) for i in range(10, 90)]
    ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)})
    ms[20] = _fm(20, [("CONSUME", ("o2",), 19, 1.0)], {"o2": (_hist(7), (120.0, 20.0), 10.0, SQUARE)})
    ms[30] = _fm(30, [("CREATE", ("o3",), 29, 0.9)], {"o3": (_hist(3), (105.0, 20.0), 10.0, SQUARE)},
                 loc={"o3": (105.0, 20.0)})
    for i in range(32, 90):
        ms[i] = _fm(i, [("CREATE", ("o4",), 31, 0.1)] if i == 32 else (),
                    {"o4": (_hist(7), (120.0, 20.0), 10.0, SQUARE)} if i == 32 else None,
                    loc={"o3": (105.0, 20.0), "o4": (120.0, 20.0)},
                    prox={("o3", "o4"): 0.8 if i < 40 else 0.3 if i < 65 else 0.95})
    found = decide(ms)
    assert [k for k, _ in _kinds(found)].count("ASSEMBLE") == 1
    # two objects the hand did not bring together: their edge appearing is an ASSEMBLE
    ms[30] = _fm(30, [("CREATE", ("o3",), 29, 0.9)], {"o3": (_hist(5), (105.0, 20.0), 10.0, SQUARE)},
                 loc={"o3": (105.0, 20.0)})
    ms[32] = replace(ms[32], descriptors={"o4": (_hist(6), (120.0, 20.0), 10.0, SQUARE)})
    found = decide(ms)
    assert ("ASSEMBLE", ("o3", "o4")) in _kinds(found)
    assert not any(k == "ASSEMBLE" and set(o) == {"o1", "o2"} for k, o in _kinds(found))


def test_the_change_of_an_object_taken_for_a_new_one_goes_on_as_one_deform():
    """synth2 dev (MJPG 8): an object changing colour was lost and found in its place as a new
    segment (a DEFORM chain); its colour kept changing, which the new segment's appearance shows
    once it settled: the same DEFORM, not a second one."""
    ms = [_fm(i, loc={"o1": (20.0, 20.0)}) for i in range(37)]
    ms.append(_fm(37, [("CONSUME", ("o1",), 36, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)}))
    ms += [_fm(i) for i in (38, 39)]
    ms.append(_fm(40, [("CREATE", ("o4",), 39, 1.0)], {"o4": (_hist(9), (20.0, 21.0), 10.0, SQUARE)},
                  loc={"o4": (20.0, 21.0)}))
    ms += [replace(_fm(i, loc={"o4": (20.0, 21.0)}), appearance={"o4": 0.6 if 60 <= i <= 72 else 0.0})
           for i in range(41, 96)]
    found = decide(ms)
    assert _kinds(found) == [("DEFORM", ("o1",))]
    assert found[0].start == 36 and found[0].end == 72


def test_two_pieces_of_a_division_are_in_view_at_once():
    """synth2 dev (H.264 4): an object carried under a hand was found as a small part of it, lost
    again, and found whole beside another object: one object found twice (the second finding
    goes on from the first), not two pieces of a DIVIDE."""
    def scene(second_from, first_until):
        small = 10.0 / np.sqrt(2.2)
        ms = [_fm(i, loc={"o1": (20.0, 20.0)}) for i in range(10)] + [_fm(i) for i in range(10, 90)]
        ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)})
        for i in range(20, 90):
            loc = {}
            if i <= first_until:
                loc["o2"] = (60.0, 20.0)
            if i >= second_from:
                loc["o3"] = (90.0, 20.0)
            topo, desc = (), None
            if i == 20:
                topo, desc = [("CREATE", ("o2",), 19, 0.1)], {"o2": (_hist(3), (60.0, 20.0), small, SQUARE)}
            elif i == second_from:
                topo, desc = [("CREATE", ("o3",), i - 1, 0.1)], {"o3": (_hist(3), (90.0, 20.0), small, SQUARE)}
            ms[i] = _fm(i, topo, desc, loc=loc)
        return [c.kind.value for c in decide(ms)]
    assert scene(30, 80) == ["DIVIDE"]               # both in view from frame 30 to 80
    assert "DIVIDE" not in scene(60, 45)             # the first lost at 45, the second found at 60


def test_a_lost_object_a_neighbour_took_in_was_put_to_it():
    """synth2 dev (ASSEMBLE 11, both codecs): A was lost as the hand took it, carried under the
    hand and set down against B, whose segment took A in (B's area grew by A's for good): an
    ASSEMBLE, not a CONSUME of A."""
    def scene(grown):
        ms = []
        for i in range(100):
            loc = {"o2": (60.0, 20.0)} | ({"o1": (20.0, 20.0)} if i < 10 else {})
            size = {"o2": 10.0 if i < 50 else grown} | ({"o1": 10.0} if i < 10 else {})
            ms.append(_fm(i, loc=loc, size=size))
        ms[10] = _fm(10, [("CONSUME", ("o1",), 9, 1.0)], {"o1": (_hist(3), (20.0, 20.0), 10.0, SQUARE)},
                     loc={"o2": (60.0, 20.0)}, size={"o2": 10.0})
        return decide(ms)
    found = scene(np.sqrt(200.0))
    assert _kinds(found) == [("ASSEMBLE", ("o1", "o2"))]
    assert (found[0].start, found[0].end) == (9, 50)
    assert _kinds(scene(10.0)) == [("CONSUME", ("o1",))]            # nothing took it in
    assert _kinds(scene(np.sqrt(500.0))) == [("CONSUME", ("o1",))]   # B's segment leaked: 4 times A's area


def test_a_centroid_moved_by_a_hand_covering_half_the_object_is_no_transfer():
    """synth2 dev (MJPG DEFORM 9): a hand pressing a yellow bar covered half of it; the segment
    shrank to what was left, its centroid moved by half its size in a frame, and the speed (a
    mean over 3 frames) was high for 3 frames: not a carry."""
    def scene(halved):
        ms = []
        for t in range(30):
            small = halved and t >= 10
            x = 10.0 + (6.0 if small else 0.0) + (0.0 if halved else 4.0 * t)
            ms.append(FrameMeasures(t, (), speed={"o1": 1.0 if (not halved or 10 <= t <= 12) else 0.0},
                                    location={"o1": (x, 10.0)}, size={"o1": 7.0 if small else 10.0},
                                    apart=frozenset({"o1"})))
        return _kinds(decide(ms))
    assert scene(False) == [("TRANSFER", ("o1",))]       # carried at a steady size
    assert scene(True) == []


def test_a_patch_of_table_taken_up_late_takes_part_in_nothing():
    """synth2 dev (MJPG TRANSFER 14, DIVIDE 17; H.264 DIVIDE 8): the tracker took up a patch of the
    table (3,000-17,000 pixels beside objects under 1,100) after the first frame; its centroid
    slid (TRANSFER), it was lost (CONSUME), a carried object came back beside it (ASSEMBLE)."""
    def scene(area, appeared):
        side = float(np.sqrt(area))
        ms = [_fm(i, loc={"o1": (20.0, 20.0)}, size={"o1": 30.0}, apart=frozenset({"o1"})) for i in range(20)]
        for i in range(20, 80):
            ms.append(FrameMeasures(i, (("CREATE", ("o2",), 19, appeared),) if i == 20 else (),
                                    speed={"o2": 1.0 if 40 <= i < 60 else 0.0},
                                    location={"o1": (20.0, 20.0), "o2": (100.0 + (3.0 * (i - 40) if 40 <= i < 60 else
                                                                               0.0 if i < 40 else 60.0), 50.0)},
                                    size={"o1": 30.0, "o2": side},
                                    descriptors={"o2": (_hist(4), (100.0, 50.0), side, SQUARE)} if i == 20 else {},
                                    apart=frozenset({"o1", "o2"})))
        ms.append(_fm(80, [("CONSUME", ("o2",), 79, 1.0)], {"o2": (_hist(4), (160.0, 50.0), side, SQUARE)},
                      loc={"o1": (20.0, 20.0)}, size={"o1": 30.0}, apart=frozenset({"o1"})))
        ms += [_fm(i, loc={"o1": (20.0, 20.0)}, size={"o1": 30.0}, apart=frozenset({"o1"})) for i in range(81, 200)]
        return sorted(c.kind.value for c in decide(ms))
    assert scene(900.0, 0.02) == ["CONSUME", "TRANSFER"]      # an object the first look missed
    assert scene(5000.0, 0.02) == []                          # the table: 5.6 times the largest object
    assert scene(5000.0, 0.9) == ["CONSUME", "CREATE", "TRANSFER"]   # brought in: its place changed


def test_a_change_in_one_step_no_hand_made_is_the_light_not_a_deform():
    """synth2 dev (H.264 CREATE 8, DIVIDE 6, CREATE 14): a bystander's colours stepped at one frame
    (against 10 frames before, the measure stayed at 0.37-0.42 for 9-10 frames): no DEFORM. A
    change going on longer (a tint over 30 frames: the measure up for 36), or with a hand on it,
    is one."""
    def scene(last, touched, level=0.4):
        return _kinds(decide([FrameMeasures(t, (), appearance={"o1": level if 30 <= t <= last else 0.05},
                                            location={"o1": (10.0, 10.0)}, size={"o1": 10.0},
                                            apart=frozenset(() if touched and 25 <= t <= 45 else {"o1"}))
                              for t in range(80)]))
    assert scene(39, False) == []
    assert scene(39, True) == [("DEFORM", ("o1",))]
    assert scene(65, False) == [("DEFORM", ("o1",))]
    # a strong change in one step is the object's colour (synth2 5003: a tint whose hue crossed
    # the histogram's bins within 10 frames, the measure at 1.0)
    assert scene(39, False, level=1.0) == [("DEFORM", ("o1",))]


def test_an_object_carried_and_set_down_at_another_is_assembled_to_it():
    """synth2 dev (ASSEMBLE 14, MJPG and H.264): A was carried to B and set down against it; the
    segments' borders stayed 6-7 pixels apart (proximity 0.80-0.87, under the edge's 0.9): A hand
    put it there, so "at" is the hysteresis band, as for an object found again."""
    def scene(settled, held=12):
        ms = []
        for t in range(90):
            x = 10.0 + 4.0 * min(max(t - 20, 0), 20)          # carried from frame 20 to 40
            carried = 20 <= t <= 40
            p = 0.3 if t < 40 else settled if t < 40 + held else 0.3
            ms.append(FrameMeasures(t, (), proximity={("o1", "o2"): p}, speed={"o1": 1.0 if carried else 0.0,
                                                                                "o2": 0.0},
                                    location={"o1": (x, 10.0), "o2": (100.0, 10.0)}, size={"o1": 10.0, "o2": 10.0},
                                    apart=frozenset({"o1", "o2"})))
        return _kinds(decide(ms))
    assert scene(0.84) == [("ASSEMBLE", ("o1", "o2")), ("TRANSFER", ("o1",))]
    assert scene(0.5) == [("TRANSFER", ("o1",))]                  # set down near B, not at it
    assert scene(0.84, held=2) == [("TRANSFER", ("o1",))]        # at it for two frames only


def test_an_event_decided_again_with_more_frames_is_reported_once(monkeypatch):
    """synth2 7002 (MJPG): the online decider reported ASSEMBLE(o1, o2) 56-68 (a set-down) and,
    at the video's end, decided with every loss settled, the same pair's edge 65-68: one event."""
    import perception_plugins.consequences.detector as det
    from reasoner.observations import Consequence
    first = Consequence(kind="ASSEMBLE", objects=("o1", "o2"), start=56, end=68, score=1.0)
    again = Consequence(kind="ASSEMBLE", objects=("o2", "o1"), start=65, end=68, score=1.0)
    later = Consequence(kind="ASSEMBLE", objects=("o1", "o2"), start=120, end=130, score=1.0)
    monkeypatch.setattr(det, "decide", lambda ms, config, final: [again, later] if final else [first])
    od = det.OnlineDecider(every=1)
    out = [c for t in range(100) for c in od.add(FrameMeasures(t, ()))] + od.finish()
    assert [(c.start, c.end) for c in out] == [(56, 68), (120, 130)]
