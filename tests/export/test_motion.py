"""Motion: resampling a recording into one closed, in-place cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.export import motion as motion_module
from equigait.export import motion_from_qpos
from equigait.export import quat as Q
from equigait.export.motion import (
    CONTACT_HEIGHT_M,
    FPS_CHOICES,
    ground_offsets,
    hoof_bodies,
    hoof_heights,
    qpos_at,
    resample_qpos,
    retime,
    root_motion_qpos,
)
from equigait.export.motion_io import load_motion, save_motion
from equigait.export.skeleton import world_poses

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


def test_crabbing_export_is_turned_to_the_way_the_horse_walks(adult_model):
    """A walk heading 25 deg off +x (and turning a little): the export faces along its travel."""
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, speed=SPEED)
    heading, yaw_rate = math.radians(25.0), 0.05  # rad, rad/s
    c, s_ = math.cos(heading), math.sin(heading)
    q[:, 0], q[:, 1] = c * q[:, 0] - s_ * q[:, 1], s_ * q[:, 0] + c * q[:, 1]
    yaw = Q.exp(np.outer(heading + yaw_rate * (t - t[-1] + PERIOD_S / 2), [0.0, 0.0, 1.0]))
    q[:, 3:7] = Q.mul(yaw, q[:, 3:7])
    m = motion_from_qpos(adult_model, t, q, PERIOD_S)
    assert m.metadata["travel_heading_deg"] == pytest.approx(25.0, abs=0.2)
    # Travel is now along +x: no sideways drift left to spread, and the trunk faces +x.
    assert m.metadata["loop_closure_error_position_m"] < 1e-3
    assert abs(m.metadata["trunk_heading_error_deg"]) < 0.5
    assert m.root_speed_mps == pytest.approx(SPEED, rel=1e-3)
    # What is left is the turn over one cycle, reported and spread.
    assert m.metadata["loop_closure_error_angle_rad"] == pytest.approx(yaw_rate * PERIOD_S, rel=1e-2)
    np.testing.assert_array_equal(m.qpos[0], m.qpos[-1])
    np.testing.assert_allclose(np.linalg.norm(m.qpos[:, 3:7], axis=1), 1.0, atol=1e-12)
    assert np.ptp(m.qpos[:, 1]) < 1e-3


def test_a_horse_sliding_backwards_keeps_facing_forwards(adult_model, adult_motion):
    """The fixture's simulated horse shuffles backwards: it is not turned round to face its travel."""
    assert adult_motion.root_speed_mps < 0
    assert abs(adult_motion.metadata["trunk_heading_error_deg"]) < 2.0


@pytest.mark.parametrize("fps", FPS_CHOICES)
def test_every_frame_rate_is_exact_with_keys_on_whole_frames(adult_model, fps):
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, speed=SPEED)
    m = motion_from_qpos(adult_model, t, q, PERIOD_S, fps=fps)
    assert m.fps == fps  # exactly, not 29.7
    frames = round(PERIOD_S * fps)
    assert m.n_frames == frames + 1 and m.period_s == frames / fps
    assert m.metadata["time_scale"] == pytest.approx(m.period_s / PERIOD_S)
    assert abs(m.period_s - PERIOD_S) <= 0.5 / fps + 1e-12  # stretched by at most half a frame
    # The clip covers the same ground in its own period: the hooves are not made to slide.
    assert m.root_speed_mps * m.period_s == pytest.approx(SPEED * PERIOD_S, rel=1e-9)
    np.testing.assert_array_equal(m.qpos[0], m.qpos[-1])
    again = retime(adult_model, m, 60 if fps != 60 else 24)
    assert again.fps in (60, 24) and again.n_frames == round(m.period_s * again.fps) + 1
    assert again.metadata["loop_closure_error"] == m.metadata["loop_closure_error"]  # the simulation's


def test_retiming_keeps_the_simulated_closure_error(adult_model, adult_motion):
    at24 = retime(adult_model, adult_motion, 24)
    assert at24.metadata["loop_closure_error"] == adult_motion.metadata["loop_closure_error"] > 0.01
    assert at24.metadata["travel_heading_deg"] == pytest.approx(adult_motion.metadata["travel_heading_deg"])
    assert at24.root_speed_mps * at24.period_s == pytest.approx(
        adult_motion.root_speed_mps * adult_motion.period_s, rel=1e-9
    )
    np.testing.assert_allclose(hoof_heights(adult_model, at24.qpos).min(axis=1), 0.0, atol=1e-9)


def test_bad_frame_rates_are_input_errors(adult_model):
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, speed=SPEED)
    for bad in (29.97, 0, 120, True):
        with pytest.raises(InputError, match="24, 25, 30, 50, 60"):
            motion_from_qpos(adult_model, t, q, PERIOD_S, fps=bad)


def test_stance_hooves_stand_on_the_ground(adult_model, adult_motion):
    heights = hoof_heights(adult_model, adult_motion.qpos)
    assert heights.shape == (adult_motion.n_frames, 4)
    # The simulated soles sink into the floor; the export lifts the lowest one onto it, every frame.
    np.testing.assert_allclose(heights.min(axis=1), 0.0, atol=1e-9)
    assert adult_motion.metadata["ground_offset_m"] > 0.0


def test_frames_with_no_hoof_down_keep_the_neighbours_offset():
    heights = np.array([[0.0, 0.1], [-0.01, 0.2], [0.05, 0.06], [0.08, 0.1], [-0.02, 0.3], [0.0, 0.1]])
    off = ground_offsets(heights, contact_m=0.01)
    np.testing.assert_allclose(off[[0, 1, 4, 5]], [0.0, 0.01, 0.02, 0.0])
    np.testing.assert_allclose(off[2:4], [0.01 + (0.02 - 0.01) / 3, 0.01 + 2 * (0.02 - 0.01) / 3])
    assert np.all(ground_offsets(np.full((4, 2), 0.5)) == 0.0)  # never touching: left alone


def _stance_slide(model, qpos, touching):
    """Per hoof, the horizontal distance (m) it moves over frames where it is on the ground."""
    xpos, _ = world_poses(model, qpos)
    step = np.linalg.norm(np.diff(xpos[:, hoof_bodies(model), :2], axis=0), axis=2)
    return (step * (touching[1:] & touching[:-1])).sum(axis=0)


def test_closing_the_loop_adds_no_foot_skate(adult_model, monkeypatch):
    """A walk whose left fore drifts (the cycle does not close): the export closes it in the swing."""
    t, q = kinematic_walk(adult_model, period_s=PERIOD_S, speed=SPEED)
    lf = [adult_model.joint(f"left_fore_{j}").qposadr[0] for j in ("shoulder", "elbow", "carpus")]
    q[:, lf] += 0.08 * t[:, None] / PERIOD_S  # rad per cycle
    m = motion_from_qpos(adult_model, t, q, PERIOD_S, ground=False)
    assert m.metadata["loop_closure_error_angle_rad"] == pytest.approx(0.08, rel=1e-3)
    start = m.metadata["cycle_start_s"]
    source = resample_qpos(adult_model, t, q, start + np.linspace(0.0, PERIOD_S, m.n_frames))
    heights = hoof_heights(adult_model, source)
    touching = heights <= heights.min(axis=0) + CONTACT_HEIGHT_M
    assert np.all(touching.any(axis=0)) and not np.all(touching)  # every hoof has stance and swing
    simulated = _stance_slide(adult_model, source, touching)
    exported = _stance_slide(adult_model, root_motion_qpos(adult_model, m), touching)
    print("stance slide per hoof (m): simulated", simulated.round(5), "exported", exported.round(5))
    # The scripted walk slides its hooves already; the export changes that by under a millimetre per
    # cycle (a constant joint correction during stance changes the slide by second-order amounts).
    np.testing.assert_allclose(exported, simulated, atol=1e-3)
    # The test can fail: spreading the residual linearly over the cycle, as before, moves the left
    # fore hoof while it is on the ground.
    monkeypatch.setattr(motion_module, "swing_schedule", lambda model, cycle: None)
    linear = motion_from_qpos(adult_model, t, q, PERIOD_S, ground=False)
    slid = _stance_slide(adult_model, root_motion_qpos(adult_model, linear), touching)
    print("linear closure:", slid.round(5))
    assert abs(slid[0] - simulated[0]) > 5e-3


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
