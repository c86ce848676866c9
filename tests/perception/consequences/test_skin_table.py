"""Hands on a skin-coloured table (issue 23): ``tracking.skin.skin_hands`` keeps the static
skin-coloured background out of the hand mask; a table of another colour keeps the plain mask.

Regressions: the skin box marked 40-97 % of a marble or pale-wood frame as hand, so nothing on
the table was ever tracked (synth2 ASSEMBLE_8003, TRANSFER_5, CREATE_12)."""
from dataclasses import replace

import cv2
import numpy as np
import pytest

from perception_plugins.attention import skin_mask
from perception_plugins.tracking import MultiTracker, TrackerConfig, make_context
from perception_plugins.tracking.skin import (
    SkinBackground,
    border_connected,
    skin_hands,
)
from perception_plugins.video import Frame

W, H = 160, 120
TABLE = (150, 170, 205)      # BGR: pale pink marble, inside the YCrCb skin box
HAND = (110, 150, 215)       # BGR: a warmer skin tone, also inside it
BLUE = (200, 90, 30)


def _ycc(bgr):
    return cv2.cvtColor(np.uint8([[bgr]]), cv2.COLOR_BGR2YCrCb)[0, 0]


def _frames(table=TABLE, n=24, seed=0):
    """A table, a blue block at (100, 60), and a hand (an arm from the bottom border) that comes in
    from frame 6 and reaches the block at frame 14; with the true hand masks."""
    rng = np.random.default_rng(seed)
    frames, hands = [], []
    for t in range(n):
        img = np.empty((H, W, 3), np.float32)
        img[:] = table
        cv2.rectangle(img, (92, 52), (108, 68), BLUE, -1)
        hand = np.zeros((H, W), np.uint8)
        if t >= 6:
            tip_y = int(H + 10 - min(t - 5, 9) * 7)
            cv2.line(hand, (60, H + 5), (88, tip_y), 1, 14)
            cv2.circle(hand, (88, tip_y), 10, 1, -1)
        img[hand > 0] = HAND
        img += rng.normal(0, 2.0, img.shape)
        frames.append(np.clip(img, 0, 255).astype(np.uint8))
        hands.append(hand > 0)
    return frames, hands


def _run(frames, cfg=None):
    bg, out, cfg = None, [], cfg or TrackerConfig()
    for img in frames:
        mask, bg = skin_hands(img, skin_mask(img), bg, cfg)
        out.append(mask)
    return out, bg


def test_the_colours_are_what_the_test_says():
    for bgr in (TABLE, HAND):
        _, cr, cb = _ycc(bgr)
        assert 138 <= cr <= 178 and 77 <= cb <= 127


def test_a_skin_coloured_table_is_not_hand_and_the_hand_is():
    frames, truth = _frames()
    plain = skin_mask(frames[12])
    assert plain.mean() > 0.8                       # the skin box alone: the whole table is "hand"
    masks, bg = _run(frames)
    assert bg.table is True
    for t in range(10, len(frames)):
        m, h = masks[t], truth[t]
        inter = (m & h).sum()
        assert inter / h.sum() > 0.9, t             # the hand is found ...
        assert inter / max(1, m.sum()) > 0.9, t     # ... and little else
    assert not masks[3].any()                       # before the hand comes: no hand at all


def test_switched_off_the_table_is_hand_again():
    frames, _ = _frames()
    masks, _ = _run(frames, TrackerConfig(skin_table_frac=None))
    assert masks[12].mean() > 0.8


def test_a_table_of_another_colour_gets_the_plain_skin_mask_every_frame():
    frames, _ = _frames(table=(120, 125, 130))
    masks, bg = _run(frames)
    assert bg.table is False
    assert all(np.array_equal(m, skin_mask(f)) for m, f in zip(masks, frames))


def test_a_patch_uncovered_away_from_the_border_is_not_hand():
    """The block lifted off the table (no hand in view): the table seen where it stood differs from
    the background there, but it does not reach the border: no hand; and it is absorbed."""
    frames, _ = _frames(n=6)
    rng = np.random.default_rng(1)
    later = []
    for _ in range(10):
        img = np.empty((H, W, 3), np.float32)
        img[:] = TABLE
        later.append(np.clip(img + rng.normal(0, 2.0, img.shape), 0, 255).astype(np.uint8))
    masks, bg = _run(frames + later)
    assert not any(m.any() for m in masks[6:])
    assert bg.table is True


def test_border_connected_keeps_what_reaches_the_border_through_a_small_gap():
    m = np.zeros((40, 40), bool)
    m[30:40, 18:22] = True          # an arm from the bottom border
    m[24:28, 18:22] = True          # a finger cut off by 2 pixels
    m[5:9, 5:9] = True              # an island
    out = border_connected(m)
    assert out[30:40, 18:22].all() and out[24:28, 18:22].all() and not out[5:9, 5:9].any()


def test_make_context_carries_the_background_and_a_given_hand_mask_wins():
    frames, _ = _frames()
    cfg = TrackerConfig()
    ctx = None
    for t, img in enumerate(frames[:12]):
        ctx = make_context(Frame(t, img), cfg, ctx)
    assert isinstance(ctx.skin_background, SkinBackground) and ctx.skin_background.table
    assert ctx.hands.mean() < 0.2
    given = np.zeros((H, W), bool)
    assert not make_context(Frame(12, frames[12]), cfg, ctx, given).hands.any()


def test_the_block_on_a_skin_coloured_table_is_tracked():
    """The tracker acquires the block on the skin-coloured table (before, every pixel around it
    was hand and it was never acquired)."""
    frames, _ = _frames()

    def objects(cfg):
        tracker, ctx = MultiTracker((W, H), cfg), None
        for t, img in enumerate(frames):
            ctx = make_context(Frame(t, img), cfg, ctx)
            tf = tracker.step(ctx)
        return [o for o in tf.objects if 92 <= o.centroid[0] <= 108 and 52 <= o.centroid[1] <= 68]

    assert objects(TrackerConfig())
    assert not objects(replace(TrackerConfig(), skin_table_frac=None))


@pytest.mark.slow
def test_a_create_on_a_skin_coloured_synth2_table_is_found():
    """synth2 dev CREATE_12 (a marble table, 97 % skin in the first frame): CREATE found; with the
    plain skin mask nothing was."""
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.synth2 import make_scene

    frames = list(make_scene("CREATE", 12).frames)
    found = [c.kind.value for c in stream_consequences(frames)]
    assert found == ["CREATE"]
    assert [c.kind.value for c in stream_consequences(frames, tracker=TrackerConfig(skin_table_frac=None))] == []


def test_a_frame_a_fifth_skin_coloured_keeps_the_plain_mask():
    """Regression (issue 23, real clips): clothes, arms or a wood floor make 7-26 % of the real
    clips' first frames skin-coloured; table mode there (at 5 %) lost the cups clip's TRANSFERs and
    gave the typing clip a wrong ASSEMBLE at p 0.95. Under ``skin_table_frac`` (0.3): plain mask."""
    frames, _ = _frames(table=(120, 125, 130))
    for f in frames:
        f[:24] = TABLE                      # a skin-coloured band over a fifth of the frame
    masks, bg = _run(frames)
    assert 0.15 < skin_mask(frames[0]).mean() < TrackerConfig().skin_table_frac
    assert bg.table is False
    assert all(np.array_equal(m, skin_mask(f)) for m, f in zip(masks, frames))
