"""Batched IK (pytorch-kinematics PseudoInverseIK) on poses known to be reachable."""
import numpy as np

from executors.baxter import ik
from executors.baxter.model import NEUTRAL
from executors.baxter.scene import top_down


def test_random_reachable_poses_are_solved_within_tolerance(robot):
    arm = robot.arm("right")
    rng = np.random.default_rng(3)
    q = rng.uniform(arm.low, arm.high, size=(40, 7))
    targets = arm.fk(q)
    res = ik.solve(arm, targets, None, continuous=False)
    assert res.ok.mean() >= 0.85
    assert (res.pos_err[res.ok] <= ik.POS_TOL).all() and (res.rot_err[res.ok] <= ik.ROT_TOL).all()
    assert arm.within_limits(res.q).all()
    # reported errors are measured by forward kinematics, not copied from the solver
    pos, rot = ik.pose_errors(arm, res.q, targets)
    np.testing.assert_allclose(pos, res.pos_err)


def test_a_waypoint_sequence_gives_a_continuous_path(robot):
    arm = robot.arm("left")
    line = np.array([top_down((0.55, 0.25 - 0.01 * k, -0.05), 0.0) for k in range(12)])
    res = ik.solve(arm, line, np.array(NEUTRAL))
    assert res.ok.all()
    steps = np.abs(np.diff(res.q, axis=0)).max(axis=1)
    assert steps.max() < 0.5   # 1 cm apart: no jump between IK branches


def test_far_pose_is_unreachable_and_deterministic(robot):
    arm = robot.arm("left")
    far = top_down((1.4, 0.0, -0.1), 0.0)[None]
    a = ik.solve(arm, far, np.array(NEUTRAL))
    b = ik.solve(arm, far, np.array(NEUTRAL))
    assert not a.ok[0] and a.pos_err[0] > 0.1
    np.testing.assert_array_equal(a.q, b.q)
