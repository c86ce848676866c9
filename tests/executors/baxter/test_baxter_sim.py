"""The kinematic simulation: commands of SPEC §3 performed, objects carried, violations reported."""
import numpy as np
import pytest

from executors.baxter.engine import EFFECTOR, arm_for, effector_for
from executors.baxter.scene import scene_from_dict
from reasoner.observations import Command, GraspClass, Hand

SPEC_EXAMPLE = "Grasp_PoS(LH, Knife); Grasp_PrS(RH, Tofu); Cut(Knife, Tofu)"


def small_scene(**extra):
    objects = [{"name": "Knife", "position": [0.50, 0.30], "size": [0.28, 0.03, 0.03],
                "grasp": {"offset": [-0.08, 0, 0]}, "working_point": [0.07, 0, -0.01]},
               {"name": "Tofu", "position": [0.50, -0.05], "size": [0.08, 0.06, 0.04]},
               {"name": "Far", "position": [1.05, -0.6], "size": [0.05, 0.05, 0.05]},
               {"name": "Sheet", "position": [0.5, -0.25], "size": [0.1, 0.1, 0.004]},
               {"name": "Tray", "position": [0.45, 0.1], "size": [0.2, 0.2, 0.03]}]
    objects += extra.get("more", [])
    return scene_from_dict({"table": {"center": [0.75, 0], "size": [0.8, 1.6], "top": -0.2}, "objects": objects})


def test_effector_follows_the_grasp_class():
    assert EFFECTOR == {GraspClass.POWER: "vacuum", GraspClass.PRECISION: "parallel", GraspClass.REST: "open"}
    assert effector_for(Command.parse("Grasp_PoL(LH, Bowl)")) == "vacuum"
    assert effector_for(Command.parse("Grasp_PrS(RH, Tofu)")) == "parallel"
    assert effector_for(Command.parse("Grasp_Rest(RH, Tofu)")) == "open"
    assert arm_for(Hand.LEFT, mirror=False) == "left" and arm_for(Hand.LEFT, mirror=True) == "right"


def test_spec_example_succeeds_and_the_held_objects_move(execute, kitchen):
    world, results, samples, records = execute(SPEC_EXAMPLE)
    assert [r.success for r in results] == [True, True, True]
    assert all(r.position_error_m < 1e-3 and r.duration_s > 0 for r in results)
    assert [rec["arm"] for rec in records] == ["left", "right", "left"]
    assert [rec["effector"] for rec in records] == ["vacuum", "parallel", "vacuum"]
    assert world.held["left"].obj == "Knife" and world.held["right"].obj == "Tofu"
    assert world.effects == ("DIVIDE(Tofu)",)
    tofu0 = np.array(kitchen.get("Tofu").position)
    tofu = world.pose("Tofu")[:3, 3]
    np.testing.assert_allclose(tofu[:2], tofu0[:2], atol=2e-3)
    assert abs(tofu[2] - tofu0[2] - 0.10) < 2e-3          # lifted by the grasp, then held still
    # the knife is carried rigidly: its pose relative to the left gripper never changed
    tip = world.pose("Knife")
    from executors.baxter.model import load_robot
    T = load_robot().arm("left").fk(world.joints("left"))[0]
    np.testing.assert_allclose(np.linalg.inv(T) @ tip, world.held["left"].G(), atol=1e-9)
    # during the cut the right arm (holding the patient) keeps its pose
    cut = samples[-len(records[2]["t"]):]
    qr = np.array([s.q["right"] for s in cut])
    assert np.ptp(qr, axis=0).max() == 0.0
    # the blade's working point passes through the tofu
    wp_z = [s.objects["Knife"][2] for s in cut]
    assert min(wp_z) < tofu[2] + 0.05


def test_mirroring_swaps_the_arms(execute):
    _, results, _, records = execute("Grasp_PoS(RH, Knife)", mirror=True)
    assert results[0].success and records[0]["arm"] == "left"


def test_put_on_top_and_ungrasp_settle_objects(execute, kitchen):
    # Put keeps the tomato in hand, just above the plate (body.toml: only Ungrasp lets go) ...
    world, results, _, _ = execute("Grasp_PrS(LH, Tomato); Put(Tomato, Plate)")
    assert all(r.success for r in results)
    plate = kitchen.get("Plate")
    on_plate = plate.position[2] + plate.size[2] / 2 + kitchen.get("Tomato").size[2] / 2
    assert world.held["left"].obj == "Tomato"
    assert 0 < world.pose("Tomato")[2, 3] - on_plate < 0.01
    # ... and Ungrasp sets it down on the plate
    world, results, _, _ = execute("Grasp_PrS(LH, Tomato); Put(Tomato, Plate); Ungrasp(LH, Tomato)")
    assert all(r.success for r in results) and "left" not in world.held
    assert abs(world.pose("Tomato")[2, 3] - on_plate) < 1e-9
    np.testing.assert_allclose(world.pose("Tomato")[:2, 3], plate.position[:2], atol=0.02)
    world, results, _, _ = execute("Grasp_PoS(LH, Knife); Ungrasp(LH, Knife)")
    assert all(r.success for r in results) and not world.held
    np.testing.assert_allclose(world.pose("Knife")[2, 3], kitchen.get("Knife").position[2], atol=1e-9)


def test_push_moves_the_patient(execute, kitchen):
    world, results, _, _ = execute("Grasp_PoS(LH, Spatula); Push(Spatula, Butter)")
    assert all(r.success for r in results), results
    moved = world.pose("Butter")[:3, 3] - np.array(kitchen.get("Butter").position)
    assert 0.08 < np.linalg.norm(moved[:2]) < 0.12 and abs(moved[2]) < 1e-9


@pytest.mark.parametrize("text, index, reason", [
    ("Grasp_PoS(LH, Knife); Grasp_PoS(LH, Tofu)", 1, "already holds Knife"),
    ("Grasp_PoS(LH, Knife); Grasp_PrS(RH, Knife)", 1, "two grippers on one object"),
    ("Grasp_PoS(LH, Spaceship)", 0, "unknown object 'Spaceship'"),
    ("Grasp_PoS(LH, Knife); Juggle(Knife, Tofu)", 1, "no motion pattern for action 'Juggle'"),
    ("Grasp_PrS(RH, Tofu); Push(ThirdHand, Tofu)", 1, "would be a third"),
    ("Cut(Knife, Tofu)", 0, "tool Knife is not in a gripper"),
    ("Grasp_PoS(LH, Far)", 0, "unreachable"),
    ("Grasp_PrS(RH, Sheet)", 0, "collision: the right arm meets the table"),
    ("Grasp_PrS(LH, Tray)", 0, "parallel gripper opens to"),
    ("Ungrasp(LH, Knife)", 0, "holds nothing"),
])
def test_violations_are_reported_and_leave_the_world_unchanged(execute, text, index, reason):
    scene = small_scene()
    world, results, _, _ = execute(text, scene=scene)
    assert not results[index].success and reason in results[index].reason
    assert all(r.success for r in results[:index])
    # the refused command changed nothing: running only the commands before it gives the same world
    before = "; ".join(text.split("; ")[:index])
    if before:
        ref, _, _, _ = execute(before, scene=scene)
        assert ref.poses == world.poses and ref.q == world.q and ref.held == world.held
    else:
        assert not world.held and world.time == 0.0


def test_later_commands_continue_or_stop_as_configured(execute):
    scene = small_scene()
    text = "Grasp_PoS(LH, Far); Grasp_PrS(RH, Tofu); Cut(Knife, Tofu)"
    _, results, _, _ = execute(text, scene=scene)
    assert [r.success for r in results] == [False, True, False]
    assert "not in a gripper" in results[2].reason
    _, results, _, _ = execute(text, scene=scene, stop_on_failure=True)
    assert [r.success for r in results] == [False, False, False]
    assert results[1].reason == "not attempted: an earlier command failed"


def test_missing_effector_is_refused(execute):
    _, results, _, _ = execute("Grasp_PoS(LH, Knife)", grippers=(("left", ("parallel",)), ("right", ("vacuum",))))
    assert not results[0].success and "no vacuum gripper" in results[0].reason


def test_arm_against_arm_check_is_opt_in(execute):
    _, results, _, _ = execute(SPEC_EXAMPLE, self_collision=True)
    assert results[0].success and results[1].success     # each arm alone stays clear of the other
    assert not results[2].success and "the left arm meets the right arm" in results[2].reason
    _, results, _, _ = execute(SPEC_EXAMPLE)
    assert results[2].success


def test_what_sits_on_a_lifted_object_goes_with_it(execute, kitchen):
    text = "Grasp_PrS(LH, Tomato); Put(Tomato, Plate); Ungrasp(LH, Tomato); Grasp_PrL(RH, Plate)"
    world, results, _, _ = execute(text)
    assert all(r.success for r in results), results
    plate, tomato = world.pose("Plate")[:3, 3], world.pose("Tomato")[:3, 3]
    assert abs(plate[2] - kitchen.get("Plate").position[2] - 0.10) < 2e-3          # lifted
    assert abs(tomato[2] - plate[2] - (0.01 + 0.03)) < 1e-6                           # still on it
    world, results, _, _ = execute(text + "; Ungrasp(RH, Plate)")
    assert results[-1].success
    np.testing.assert_allclose(world.pose("Plate")[2, 3], kitchen.get("Plate").position[2], atol=1e-9)
    assert abs(world.pose("Tomato")[2, 3] - (world.pose("Plate")[2, 3] + 0.04)) < 1e-9


def test_bare_hand_push(execute, kitchen):
    world, results, _, records = execute("Push(RightHand, Egg)")
    assert results[0].success, results[0].reason
    assert records[0]["effector"] == "open" and records[0]["arm"] == "right"
    moved = world.pose("Egg")[:3, 3] - np.array(kitchen.get("Egg").position)
    assert 0.08 < np.linalg.norm(moved[:2]) < 0.12
    _, results, _, _ = execute("Grasp_PoS(RH, Knife); Push(RightHand, Egg)")
    assert "bare-hand action needs a free hand" in results[1].reason
