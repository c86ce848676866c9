import numpy as np
import pytest
import torch

from reasoner.errors import PerceptionError
from reasoner.observations import SkeletonGrasp as S
from perception_plugins.hands.events import grasp_events, mode_filter
from perception_plugins.hands.kinematics import JOINTS, LANDMARK_NAMES, SEGMENT_PROPORTIONS, landmarks
from perception_plugins.hands.poses import SKELETON_POSTURES, PoseNoise, generate_poses, generate_sequence
from perception_plugins.hands.skeleton import arch_features, check_keypoints, default_skeleton_model


def test_chain_segment_lengths_follow_proportions():
    pts = landmarks(torch.zeros(1, len(JOINTS)))[0].numpy()
    idx = {n: i for i, n in enumerate(LANDMARK_NAMES)}
    for f in ("index", "middle", "ring", "pinky"):
        prox = np.linalg.norm(pts[idx[f"{f}_pip"]] - pts[idx[f"{f}_mcp"]])
        dist = np.linalg.norm(pts[idx[f"{f}_tip"]] - pts[idx[f"{f}_dip"]])
        assert prox == pytest.approx(SEGMENT_PROPORTIONS[f][1], abs=1e-6)
        assert dist == pytest.approx(SEGMENT_PROPORTIONS[f][3], abs=1e-6)
    assert pts.shape == (21, 3) and np.allclose(pts[0], 0)


def test_flexion_curls_toward_palm_and_lowers_longitudinal_arch():
    th = torch.zeros(2, len(JOINTS))
    for j in ("index_mcp", "index_pip", "index_dip"):
        th[1, JOINTS.index(j)] = 1.0
    pts = landmarks(th).numpy()
    tip = LANDMARK_NAMES.index("index_tip")
    assert pts[1, tip, 2] < -0.05          # palm faces -z
    feats = arch_features(pts)
    assert feats[0, 0] == pytest.approx(1.0) and feats[1, 0] < 0.8


def test_arch_features_invariant_to_scale_rotation_translation():
    kp, _ = generate_poses(SKELETON_POSTURES, 3, seed=1, noise=PoseNoise(keypoint_noise=0.0))
    c, s = np.cos(0.7), np.sin(0.7)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    moved = 2.5 * kp @ rot.T + np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(arch_features(kp), arch_features(moved), atol=1e-9)


def test_classifier_accuracy_on_held_out_generated_poses():
    model = default_skeleton_model(3)
    assert set(model.cluster_types) == set(S)
    kp, labels = generate_poses(SKELETON_POSTURES, 100, seed=99)
    pred = model.predict(kp)
    acc = np.mean([p == l for p, l in zip(pred, labels)])
    assert acc > 0.8
    for g in (S.FIRM, S.DELICATE):
        assert np.mean([p == l for p, l in zip(pred, labels) if l == g]) > 0.9


def test_two_d_keypoints_are_classified():
    model = default_skeleton_model(2, n_per_class=150)
    kp, labels = generate_poses(SKELETON_POSTURES, 50, seed=5, dims=2, noise=PoseNoise(max_rotation_deg=40))
    assert np.mean([p == l for p, l in zip(model.predict(kp), labels)]) > 0.6


def test_bad_shapes_and_nan_frames():
    with pytest.raises(PerceptionError, match="21"):
        check_keypoints(np.zeros((5, 20, 3)))
    with pytest.raises(PerceptionError):
        check_keypoints(np.zeros((5, 21, 4)))
    kp, _ = generate_poses(SKELETON_POSTURES, 2, seed=0)
    kp[3, 7] = np.nan
    pred = default_skeleton_model(3).predict(kp)
    assert pred[3] is None and sum(p is None for p in pred) == 1


def test_events_on_generated_sequence_within_tolerance():
    seq = generate_sequence([(S.REST, 20), (S.FIRM, 30), (S.REST, 20)], seed=3)
    events = grasp_events(default_skeleton_model(3).predict(seq.keypoints), S.REST)
    assert [e.kind for e in events] == ["Grasp", "Ungrasp"]
    for e, (frame, kind) in zip(events, seq.events):
        assert e.kind == kind and abs(e.frame - frame) <= 5
    assert events[0].grasp == S.FIRM


def test_mode_filter_and_event_rules():
    assert mode_filter(list("aabaa"), 3) == list("aaaaa")
    assert mode_filter(["a", None, "a"], 1) == ["a", "a", "a"]
    labels = ["r"] * 6 + ["g"] * 8 + ["r"] * 2 + ["g"] * 8 + ["r"] * 6
    ev = grasp_events(labels, "r", window=1, min_run=5)
    assert [(e.frame, e.kind) for e in ev] == [(6, "Grasp"), (24, "Ungrasp")]
    ev = grasp_events(["g"] * 6 + ["r"] * 6, "r", window=1)
    assert [(e.frame, e.kind) for e in ev] == [(0, "Grasp"), (6, "Ungrasp")]


def test_fit_needs_all_four_types():
    from perception_plugins.hands.skeleton import fit_skeleton_classifier
    kp, labels = generate_poses({S.REST: ("relaxed",), S.FIRM: ("cylindrical",)}, 10, seed=0)
    with pytest.raises(PerceptionError, match="4 types"):
        fit_skeleton_classifier(kp, labels)
    with pytest.raises(PerceptionError, match="at least 8"):
        fit_skeleton_classifier(kp[:3], labels[:3])
