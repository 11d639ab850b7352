"""compute_metrics on synthetic sensor traces whose answers are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from equigait.anatomy.names import HOOVES, joint_names
from equigait.physics.metrics import GRAVITY, SensorLayout, Windows, compute_metrics
from equigait.physics.sim_config import SimConfig

NJ = len(joint_names())
NQ, NV = 7 + NJ, 6 + NJ
DT = 0.002
MASS = 500.0
LAYOUT = SensorLayout(
    pos=slice(0, NJ),
    vel=slice(NJ, 2 * NJ),
    force=slice(2 * NJ, 3 * NJ),
    touch=slice(3 * NJ, 3 * NJ + 4),
    trunk_pos=slice(3 * NJ + 4, 3 * NJ + 7),
    trunk_quat=slice(3 * NJ + 7, 3 * NJ + 11),
    hoof_contact=slice(3 * NJ + 11, 3 * NJ + 35),
    hoof_kinematics=slice(3 * NJ + 35, 3 * NJ + 71),
    qvel=slice(1 + NQ, 1 + NQ + NV),
)
NSENSOR = 3 * NJ + 71
CONFIG = SimConfig(cycles=3.0, warmup_cycles=1.0)
PERIOD = 1.0
T_STEPS = int(round(3 * PERIOD / DT)) + 1
LOAD = 0.5 * MASS * GRAVITY  # well above the 2 % contact threshold


def walking_trace(nb: int = 1, speed: float = 1.5, duty: float = 0.6):
    """Hooves loaded for `duty` of each cycle, touching down at walk phases LH 0, LF .25, RH .5, RF .75."""
    t = np.arange(T_STEPS) * DT
    sd = np.zeros((nb, T_STEPS, NSENSOR))
    state = np.zeros((nb, T_STEPS, 1 + NQ + NV))
    state[:, :, 0] = t + DT
    touchdown = {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75}
    for h, hoof in enumerate(HOOVES):
        phase = np.mod(t / PERIOD - touchdown[hoof], 1.0)
        sd[:, :, 3 * NJ + h] = np.where(phase < duty, LOAD, 0.0)
    sd[:, :, LAYOUT.trunk_pos.start] = speed * t
    sd[:, :, LAYOUT.trunk_pos.start + 2] = 1.4
    sd[:, :, LAYOUT.trunk_quat.start] = 1.0
    return sd, state


def run(sd, state, targets=None, config=CONFIG):
    nb = sd.shape[0]
    windows = Windows(
        start=np.full(nb, int(round(PERIOD / DT))),
        end=np.full(nb, T_STEPS - 1),
        period_s=np.full(nb, PERIOD),
    )
    tg = np.zeros((nb, T_STEPS, NJ)) if targets is None else targets
    return compute_metrics(
        sd,
        state,
        tg,
        LAYOUT,
        windows,
        config,
        dt=DT,
        t0=0.0,
        mass_kg=MASS,
        hip_height_m=1.5,
        standing_height_m=1.4,
    )


def test_walk_pattern_gives_duty_footfall_order_phases_and_speed():
    sd, state = walking_trace(speed=1.5, duty=0.6)
    m = run(sd, state)
    np.testing.assert_allclose(m.duty_factors[0], 0.6, atol=1e-3)
    assert m.footfall_order == ("LH,LF,RH,RF",)
    got = dict(zip(HOOVES, m.footfall_phases[0], strict=True))
    for hoof, phase in {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75}.items():
        assert got[hoof] == pytest.approx(phase, abs=2e-3)
    assert m.speed_mps[0] == pytest.approx(1.5)
    assert m.distance_m[0] == pytest.approx(3.0)  # two measured cycles of 1 s
    assert m.stride_length_m[0] == pytest.approx(1.5)
    assert m.relative_stride_length[0] == pytest.approx(1.0)
    # duty 0.6 with four evenly spread hooves: always 2 or 3 loaded
    assert m.support_fraction[0] == 1.0
    assert not m.fallen[0] and not m.diverged[0]


def test_bouncing_gait_loses_support_fraction():
    sd, state = walking_trace(duty=0.3)
    m = run(sd, state)
    assert m.support_fraction[0] == pytest.approx(0.2, abs=5e-3)  # 2 overlapping hooves 0.05 of each quarter


def test_debounce_removes_short_blips_and_gaps_but_keeps_real_ones():
    sd, state = walking_trace(duty=0.6)
    lf = 3 * NJ + HOOVES.index("LF")
    base = run(sd.copy(), state).duty_factors[0, 0]
    blips = sd.copy()
    blips[0, 700:705, lf] = 0.0  # 10 ms gap inside LF's stance
    blips[0, 1450:1455, lf] = LOAD  # 10 ms blip in its swing
    assert run(blips, state).duty_factors[0, 0] == pytest.approx(base)
    real_gap = sd.copy()
    real_gap[0, 700:720, lf] = 0.0  # 40 ms: a real lift-off
    assert run(real_gap, state).duty_factors[0, 0] < base - 0.005


def test_energy_cost_of_transport_and_tracking():
    sd, state = walking_trace(speed=1.0)
    sd[:, :, LAYOUT.force] = 10.0
    sd[:, :, LAYOUT.vel] = -2.0  # power is |tau * qdot|, negative work costs too
    targets = np.zeros((1, T_STEPS, NJ))
    sd[:, :, LAYOUT.pos.start + 3] = np.deg2rad(2.0)
    m = run(sd, state, targets)
    energy = 20.0 * NJ * 2.0  # W per joint * joints * measured seconds
    assert m.energy_j[0] == pytest.approx(energy)
    assert m.cost_of_transport[0] == pytest.approx(energy / (MASS * GRAVITY * 2.0))
    assert m.tracking_rms_per_joint_deg[0, 3] == pytest.approx(2.0)
    assert m.tracking_rms_per_joint_deg[0, 0] == 0.0
    assert m.tracking_rms_deg[0] == pytest.approx(2.0 / np.sqrt(NJ))


def test_standing_still_has_infinite_cost_of_transport_and_no_footfalls():
    sd, state = walking_trace(speed=0.0, duty=1.0)
    sd[:, :, LAYOUT.force] = 1.0
    sd[:, :, LAYOUT.vel] = 1.0
    m = run(sd, state)
    assert m.cost_of_transport[0] == np.inf
    assert m.duty_factor[0] == 1.0
    assert m.footfall_order == ("",)
    np.testing.assert_array_equal(m.footfall_phases[0], np.zeros(4))


@pytest.mark.parametrize(
    ("roll_deg", "drop", "fallen"), [(30.0, 1.0, False), (40.0, 1.0, True), (0.0, 0.6, True)]
)
def test_fall_from_tilt_or_height(roll_deg, drop, fallen):
    sd, state = walking_trace()
    half = np.deg2rad(roll_deg) / 2
    sd[0, 900:, LAYOUT.trunk_quat] = [np.cos(half), np.sin(half), 0.0, 0.0]
    sd[0, 900:, LAYOUT.trunk_pos.start + 2] *= drop
    assert run(sd, state).fallen[0] == fallen


def test_divergence_from_stalled_time_or_runaway_speed_gets_placeholders():
    sd, state = walking_trace(nb=3)
    state[1, 1000:, 0] = state[1, 999, 0]  # time stops: MuJoCo reset the data and the rollout froze
    state[2, 1200, LAYOUT.qvel.start + 8] = 1e4
    sd[1, 1000:] = np.nan
    m = run(sd, state)
    assert m.diverged.tolist() == [False, True, True]
    for i in (1, 2):
        assert m.distance_m[i] == 0.0 and m.duty_factor[i] == 0.0 and m.cost_of_transport[i] == np.inf
        assert m.tracking_rms_deg[i] == 180.0 and m.footfall_order[i] == ""
    assert m.footfall_order[0] == "LH,LF,RH,RF"
    for f in ("distance_m", "speed_mps", "energy_j", "duty_factor", "support_fraction", "tracking_rms_deg"):
        assert np.all(np.isfinite(getattr(m, f))), f


def test_a_fallen_candidates_run_ends_at_its_fall():
    """Distance up to the fall, no divergence after it, placeholders for the window's measures: what
    follows the fall is never read (so early stop may skip simulating it)."""
    sd, state = walking_trace(nb=3, speed=1.5)
    start = int(round(PERIOD / DT))
    fall = 1200
    for i in (0, 1):
        sd[i, fall:, LAYOUT.trunk_pos.start + 2] = 0.5  # trunk on the ground
    state[1, 1300:, 0] = state[1, 1299, 0]  # then the simulation blows up
    sd[1, 1300:] = np.nan
    sd[2, 300:, LAYOUT.trunk_pos.start + 2] = 0.5  # falls during the warm-up cycle
    m = run(sd, state)
    assert m.fallen.tolist() == [True, True, True] and m.diverged.tolist() == [False, False, False]
    end = T_STEPS - 1
    np.testing.assert_array_equal(m.upright_fraction, [fall / end, fall / end, 300 / end])
    x = sd[0, :, LAYOUT.trunk_pos.start]
    assert m.distance_m.tolist() == [x[fall] - x[start], x[fall] - x[start], 0.0]
    for i in range(3):
        assert m.duty_factor[i] == 0.0 and m.cost_of_transport[i] == np.inf and m.footfall_order[i] == ""
        assert m.tracking_rms_deg[i] == 180.0 and m.speed_mps[i] == 0.0
