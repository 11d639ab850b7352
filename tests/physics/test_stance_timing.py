"""bench/stance_timing.py's measurements on cases with known answers: the commanded sole height of
a horse standing square (its soles on the floor), of the same horse lifted, and with one joint's
target flexed; and the touchdown / lift-off phases of a synthetic contact signal."""

from __future__ import annotations

import mujoco
import numpy as np

import stance_timing as timing  # bench/, on the tests' path (pyproject.toml)
from equigait.anatomy import build_spec, names
from equigait.physics.model import STAND_KEY, build_model


def _standing(age: float = 700.0) -> tuple[mujoco.MjModel, np.ndarray]:
    model = build_model(build_spec(age))
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, STAND_KEY)
    return model, model.key_qpos[key].copy()


def test_standing_soles_are_on_the_floor_and_lift_with_the_trunk() -> None:
    model, qpos = _standing()
    ctrl = np.zeros((1, model.nu))
    h = timing.commanded_sole_height(model, qpos[None], ctrl)[0]
    np.testing.assert_allclose(h, 0.0, atol=0.005)  # square standing: every sole touches the floor
    lifted = qpos.copy()
    lifted[2] += 0.1
    np.testing.assert_allclose(timing.commanded_sole_height(model, lifted[None], ctrl)[0], h + 0.1, atol=1e-9)


def test_the_targets_not_the_pose_set_the_commanded_sole() -> None:
    model, qpos = _standing()
    ctrl = np.zeros((1, model.nu))
    carpus = names.joint_names().index("left_fore_carpus")
    ctrl[0, carpus] = np.deg2rad(60.0)  # flex the LF carpus target: that sole, and only it, rises
    h = timing.commanded_sole_height(model, qpos[None], ctrl)[0]
    assert h[0] > 0.1
    np.testing.assert_allclose(h[1:], 0.0, atol=0.005)


def test_edge_phases_find_touchdown_and_lift_off() -> None:
    u = np.arange(100) / 100.0
    on = (u >= 0.05) & (u < 0.6)
    touchdowns, lift_offs = timing.edges(on)
    np.testing.assert_allclose(u[touchdowns], [0.05])
    np.testing.assert_allclose(u[lift_offs], [0.6])


def test_trunk_frame_x_moves_with_the_trunk_not_the_world() -> None:
    model, qpos = _standing()
    x = timing.trunk_frame_x(model, qpos[None])[0]
    moved = qpos.copy()
    moved[0:2] += (3.0, -1.0)  # walked on and sideways
    half = np.deg2rad(30.0) / 2  # and turned 30 degrees
    moved[3:7] = (np.cos(half), 0.0, 0.0, np.sin(half))
    np.testing.assert_allclose(timing.trunk_frame_x(model, moved[None])[0], x, atol=1e-9)
    # the stand keyframe has the trunk level and heading along world x: the trunk frame is the
    # world frame shifted to the trunk, so x is each sole's world x less the trunk's
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    for h, hoof in enumerate(names.HOOVES):
        sole = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{names.hoof_body(hoof)}_sole")
        assert abs(x[h] - (data.geom_xpos[sole][0] - qpos[0])) < 1e-9
    assert x[0] > x[2] + 0.5  # the fore soles stand well ahead of the hind ones


def test_with_targets_sets_only_the_actuated_joints() -> None:
    model, qpos = _standing()
    ctrl = np.full((1, model.nu), 0.1)
    q = timing.with_targets(model, qpos[None], ctrl)[0]
    np.testing.assert_array_equal(q[:7], qpos[:7])  # the free joint stays as simulated
    np.testing.assert_allclose(q[7:], 0.1)


def test_phase_profile_averages_each_bin() -> None:
    u = np.array([0.01, 0.04, 0.06, 0.69, 0.8])  # 0.8 lies past the profile's end
    values = np.array([1.0, 3.0, 5.0, 7.0, 100.0])
    prof = timing.phase_profile(u, values, per_cycle=20, n_bins=14)
    assert prof.shape == (14,)
    assert prof[0] == 2.0 and prof[1] == 5.0 and prof[13] == 7.0
    assert np.isnan(prof[2])  # nothing in [0.10, 0.15)


def test_joint_minus_target_reads_each_joint_against_its_own_target() -> None:
    model, qpos = _standing()
    ctrl = np.zeros((1, model.nu))
    order = names.joint_names()
    ctrl[0, order.index("left_hind_hock")] = 0.1  # the hock is commanded 0.1 rad more flexed than it stands
    joints = ["left_hind_hip", "left_hind_hock"]
    dev = timing.joint_minus_target_deg(
        model, qpos[None], timing.with_targets(model, qpos[None], ctrl), joints
    )[0]
    np.testing.assert_allclose(dev, [0.0, -np.degrees(0.1)], atol=1e-9)
