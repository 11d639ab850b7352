"""BatchSimulator against real MuJoCo: determinism, a plain mj_step reference, stand/fall/divergence."""

from __future__ import annotations

import copy
from dataclasses import fields
from pathlib import Path

import mujoco
import numpy as np
import pytest

from equigait.anatomy import build_spec
from equigait.anatomy.names import gait_channels, joint_names
from equigait.gait import Curve, Gait, Term, seed_gait, targets
from equigait.physics.control_table import batch_targets
from equigait.physics.metrics_types import Metrics
from equigait.physics.model import build_model, default_gains, set_gains
from equigait.physics.rollout import FULL_PHYSICS, BatchSimulator
from equigait.physics.sim_config import SimConfig


@pytest.fixture(scope="module")
def spec():
    return build_spec(300)


@pytest.fixture(scope="module")
def model(spec):
    return build_model(spec)


@pytest.fixture(scope="module")
def gains(spec):
    kp, kv = default_gains(spec)
    return np.asarray(kp, dtype=np.float64), np.asarray(kv, dtype=np.float64)


@pytest.fixture(scope="module")
def sim2(spec):
    with BatchSimulator(spec, SimConfig(cycles=2.0, nthread=2)) as sim:
        yield sim


def scaled_seed(scale: float, period_s: float) -> Gait:
    """The seed walk with its amplitudes scaled and another period."""
    seed = seed_gait()
    curves = {
        ch: Curve(
            c.offset_deg * scale,
            tuple(Term(t.amplitude_deg * scale, t.harmonic, t.phase_rad, t.kind) for t in c.terms),
        )
        for ch, c in seed.curves.items()
    }
    return Gait(period_s=period_s, curves=curves, limb_phases=seed.limb_phases, name=f"seed_x{scale}")


def assert_metrics_equal(a: Metrics, b: Metrics, rows_a=slice(None), rows_b=slice(None)) -> None:
    for f in fields(Metrics):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, float):
            assert va == vb, f.name
        elif f.name == "footfall_order":
            assert np.array(va)[rows_a].tolist() == np.array(vb)[rows_b].tolist(), f.name
        else:
            np.testing.assert_array_equal(va[rows_a], vb[rows_b], err_msg=f.name)


def test_same_batch_is_bit_identical_on_1_and_2_threads_and_across_calls(spec, gains, sim2):
    kp, kv = gains
    gaits = [scaled_seed(0.5, 0.6), scaled_seed(0.8, 0.7), scaled_seed(0.3, 0.5)]
    kp_b = np.stack([kp, 1.3 * kp, 0.8 * kp])
    kv_b = np.stack([kv, 1.3 * kv, 0.8 * kv])
    with BatchSimulator(spec, SimConfig(cycles=2.0, nthread=1)) as sim1:
        one = sim1.run(gaits, kp_b, kv_b).metrics
    two = sim2.run(gaits, kp_b, kv_b).metrics
    again = sim2.run(gaits, kp_b, kv_b).metrics
    assert_metrics_equal(one, two)
    assert_metrics_equal(two, again)
    # the candidates really differ, so equality above is not trivial
    assert len(set(two.energy_j.tolist())) == 3


def reference_loop(model, gaits, kp_b, kv_b, sim: BatchSimulator):
    """A plain Python mj_step loop: one MjData per candidate, ctrl set each step."""
    windows, nstep = sim.schedule(gaits)
    control = sim.control_table(gaits, nstep)
    nb = len(gaits)
    state = np.empty((nb, nstep, sim.initial_state.size))
    sensordata = np.empty((nb, nstep, model.nsensordata))
    for b in range(nb):
        mb = copy.copy(model)
        set_gains(mb, kp_b[b], kv_b[b])
        d = mujoco.MjData(mb)
        mujoco.mj_setState(mb, d, sim.initial_state, FULL_PHYSICS)
        d.qacc_warmstart[:] = 0.0
        for t in range(nstep):
            d.ctrl[:] = control[b, t]
            mujoco.mj_step(mb, d)
            mujoco.mj_getState(mb, d, state[b, t], FULL_PHYSICS)
            sensordata[b, t] = d.sensordata
    return sim.metrics_of(sensordata, state, control, windows)


def test_rollout_metrics_equal_a_python_mj_step_loop(model, gains, sim2):
    kp, kv = gains
    gaits = [scaled_seed(0.6, 0.5), scaled_seed(1.0, 0.55)]
    kp_b = np.stack([kp, 1.5 * kp])
    kv_b = np.stack([kv, 0.7 * kv])
    got = sim2.run(gaits, kp_b, kv_b).metrics
    ref = reference_loop(sim2.model, gaits, kp_b, kv_b, sim2)
    assert_metrics_equal(got, ref)
    assert not got.diverged.any()


def test_stiff_hold_at_standing_pose_is_full_support_and_stays_put(gains, sim2):
    kp, kv = gains
    still = Gait(period_s=0.5, curves={})
    m = sim2.run([still], 4.0 * kp, 4.0 * kv).metrics
    np.testing.assert_array_equal(m.duty_factors, np.ones((1, 4)))
    assert m.duty_factor[0] == 1.0 and m.support_fraction[0] == 1.0
    assert abs(m.distance_m[0]) < 0.01
    assert m.tracking_rms_deg[0] < 1.0
    assert not m.fallen[0] and not m.diverged[0]
    assert m.footfall_order == ("",)


def test_wild_gait_falls_and_gets_flagged(gains, sim2):
    kp, kv = gains
    wild = Gait(
        period_s=0.6,
        curves={ch: Curve(30.0, (Term(80.0, 1.0, 0.7 * i),)) for i, ch in enumerate(gait_channels())},
    )
    m = sim2.run([wild], kp, kv).metrics
    assert m.fallen[0]
    assert np.isfinite(m.distance_m[0]) and np.isfinite(m.tracking_rms_deg[0])


def test_absurd_gain_diverges_and_leaves_the_rest_of_its_batch_alone(
    gains, sim2, tmp_path: Path, monkeypatch, capfd
):
    monkeypatch.chdir(tmp_path)
    kp, kv = gains
    gaits = [scaled_seed(0.5, 0.55), scaled_seed(0.7, 0.5), scaled_seed(0.4, 0.6)]
    kp_b = np.stack([kp, np.full_like(kp, 1e9), kp])
    kv_b = np.stack([kv, kv, kv])
    m = sim2.run(gaits, kp_b, kv_b).metrics
    assert m.diverged.tolist() == [False, True, False]
    assert m.cost_of_transport[1] == np.inf and m.tracking_rms_deg[1] == 180.0
    alone = sim2.run([gaits[0], gaits[2]], kp_b[[0, 2]], kv_b[[0, 2]]).metrics
    assert_metrics_equal(m, alone, rows_a=[0, 2], rows_b=slice(None))
    # MuJoCo's warning reached neither the terminal nor a log file in the working directory
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert "WARNING" not in capfd.readouterr().out


def test_recorded_qpos_frames(gains, sim2):
    kp, kv = gains
    gaits = [scaled_seed(0.5, 0.5), scaled_seed(0.5, 0.6)]
    res = sim2.run(gaits, kp, kv, record_qpos=True)
    assert res.qpos is not None and res.frame_times is not None and res.frames_valid is not None
    nb, nf, nq = res.qpos.shape
    assert (nb, nq) == (2, sim2.model.nq) and nf == res.frame_times.size
    np.testing.assert_array_equal(res.qpos[:, 0], np.tile(sim2.initial_state[1 : 1 + nq], (2, 1)))
    assert np.all(np.diff(res.frame_times) > 0)
    assert res.frames_valid[0] < res.frames_valid[1] <= nf
    # the trunk has moved from its standing position by the last frame
    assert not np.array_equal(res.qpos[:, -1, :3], res.qpos[:, 0, :3])


def test_control_table_equals_gait_targets_and_ramps_in():
    gaits = [seed_gait(), scaled_seed(0.5, 0.7)]
    t = np.arange(600) * 0.002
    table = batch_targets(gaits, joint_names(), t)
    for b, g in enumerate(gaits):
        np.testing.assert_allclose(table[b], targets(g, joint_names(), t), rtol=0, atol=1e-12)
    ramped = batch_targets(gaits, joint_names(), t, ramp_s=np.array([0.4, 0.0]))
    np.testing.assert_array_equal(ramped[0, 0], np.zeros(len(joint_names())))
    np.testing.assert_array_equal(ramped[0, 200:], table[0, 200:])
    np.testing.assert_array_equal(ramped[1], table[1])
    assert np.all(np.abs(ramped[0, :200]) <= np.abs(table[0, :200]) + 1e-15)


def test_bad_gain_shapes_and_config_are_refused(gains, sim2):
    kp, kv = gains
    with pytest.raises(ValueError, match="kp"):
        sim2.run([seed_gait()], kp[:3], kv)
    with pytest.raises(ValueError, match="cycles"):
        SimConfig(cycles=1.0, warmup_cycles=1.0)
