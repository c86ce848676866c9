"""Differential test against ikpy (an independent URDF parser and FK/IK): same model, same poses."""
import warnings

import numpy as np
import pytest

ikpy_chain = pytest.importorskip("ikpy.chain")

from executors.baxter import ik
from executors.baxter.model import NEUTRAL, URDF_PATH


@pytest.fixture(scope="module")
def peer():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ikpy_chain.Chain.from_urdf_file(str(URDF_PATH), base_elements=["base"],
                                               active_links_mask=[False, False] + [True] * 7 + [False, False])


def _full(q):
    return np.r_[0.0, 0.0, q, 0.0, 0.0]


def test_forward_kinematics_matches_ikpy(robot, peer):
    assert [l.name for l in peer.links][-1] == "left_gripper_tip"
    arm = robot.arm("left")
    q = np.random.default_rng(11).uniform(arm.low, arm.high, size=(100, 7))
    ours = arm.fk(q)
    theirs = np.array([peer.forward_kinematics(_full(v)) for v in q])
    assert np.abs(ours - theirs).max() < 1e-6


def test_our_ik_answers_check_out_in_ikpy(robot, peer):
    arm = robot.arm("left")
    q = np.random.default_rng(12).uniform(arm.low, arm.high, size=(20, 7))
    targets = arm.fk(q)
    res = ik.solve(arm, targets, None, continuous=False)
    for k in np.flatnonzero(res.ok):
        T = peer.forward_kinematics(_full(res.q[k]))
        assert np.linalg.norm(T[:3, 3] - targets[k, :3, 3]) <= ik.POS_TOL
    # and ikpy's own solver reaches a pose we solved, from the neutral pose
    k = int(np.flatnonzero(res.ok)[0])
    sol = peer.inverse_kinematics_frame(targets[k], initial_position=_full(np.array(NEUTRAL)), orientation_mode="all")
    assert np.linalg.norm(peer.forward_kinematics(sol)[:3, 3] - targets[k, :3, 3]) < 1e-2
