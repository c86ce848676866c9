"""Documented resource bounds raise clear errors instead of exhausting memory or time.

| bound | where | error |
|---|---|---|
| β-steps (250,000) | ``reasoner.logic.normalize`` | ``NormalizationError`` |
| chart items (500,000) | ``reasoner.ccg.build_chart`` / ``parse`` (``max_items``) | ``ResourceLimitError`` |
| Viterbi sentence length (256 positions) | ``reasoner.macfg.viterbi.MAX_POSITIONS`` | ``ResourceLimitError`` |
| planning time (``time_limit``) and plan length (``horizon``) | ``reasoner.axioms.plan`` | ``PlanningError`` |
| video frame size (4096×4096 pixels) | ``perception_plugins.video.MAX_PIXELS`` | ``ResourceLimitError`` |
| per-input parsing (deep nesting, long inputs) | every reader (fuzzed) | ``MirrorError``, never ``RecursionError`` |
"""
from __future__ import annotations

from pathlib import Path

import pytest

from reasoner.errors import NormalizationError, PlanningError, ResourceLimitError

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "corpora" / "maniac" / "seed.ccg"


def test_normalization_step_bound():
    from reasoner.logic import normalize, parse
    with pytest.raises(NormalizationError, match="exceeded"):
        normalize(parse("(\\x.x(x))(\\x.x(x))"), max_steps=1000)


def test_chart_size_bound():
    from reasoner import ccg
    lex = ccg.Lexicon.load(SEED)
    words = [e.word for e in lex.entries][:3]
    with pytest.raises(ResourceLimitError, match="chart exceeds 20 items"):
        ccg.parse(lex, (words * 10)[:30], max_items=20)


def test_viterbi_sentence_length_bound():
    from reasoner.macfg import ViterbiParser
    from reasoner.macfg.viterbi import MAX_POSITIONS, Position
    parser = ViterbiParser()
    with pytest.raises(ResourceLimitError, match=f"exceeds the limit of {MAX_POSITIONS}"):
        parser.parse([Position.word("x")] * (MAX_POSITIONS + 1))


def test_planning_time_bound():
    from reasoner.axioms import plan
    from reasoner.axioms.domain import Domain
    from reasoner.ccg import Lexicon
    domain = Domain.from_lexicon(Lexicon.load(SEED))
    with pytest.raises(PlanningError, match="no plan within"):
        plan(domain, "divided(cucumber) & divided(tomato) & divided(bread) & divided(onion)",
             objects=["knife", "plate"], time_limit=0.001)


def test_video_resolution_bound():
    np = pytest.importorskip("numpy")
    pytest.importorskip("cv2")
    from perception_plugins.video import MAX_PIXELS, open_video
    big = np.broadcast_to(np.zeros((1, 1, 1, 3), np.uint8), (2, 4097, 4096, 3))  # no memory spent
    with pytest.raises(ResourceLimitError, match=f"limit of {MAX_PIXELS} pixels"):
        open_video(big)
    ok = np.zeros((2, 48, 64, 3), np.uint8)
    assert open_video(ok).size == (64, 48)
