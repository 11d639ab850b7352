"""Motion: resampling a recording into one closed, in-place cycle."""

from __future__ import annotations

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.export import motion_from_qpos
from equigait.export import quat as Q
from equigait.export.motion import qpos_at, root_motion_qpos
from equigait.export.motion_io import load_motion, save_motion

from .horse_fixture import PERIOD_S, SPEED, kinematic_walk


def test_scripted_walk_recovers_speed_and_closes(adult_model):
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, speed=SPEED)
    m = motion_from_qpos(adult_model, t, q, PERIOD_S, fps=30)
    assert m.n_frames == round(PERIOD_S * 30) + 1
    assert m.fps == pytest.approx((m.n_frames - 1) / PERIOD_S)
    assert m.root_speed_mps == pytest.approx(SPEED, rel=1e-9)
    np.testing.assert_array_equal(m.qpos[0], m.qpos[-1])
    # The scripted walk is periodic: only interpolation error is left to close.
    assert m.metadata["loop_closure_error"] < 1e-3
    # In place: no forward drift, centred on the origin.
    assert abs(m.qpos[:, 0].mean()) < 1e-9
    assert np.ptp(m.qpos[:, 0]) < 1e-6
    rm = root_motion_qpos(adult_model, m)
    assert rm[-1, 0] - rm[0, 0] == pytest.approx(SPEED * PERIOD_S)


def test_drift_is_reported_and_spread_over_the_cycle(adult_model):
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, speed=SPEED)
    lateral, yaw_rate = 0.05, 0.2  # m/s sideways, rad/s turning: the cycle does not close
    q[:, 1] += lateral * t
    yaw = Q.exp(np.outer(yaw_rate * t, [0.0, 0.0, 1.0]))
    q[:, 3:7] = Q.mul(yaw, q[:, 3:7])
    m = motion_from_qpos(adult_model, t, q, PERIOD_S)
    assert m.metadata["loop_closure_error_position_m"] == pytest.approx(lateral * PERIOD_S, rel=1e-6)
    assert m.metadata["loop_closure_error_angle_rad"] == pytest.approx(yaw_rate * PERIOD_S, rel=1e-3)
    np.testing.assert_array_equal(m.qpos[0], m.qpos[-1])
    np.testing.assert_allclose(np.linalg.norm(m.qpos[:, 3:7], axis=1), 1.0, atol=1e-12)
    # Spread linearly: the lateral drift is gone from every frame, not just the last.
    assert np.ptp(m.qpos[:, 1]) < 1e-9
    assert np.max(Q.angle_between(m.qpos[:, 3:7], m.qpos[0, 3:7])) < 0.05


def test_real_simulation_gives_a_closed_cycle(adult_model, adult_motion):
    assert adult_motion.qpos.shape == (round(PERIOD_S * 30) + 1, adult_model.nq)
    np.testing.assert_array_equal(adult_motion.qpos[0], adult_motion.qpos[-1])
    assert np.isfinite(adult_motion.root_speed_mps)
    assert adult_motion.metadata["loop_closure_error"] >= 0.0


def test_qpos_at_loops_and_walks_on(adult_model, adult_motion):
    t = np.array([0.0, adult_motion.period_s, 2 * adult_motion.period_s])
    q = qpos_at(adult_model, adult_motion, t)
    np.testing.assert_allclose(q[:, 7:], np.tile(adult_motion.qpos[0, 7:], (3, 1)), atol=1e-12)
    np.testing.assert_allclose(np.diff(q[:, 0]), adult_motion.root_speed_mps * adult_motion.period_s)


def test_too_short_a_recording_is_an_input_error(adult_model):
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, cycles=0.5)
    with pytest.raises(InputError, match="does not fit"):
        motion_from_qpos(adult_model, t, q, PERIOD_S)
    with pytest.raises(InputError, match="nq="):
        motion_from_qpos(adult_model, t, q[:, :5], PERIOD_S)


def test_motion_file_round_trip(tmp_path, adult_motion):
    path = save_motion(tmp_path / "motion.npz", adult_motion)
    back = load_motion(path)
    np.testing.assert_array_equal(back.qpos, adult_motion.qpos)
    assert back.fps == adult_motion.fps and back.period_s == adult_motion.period_s
    assert back.metadata == adult_motion.metadata
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(InputError, match="bad.npz"):
        load_motion(tmp_path / "bad.npz")
