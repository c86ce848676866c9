"""Issue 23 §1: the hand detector's views (``perception_plugins.realhands.detect``) that find hands the
whole-image landmarker misses: the body pose run again on windows (``posewin``), small hands, and hands
behind another hand (``behind``). The models are stood in for: these tests need neither MediaPipe nor the
real photographs."""
from __future__ import annotations

import pytest

np = pytest.importorskip("numpy")
cv2 = pytest.importorskip("cv2")

from perception_plugins.realhands import detect as det
from perception_plugins.realhands.landmarker import RawHand
from reasoner.observations import Hand


def _person(wrists, torso=((100, 40), (140, 40), (105, 110), (135, 110))):
    """33 pose landmarks: the shoulders and hips at ``torso`` (seen), the hands of ``wrists`` (15/16 →
    x, y, visibility: wrist, and the pinky, index and thumb points 10 px up from it), the rest unseen."""
    lm = np.zeros((33, 3))
    for i, (x, y) in zip(det._TORSO, torso):
        lm[i] = (x, y, 0.99)
    for wrist, (x, y, vis) in wrists.items():
        lm[wrist] = (x, y, vis)
        for k, dx in zip((2, 4, 6), (-3.0, 3.0, -6.0)):
            lm[wrist + k] = (x + dx, y - 10, vis)
    return lm


def _coded_image(h, w):
    """An RGB image whose pixels spell their own (x, y): a window cut from it says where it was cut."""
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([x & 255, y & 255, (x >> 8) | ((y >> 8) << 4)], axis=-1).astype(np.uint8)


def _origin(window):
    p = window[0, 0].astype(int)
    return p[0] + ((p[2] & 15) << 8), p[1] + ((p[2] >> 4) << 8)


class _WindowPose:
    """Stands in for ``PoseLandmarker`` on a ``_coded_image``: the people of ``people`` whose seen landmarks
    all fall inside the image it is given (the whole image or a window of it), in that image's pixels, as a
    pose model sees them; ``seen`` records ((x0, y0), (height, width)) of every image it was given."""

    def __init__(self, people):
        self.people, self.seen = people, []

    def persons(self, rgb, max_persons):
        x0, y0 = _origin(rgb)
        self.seen.append(((x0, y0), rgb.shape[:2]))
        out = []
        for lm in self.people:
            local = lm - np.array([x0, y0, 0.0])
            inside = (local[:, 0] >= 0) & (local[:, 0] < rgb.shape[1]) & (local[:, 1] >= 0) & (local[:, 1] < rgb.shape[0])
            if inside[lm[:, 2] > 0].all():
                out.append(local)
        return out[:max_persons]


class _NoHandCrop:
    """Stands in for ``CropLandmarker``: the keypoint model finds nothing (a gloved or tiny hand)."""

    def __call__(self, crop):
        return None


def _window_detector(pose, passes=("full", "pose", "posewin")):
    d = det.HandDetector.__new__(det.HandDetector)
    d.passes, d.pose_landmarker, d.crop_landmarker = passes, pose, _NoHandCrop()
    return d


def test_posewin_finds_a_person_the_whole_image_missed_in_image_pixels():
    h, w = 200, 300
    rgb = _coded_image(h, w)
    # the whole image sees both people; the first one's wrist is also seen by every window holding it: one
    # hand for each wrist, not one per window
    first = _person({16: (120, 100, 0.95)})
    second = _person({15: (250, 170, 0.9)}, torso=((230, 130), (260, 130), (232, 175), (258, 175)))
    pose = _WindowPose([first, second])
    hands = _window_detector(pose)._pose_hands(rgb, ())
    assert pose.seen[0] == ((0, 0), (h, w)) and len(pose.seen) == 1 + len(det.POSE_WINDOWS)
    assert sorted(hd.side for hd in hands) == [Hand.LEFT, Hand.RIGHT]
    # the second person cut by the whole image's pose call (here: only the windows see it) is found in image pixels
    pose = _WindowPose([second])
    only = _window_detector(pose, ("full", "posewin"))._pose_hands(rgb, ())
    assert all(shape != (h, w) for _, shape in pose.seen) and len(pose.seen) == len(det.POSE_WINDOWS)
    assert len(only) == 1 and only[0].side == Hand.LEFT and only[0].view == "pose" and only[0].keypoints is None
    x0, y0, x1, y1 = only[0].box
    assert x0 < 250 < x1 and y0 < 165 < y1


def test_pose_alone_runs_only_on_the_whole_image():
    rgb = _coded_image(200, 300)
    pose = _WindowPose([_person({16: (120, 100, 0.95)})])
    hands = _window_detector(pose, ("full", "pose"))._pose_hands(rgb, ())
    assert pose.seen == [((0, 0), (200, 300))] and [hd.side for hd in hands] == [Hand.RIGHT]


def test_same_person_compares_shoulders_and_hips():
    a = _person({})
    b = a.copy()
    b[:, :2] += 5.0                                         # 5 px off, torso 70 px tall: the same person
    c = a.copy()
    c[:, :2] += 40.0                                        # beside it: another
    assert det._same_person(a, b) and not det._same_person(a, c)


def _raw(pts, score=0.9, side=Hand.LEFT):
    kp = np.concatenate([pts, np.zeros((21, 1))], axis=1)
    return RawHand(kp, np.zeros((21, 3)), side, score)


def _hand(x, y, size, seed=0):
    rng = np.random.default_rng(seed)
    return np.array([x, y]) + rng.uniform(0, size, size=(21, 2))


def test_a_hand_over_min_hand_px_is_kept_and_one_under_it_dropped():
    big = _hand(50, 50, det.MIN_HAND_PX + 2)
    small = _hand(150, 50, det.MIN_HAND_PX - 6, seed=1)
    found = [(view, _raw(pts + 0.2 * k), pts + 0.2 * k, 0.95) for pts in (big, small)
             for k, view in enumerate(("full", "tiles"))]
    hands = det._merge(found, 300, 200)
    assert len(hands) == 1 and hands[0].box[0] < 60


class _RedHands:
    """Stands in for ``Landmarker`` on a ``_hand_image``: a "hand" wherever a view shows a red region of at
    least 200 pixels, its 21 keypoints on a 7 × 3 grid over the region's extent in the *image* (the view's
    pixels spell where they came from, so a keypoint is the same point of the hand in every turned view, as
    the model's are); ``views`` limits how many calls may see anything."""

    def __init__(self, score=0.9, views=99):
        self.score, self.views, self.calls = score, views, 0

    def __call__(self, rgb):
        self.calls += 1
        if self.calls > self.views:
            return []
        n, labels = cv2.connectedComponents((rgb[..., 0] > 200).astype(np.uint8))
        out = []
        for i in range(1, n):
            ys, xs = np.nonzero(labels == i)
            if len(xs) < 200:
                continue
            ox, oy = rgb[ys, xs, 1].astype(float), rgb[ys, xs, 2].astype(float)
            gx, gy = np.meshgrid(np.linspace(ox.min(), ox.max(), 7), np.linspace(oy.min(), oy.max(), 3))
            near = [int(np.argmin((ox - tx) ** 2 + (oy - ty) ** 2)) for tx, ty in zip(gx.ravel(), gy.ravel())]
            out.append(_raw(np.stack([xs[near], ys[near]], axis=1).astype(float), self.score))
        return out


def _hand_image(*rects):
    """A 240 × 250 RGB image, black but for red rectangles (x0, y0, x1, y1) whose green and blue channels
    spell each pixel's x and y."""
    rgb = np.zeros((240, 250, 3), np.uint8)
    y, x = np.mgrid[0:240, 0:250]
    for x0, y0, x1, y1 in rects:
        rgb[y0:y1, x0:x1, 0] = 255
        rgb[y0:y1, x0:x1, 1] = x[y0:y1, x0:x1]
        rgb[y0:y1, x0:x1, 2] = y[y0:y1, x0:x1]
    return rgb


def _grid_hand(x0, y0, x1, y1):
    gx, gy = np.meshgrid(np.linspace(x0, x1, 7), np.linspace(y0, y1, 3))
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    return det.DetectedHand(Hand.RIGHT, det._box(pts, 250, 240), pts, np.zeros((21, 3)), 0.99, 5, "full")


def _behind_detector(landmarker):
    d = det.HandDetector.__new__(det.HandDetector)
    d.passes, d.landmarker = ("full", "behind"), landmarker
    return d


def test_behind_finds_a_hand_partly_hidden_by_a_found_one():
    # the hand behind (its right part under the front one) and the front hand (found: its keypoints cover it)
    rgb = _hand_image((40, 110, 110, 190), (100, 90, 160, 200))
    front = _grid_hand(100, 90, 159, 199)
    lm = _RedHands()
    (hand,) = _behind_detector(lm)._behind_hands(rgb, (front,))
    assert lm.calls == len(det.CROP_ANGLES) and hand.view == "behind" and hand.votes == len(det.CROP_ANGLES)
    x0, y0, x1, y1 = hand.box
    assert x0 <= 45 and 85 <= x1 <= 110 and y0 <= 115 and y1 >= 185       # the part of it that shows
    # seen by one view only: not kept (one view alone saw a forearm above a hand on a chair back)
    assert _behind_detector(_RedHands(views=1))._behind_hands(rgb, (front,)) == ()
    # two views under BEHIND_SCORE: not kept
    assert _behind_detector(_RedHands(score=det.BEHIND_SCORE - 0.1))._behind_hands(rgb, (front,)) == ()


def test_behind_keeps_no_finger_left_at_the_hull_and_no_hand_found_already():
    rgb = _hand_image((100, 90, 160, 200), (75, 140, 100, 165))    # a piece beside the front hand: 1/4 its size
    front = _grid_hand(100, 90, 159, 199)
    assert _behind_detector(_RedHands())._behind_hands(rgb, (front,)) == ()
    # a second hand another view found already is not found again
    rgb = _hand_image((100, 90, 160, 200), (20, 110, 90, 190))
    other = _grid_hand(20, 110, 89, 189)
    assert _behind_detector(_RedHands())._behind_hands(rgb, (front, other)) == ()
    (again,) = _behind_detector(_RedHands())._behind_hands(rgb, (front,))
    assert det._same_hand(again.keypoints, other.keypoints)


def test_share_on_counts_keypoints_off_the_image_as_off_the_mask():
    mask = np.zeros((10, 10), np.uint8)
    mask[:, :5] = 1
    pts = np.array([[1.0, 1.0], [8.0, 8.0], [-3.0, 2.0], [2.0, 40.0]] + [[7.0, 7.0]] * 17)
    assert det._share_on(mask, pts) == pytest.approx(1 / 21)


def _kp_hand(wrist, size=40.0, side=Hand.RIGHT, score=0.5):
    """A found hand whose wrist keypoint is at ``wrist``, its keypoints spread ``size`` pixels above it."""
    x, y = wrist
    pts = np.array([[x, y]] + [[x - size / 2 + size * (k % 5) / 4, y - size * (1 + k // 5) / 4] for k in range(20)])
    return det.DetectedHand(side, det._box(pts, 1000, 1000), pts, np.zeros((21, 3)), score, 3, "full")


def test_pose_sides_takes_the_pose_wrists_side_where_the_keypoint_model_could_not_tell():
    # messi5.jpg: his left hand (image right) came out RightHand at 0.50; the body pose's left wrist is at it
    person = _person({15: (300, 200, 0.9), 16: (100, 200, 0.95)})
    unsure = _kp_hand((302, 203), score=0.5)
    sure = _kp_hand((102, 198), side=Hand.LEFT, score=0.97)           # a confident handedness stays
    (a, b) = det._pose_sides((unsure, sure), [person])
    assert a.side == Hand.LEFT and a.side_from == "pose" and a.box == unsure.box
    assert b.side == Hand.LEFT and b.side_from == "landmarker"
    # a hand away from every pose wrist keeps its side
    (far,) = det._pose_sides((_kp_hand((500, 500)),), [person])
    assert far.side == Hand.RIGHT and far.side_from == "landmarker"


def test_pose_sides_skips_hands_together_an_unseen_torso_and_a_faint_wrist():
    # both wrists of one person at the hand (both hands on a bat): either could be it
    together = _person({15: (300, 200, 0.9), 16: (306, 204, 0.9)})
    assert det._pose_sides((_kp_hand((302, 202)),), [together])[0].side_from == "landmarker"
    # a pose fitted on a lone hand (shoulders not seen) says nothing of the side
    lone = _person({15: (300, 200, 0.9)})
    lone[11, 2] = lone[12, 2] = det.POSE_SIDE_TORSO - 0.2
    assert det._pose_sides((_kp_hand((302, 202)),), [lone])[0].side_from == "landmarker"
    faint = _person({15: (300, 200, det.POSE_SIDE_VISIBLE - 0.1)})
    assert det._pose_sides((_kp_hand((302, 202)),), [faint])[0].side_from == "landmarker"
    # one wrist gives its side to one hand: the nearer
    person = _person({15: (300, 200, 0.9)})
    near, nearer = _kp_hand((310, 200)), _kp_hand((301, 200))
    out = det._pose_sides((near, nearer), [person])
    assert [h.side_from for h in out] == ["landmarker", "pose"]


def test_a_pose_hand_under_pose_min_px_is_not_kept():
    rgb = _coded_image(400, 600)
    # the wrist's pinky/index points 10 px up: a box of ~30 px; the far one's 2 px up: ~8 px (a pitcher 50 m off)
    big = _person({16: (120, 100, 0.95)})
    tiny = _person({15: (450, 300, 0.95)}, torso=((440, 280), (460, 280), (442, 310), (458, 310)))
    for k, dx in zip((2, 4, 6), (-0.6, 0.6, -1.2)):
        tiny[15 + k] = (450 + dx, 298, 0.95)
    hands = _window_detector(_WindowPose([big, tiny]), ("full", "pose"))._pose_hands(rgb, ())
    assert [h.side for h in hands] == [Hand.RIGHT] and hands[0].size >= det.POSE_MIN_PX


class _OneHand:
    """Stands in for ``Landmarker``: one hand (wrist at (302, 203)) at handedness ``score`` in the whole image."""

    def __init__(self, score):
        self.score = score

    def __call__(self, rgb):
        hand = _kp_hand((302, 203))
        return [_raw(hand.keypoints, self.score, Hand.RIGHT)]


@pytest.mark.parametrize("score, side", [(0.5, Hand.LEFT), (0.95, Hand.RIGHT)])
def test_detect_gives_an_unsure_hand_the_side_of_the_pose_wrist_it_hangs_from(score, side):
    d = _window_detector(_WindowPose([_person({15: (300, 200, 0.9), 16: (100, 200, 0.95)})]), ("full", "pose"))
    d.landmarker = _OneHand(score)
    hands = d.detect(np.ascontiguousarray(_coded_image(400, 600)[..., ::-1]))
    found = [h for h in hands if h.keypoints is not None]
    assert len(found) == 1 and found[0].side == side
    assert found[0].side_from == ("pose" if side == Hand.LEFT else "landmarker")


def test_a_pose_whose_shoulders_lie_on_a_found_hand_places_no_hand():
    # yolov7's zidane.jpg: a window's body pose read the pointing hand as a torso (both shoulders on it) and put a
    # "wrist" past its fingertips, at 0.96
    rgb = _coded_image(400, 600)
    found = _kp_hand((300, 260), size=80.0, score=0.98)
    x0, y0, x1, y1 = found.box
    on_hand = _person({16: (x1 + 30, 230, 0.96)}, torso=((x0 + 20, y0 + 20), (x0 + 20, y0 + 50), (x0 + 5, y1), (x0 + 10, y1)))
    assert det._on_a_hand(on_hand, (found,))
    assert _window_detector(_WindowPose([on_hand]), ("full", "pose"))._pose_hands(rgb, (found,)) == ()
    # a person with a hand on one shoulder (a girl's hand on a boy's shoulder) is still a person
    beside = _person({16: (520, 330, 0.95)}, torso=((x0 + 20, y0 + 20), (480, 200), (420, 330), (470, 330)))
    assert not det._on_a_hand(beside, (found,))
    assert len(_window_detector(_WindowPose([beside]), ("full", "pose"))._pose_hands(rgb, (found,))) == 1


# --- rules of 12:30 (four seen photograph sets; each false hand removed was looked at) ---

def _head_down(x=500, y=100):
    """A pose read head down: hips above the shoulders, the nose below them (pixie's shop front, a bystander at
    tfjs_tie_with_beer's edge)."""
    return _person({16: (x + 30, y + 120, 0.95), 15: (x - 10, y + 120, 0.95)},
                   torso=((x, y + 60), (x + 20, y + 60), (x + 2, y), (x + 18, y))) + _nose(x + 10, y + 90)


def _nose(x, y):
    out = np.zeros((33, 3))
    out[0] = (x, y, 0.99)
    return out


def test_a_head_down_pose_places_no_hand_and_one_lying_sideways_does():
    rgb = _coded_image(400, 700)
    down = _head_down()
    assert det._upside_down(down)
    upright = _person({16: (120, 100, 0.95)}) + _nose(120, 20)
    assert not det._upside_down(upright)
    # handmesh_126: a pose fitted on a close-up hand lies sideways (hips far left of the shoulders): not head down
    lying = _person({}, torso=((300, 300), (300, 260), (140, 290), (150, 250))) + _nose(320, 290)
    lying[0, 1] = 300
    assert not det._upside_down(lying)
    hands = _window_detector(_WindowPose([upright, down]), ("full", "pose"))._pose_hands(rgb, ())
    assert [h.side for h in hands] == [Hand.RIGHT] and hands[0].box[0] < 200
    kept = det.POSE_UPRIGHT
    try:
        det.POSE_UPRIGHT = False
        assert len(_window_detector(_WindowPose([upright, down]), ("full", "pose"))._pose_hands(rgb, ())) == 3
    finally:
        det.POSE_UPRIGHT = kept


def _faced(lm, x, y, vis=0.99):
    out = lm.copy()
    for i in det._FACE:
        out[i] = (x + 4 * (i % 4), y + 3 * (i // 4), vis)
    return out


def test_a_window_person_with_the_same_face_is_the_same_person():
    # tfpose_hand1: a window saw the man's head and shoulders but not his hips, and put his left shoulder 190 px
    # off the whole image's: the same person again (its left wrist on his chin was a second hand)
    a = _faced(_person({}, torso=((100, 100), (220, 100), (110, 300), (210, 300))), 150, 40)
    b = a.copy()
    b[11] = (100, 60, 0.99)                  # another left shoulder...
    b[[23, 24], :2] += (0, 200)              # ...and hips far off: not the same by the torso
    assert not (np.linalg.norm(a[list(det._TORSO), :2] - b[list(det._TORSO), :2], axis=1).mean()
                < det.SAME_PERSON * 200)
    assert det._same_face(a, b) and det._same_person(a, b)
    other = _faced(b, 300, 40)               # another head: another person
    assert not det._same_face(a, other) and not det._same_person(a, other)
    unseen = _faced(b, 150, 40, vis=0.3)     # a face the window does not see proves nothing
    assert not det._same_face(a, unseen)


def test_a_hand_one_view_found_on_a_pose_foot_is_dropped():
    # tfjs_pose: a yoga pose's bare foot found as a hand by one window at 0.90
    person = _person({})
    person[27] = (300, 400, 0.99)            # left ankle
    person[31] = (320, 410, 0.98)            # left toes
    foot = _kp_hand((310, 420), size=30.0, score=0.9)
    foot = det.replace(foot, votes=1, view="tiles")
    hand = det.replace(_kp_hand((120, 200)), votes=1, view="tiles")
    seen_twice = det.replace(foot, votes=2)
    assert det._feet_dropped((foot, hand, seen_twice), [person]) == (hand, seen_twice)
    faint = person.copy()
    faint[[27, 31], 2] = 0.3                 # the pose does not see the foot: nothing is dropped
    assert det._feet_dropped((foot, hand), [faint]) == (foot, hand)


class _ConfirmCrop:
    """Stands in for ``CropLandmarker``: every crop shows a hand filling its middle, presence 0.95."""

    def __call__(self, crop):
        size = det.CROP_SIZE
        x, y, s = size / 2, size * 0.85, size * 0.6
        pts = np.array([[x, y]] + [[x - s / 2 + s * (k % 5) / 4, y - s * (1 + k // 5) / 4] for k in range(20)])
        return 0.95, _raw(pts, 0.9, Hand.RIGHT)


def test_a_faint_pose_wrist_is_a_hand_only_where_the_keypoint_model_confirms_it():
    # mediapipe_coco_431's raised hand, graphormer_3dpw_test4's hand on a knee: the body pose gives the wrist
    # 0.66 and 0.06, the keypoint model on the pose's crop finds the hand
    rgb = _coded_image(400, 600)
    faint = _person({16: (120, 100, 0.3)})
    d = _window_detector(_WindowPose([faint]), ("full", "pose"))
    assert d._pose_hands(rgb, ()) == ()                      # no keypoints: a faint wrist alone is no hand
    d.crop_landmarker = _ConfirmCrop()
    (hand,) = d._pose_hands(rgb, ())
    assert hand.keypoints is not None and hand.view == "pose" and hand.side == Hand.RIGHT
    x0, y0, x1, y1 = hand.box
    assert x0 - 20 < 120 < x1 + 20 and y0 - 40 < 100 < y1 + 20


def test_a_pose_wrist_whose_elbow_lies_on_a_found_hand_places_no_hand():
    # ihoi_demo_00: a writing hand found (383 px); the body pose's forearm runs through it and its wrist lands past
    # the fingers, on the paper: the found hand is that arm's hand
    rgb = _coded_image(400, 600)
    found = _kp_hand((300, 300), size=80.0, score=0.98)
    _, y0, x1, y1 = found.box
    through = _person({15: (x1 + 60, y0 + 20, 0.9)})
    through[13] = (x1 - 10, y0 + 10, 0.9)                  # its left elbow on the found hand
    assert _window_detector(_WindowPose([through]), ("full", "pose"))._pose_hands(rgb, (found,)) == ()
    away = through.copy()
    away[13] = (x1 + 60, y1 + 40, 0.9)                     # the elbow elsewhere: the wrist is a hand of its own
    assert len(_window_detector(_WindowPose([away]), ("full", "pose"))._pose_hands(rgb, (found,))) == 1
    kept = det.ELBOW_ON_HAND
    try:
        det.ELBOW_ON_HAND = False
        assert len(_window_detector(_WindowPose([through]), ("full", "pose"))._pose_hands(rgb, (found,))) == 1
    finally:
        det.ELBOW_ON_HAND = kept



def test_both_wrists_crops_finding_one_hand_give_one_hand_with_the_better_seen_wrists_side():
    # graphormer_3dpw_test4: the keypoint model cut around a man's right wrist (0.90) and around his hidden left one
    # (0.06, placed at the same knee) found the same fist: it was counted twice
    rgb = _coded_image(400, 600)
    person = _person({16: (120, 100, 0.9), 15: (123, 101, 0.06)})
    d = _window_detector(_WindowPose([person]), ("full", "pose"))
    d.crop_landmarker = _ConfirmCrop()
    (hand,) = d._pose_hands(rgb, ())
    assert hand.side == Hand.RIGHT and hand.score == pytest.approx(0.9)
    # without keypoints (the keypoint model sees nothing) two well-seen wrists together are two hands (both on a bat)
    bat = _person({16: (120, 100, 0.9), 15: (124, 100, 0.9)})
    assert len(_window_detector(_WindowPose([bat]), ("full", "pose"))._pose_hands(rgb, ())) == 2
