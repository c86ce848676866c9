import numpy as np
import pytest

from reasoner.errors import PerceptionError
from perception_plugins.hands.trajectory import (FEATURE_DIM, fit_action_classifier, generate_trajectory,
                                                 generated_action_set, hand_features, trajectory_features)


def test_feature_layout_and_translation_invariance():
    left, right = generate_trajectory("Cut", seed=1)
    f = trajectory_features(left, right)
    assert f.shape == (FEATURE_DIM,) == (30,)
    np.testing.assert_allclose(f, trajectory_features(left + 3.0, right - 1.0), atol=1e-12)


def test_fourier_magnitude_of_a_pure_oscillation():
    t = np.arange(64)
    track = np.stack([np.zeros(64), np.zeros(64), 0.5 * np.sin(2 * np.pi * 2 * t / 64)], axis=1)
    f = hand_features(track)
    z = f[8:12]                              # z's 4 coefficients
    assert z[1] == pytest.approx(0.25, abs=1e-9) and abs(z[0]) < 1e-9
    np.testing.assert_allclose(f[12:], np.diff(track, axis=0).mean(axis=0))


def test_classifier_separates_generated_actions():
    x, y = generated_action_set(n_per_action=25, seed=0)
    clf = fit_action_classifier(x, y)
    xt, yt = generated_action_set(n_per_action=10, seed=1)
    assert np.mean(np.array(clf.predict(xt)) == np.array(yt)) > 0.8


def test_bad_tracks():
    with pytest.raises(PerceptionError):
        hand_features(np.zeros((10, 4)))
    with pytest.raises(PerceptionError):
        hand_features(np.zeros((1, 3)))
    track = np.random.default_rng(0).normal(size=(20, 2))
    track[4] = np.nan
    assert np.isfinite(hand_features(track)).all()
