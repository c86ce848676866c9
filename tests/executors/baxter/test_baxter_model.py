"""The robot model: our URDF against BAXTER.md's numbers and its standard DH table."""
import numpy as np

from executors.baxter import make_urdf
from executors.baxter.model import NEUTRAL, URDF_PATH, dh_forward


def test_shipped_urdf_is_generated_from_the_numbers():
    assert URDF_PATH.read_text(encoding="utf-8") == make_urdf.urdf_text()


def test_limits_and_velocities_match_baxter_md(robot):
    arm = robot.arm("left")
    assert arm.joint_names == tuple(f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2"))
    np.testing.assert_allclose(arm.low, [-1.70168, -2.147, -3.05418, -0.05, -3.059, -np.pi / 2, -3.059], atol=1e-6)
    np.testing.assert_allclose(arm.high, [1.70168, 1.047, 3.05418, 2.618, 3.059, 2.094, 3.059], atol=1e-6)
    np.testing.assert_allclose(arm.vmax, [1.5] * 4 + [4.0] * 3)
    assert robot.arm("right").joint_names[0] == "right_s0"


def test_forward_kinematics_agrees_with_the_dh_table(robot):
    rng = np.random.default_rng(7)
    for side in ("left", "right"):
        arm = robot.arm(side)
        q = rng.uniform(arm.low, arm.high, size=(400, 7))
        urdf = arm.link_poses(q)[f"{side}_hand"]
        dh = dh_forward(side, q)
        err = np.linalg.norm(urdf[:, :3, 3] - dh[:, :3, 3], axis=1)
        assert err.max() <= 1e-4, (side, err.max())
        # the frames differ by one constant rotation (DH's convention vs the URDF's)
        rel = np.einsum("nji,njk->nik", dh[:, :3, :3], urdf[:, :3, :3])
        assert np.abs(rel - rel[0]).max() < 1e-3


def test_tip_is_beyond_the_hand_and_arms_mirror(robot):
    q = np.array([NEUTRAL])
    left, right = robot.arm("left"), robot.arm("right")
    poses = left.link_poses(q)
    hand, tip = poses["left_hand"][0], poses["left_gripper"][0]
    np.testing.assert_allclose(tip[:3, 3], hand[:3, 3] + 0.025 * hand[:3, 2], atol=1e-12)
    mirrored = right.fk(q * np.array([-1, 1, -1, 1, -1, 1, -1]))[0][:3, 3]
    l = left.fk(q)[0][:3, 3]
    np.testing.assert_allclose(mirrored, [l[0], -l[1], l[2]], atol=1e-4)


def test_collision_spheres_follow_the_links(robot):
    arm = robot.arm("left")
    centres, radii = arm.collision_spheres(np.array([NEUTRAL, NEUTRAL]))
    assert centres.shape[0] == 2 and centres.shape[1] == len(radii) and (radii > 0).all()
    tip = arm.fk(np.array([NEUTRAL]))[0][:3, 3]
    assert np.linalg.norm(centres[0] - tip, axis=1).min() < 0.05   # the finger spheres sit at the tip
