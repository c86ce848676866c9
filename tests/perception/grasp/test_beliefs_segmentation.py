import numpy as np
import pytest

from reasoner.errors import PerceptionError
from reasoner.observations import ImageGrasp as G
from perception_plugins.grasp.beliefs import (IMAGE_CLASSES, clip_belief, fit_intention, generated_intention_set,
                                              intention_of)
from perception_plugins.grasp.segmentation import (generated_label_sequences, grasp_boundaries,
                                                   score_boundaries)


def test_clip_belief_sums_and_skips_nan_frames():
    out = np.array([[0.6, 0.4], [np.nan, np.nan], [0.2, 0.8]])
    cb = clip_belief(out, ("a", "b"))
    assert cb.belief["a"] == pytest.approx(0.4) and cb.frames_used == 2 and cb.frames_skipped == 1
    with pytest.raises(PerceptionError):
        clip_belief(np.full((2, 2), np.nan), ("a", "b"))
    with pytest.raises(PerceptionError):
        clip_belief(np.ones((2, 3)), ("a", "b"))


def test_intention_rule_and_classifier():
    assert intention_of(G.REST, G.POWER_HOOK) == "force"
    assert intention_of(G.PRECISION_PINCH, G.REST) == "skill"
    assert intention_of(G.REST, G.REST) == "casual"
    left, right, y = generated_intention_set(300, seed=0)
    clf = fit_intention(left, right, y)
    lt, rt, yt = generated_intention_set(100, seed=1)
    assert np.mean(np.array(clf.predict(lt, rt)) == np.array(yt)) > 0.6
    with pytest.raises(PerceptionError):
        clf.predict(lt[:, :5], rt)
    assert len(IMAGE_CLASSES) == 7


def test_boundaries_and_scoring():
    left = [0] * 20 + [1] * 20
    right = [2] * 30 + [3] * 10
    assert grasp_boundaries(left, right, window=1) == [20, 30]
    noisy = list(left)
    noisy[5] = 4
    assert grasp_boundaries(noisy, right, window=5) == [20, 30]
    s = score_boundaries([21, 45, 29], [20, 30], tolerance=10)
    assert (s.true_positives, s.precision, s.recall) == (2, 2 / 3, 1.0)
    s = score_boundaries([25], [20, 30])      # one detection matches only one truth
    assert s.true_positives == 1 and s.recall == 0.5


def test_segmentation_on_generated_noisy_sequences():
    tp = det = tru = 0
    for seed in range(5):
        left, right, truth = generated_label_sequences(seed=seed, flip=0.1)
        s = score_boundaries(grasp_boundaries(left, right, window=9), truth)
        tp, det, tru = tp + s.true_positives, det + s.detections, tru + s.truths
    assert tp / tru > 0.9 and tp / det > 0.6
