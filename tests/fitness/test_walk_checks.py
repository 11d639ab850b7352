"""The credible-walk checks run the real simulation and can fail."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from equigait.anatomy import build_spec
from equigait.fitness import predict
from equigait.fitness.walk_checks import check_walk, nominal_passes
from equigait.gait import Gait
from equigait.gait.seed import seed_gait
from equigait.optimise.default_walk import default_walk, scaled_gait
from equigait.physics.floor_switch import simulate_switched
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

from .conftest import CYCLES, HIP, ideal_metrics

PINNED = Path(__file__).resolve().parents[1] / "data" / "calibration_aefa186"


def test_checks_fail_for_a_walk_that_falls() -> None:
    spec = build_spec(365.0)
    w = default_walk(spec)
    # the unoptimised reconstructed seed walk on much too soft joints: it falls
    falls = scaled_gait(seed_gait(), spec.hip_height_m, build_spec(10_000.0).hip_height_m)
    report = check_walk(spec, falls, w.kp * 0.05, w.kv * 0.05, cycles=3.0)
    names = [c.name for c in report.checks]
    assert len(names) == len(set(names)) == report.total == 19
    by = {c.name: c for c in report.checks}
    assert not by["never falls"].passed
    assert by["omega*dt <= 1 every joint"].passed  # 0.05 x the calibrated gains
    assert report.passed < report.total
    # far too stiff gains fail the numerical-margin check
    stiff = check_walk(spec, w.gait, w.kp * 50.0, w.kv, cycles=2.0)
    assert not {c.name: c for c in stiff.checks}["omega*dt <= 1 every joint"].passed
    assert np.isfinite(report.nominal.speed_mps[0])


def test_grip_check_fails_a_walk_that_changes_on_a_grippier_floor_and_passes_a_standing_horse() -> None:
    spec = build_spec(365.0)
    w = default_walk(
        spec, base_gait_file=PINNED / "base_gait.toml", base_range_file=PINNED / "sd_base_range.toml"
    )
    # the default walk at 365 d of the calibration shipped until 2026-12-24 (pinned in tests/data; the
    # faster walk shipped since falls there at 2 ms), at the checks' default 2 ms, walks the same walk
    # at friction 1.2 on the same floor (it fell there while MuJoCo's pyramid also softened the floor:
    # tests/physics/test_floor_softness.py)
    sliding = check_walk(spec, w.gait, w.kp, w.kv, cycles=6.0)
    assert [c.name for c in sliding.extra] == [
        "same walk at friction 1.2",
        "peak hind load <= 6.6 N/kg",
        "slip per stance <= 3 cm at 0.5 ms",
        "same walk from a 0.25-cycle start",
        "same walk from a 1-cycle start",
        "same walk at friction 1.2 once walking",
    ]
    assert {c.name: c for c in sliding.checks}["never falls"].passed
    assert sliding.extra[0].passed
    # and once walking (the floor switched at cycle 3 of the 6) it walks on at 1.2 at its speed, the
    # figure being the switched run's (physics/floor_switch.py)
    run = simulate_switched(
        spec, [w.gait], w.kp[None], w.kv[None], SimConfig(cycles=6.0), [(1.2, "pyramidal")], switch_cycle=3.0
    )
    nominal, (walking,) = run.nominal, run.switched
    assert sliding.extra[5].passed
    assert sliding.extra[5].value == (
        f"{walking.footfall_order[0]} speed {walking.speed_mps[0]:.3f} vs {nominal.speed_mps[0]:.3f} from cycle 3"
    )
    # the duty band's figures to 3 places, so a hoof just under 0.55 does not print as 0.55
    shown = {c.name: c for c in sliding.checks}["duty factor 0.55-0.70"].value
    assert shown == " ".join(f"{x:.3f}" for x in sliding.nominal.duty_factors[0])
    # hurried to 0.85 of its period, the same walk lands its hind hard (10.3 N/kg here; 6.5 at its
    # own period, on the base gait calibrated with the hind-load term)
    hurried = dataclasses.replace(w.gait, period_s=0.85 * w.gait.period_s)
    hard = check_walk(spec, hurried, w.kp, w.kv, cycles=6.0)
    assert {c.name: c for c in hard.checks}["never falls"].passed
    hind = float(hard.nominal.peak_hoof_load_n_per_kg[0, 1])
    assert hind > 6.6 and not hard.extra[1].passed
    # and on the grippier floor it is another walk (footfall LH, RF, LF, RH; 0.54 m/s against 1.00);
    # once walking too: its own walk after cycle 3 steps LH, RH, RF, LF, on the grippier floor LH, LF,
    # RH, RF
    assert not hard.extra[0].passed and not hard.extra[5].passed
    assert hard.extra[1].value == f"{hind:.2f} N/kg"
    # a horse standing square (every target its standing angle) stands at any friction
    standing = Gait(period_s=w.gait.period_s, curves={}, limb_phases=w.gait.limb_phases)
    still = check_walk(spec, standing, w.kp, w.kv, cycles=4.0)
    assert {c.name: c for c in still.checks}["never falls"].passed
    assert still.extra[0].passed
    # standing square, each hind hoof carries ~0.22 of body weight: ~2.2 N/kg, well inside
    assert 1.0 < float(still.nominal.peak_hoof_load_n_per_kg[0, 1]) < 3.5 and still.extra[1].passed
    # and it stands whichever way it is started, and on the grippier floor it meets standing
    assert still.extra[3].passed and still.extra[4].passed and still.extra[5].passed


def test_start_checks_read_the_walk_started_otherwise() -> None:
    """The shipped adult default walk at the checks' 2 ms: started over 0.25 cycle it walks the same
    walk (1.38 m/s against 1.40), started over 1 cycle it falls (bench/results/floor_switch_2026-12-24.md:
    the start is a knife edge), and each check's figure is the run started that way."""
    spec = build_spec(10000.0)
    w = default_walk(spec)
    report = check_walk(spec, w.gait, w.kp, w.kv, cycles=6.0)
    assert {c.name: c for c in report.checks}["never falls"].passed
    checks = {c.name: c for c in report.extra}
    quick, slow = checks["same walk from a 0.25-cycle start"], checks["same walk from a 1-cycle start"]
    assert quick.passed and not slow.passed
    for ramp, check in ((0.25, quick), (1.0, slow)):
        cfg = SimConfig(cycles=6.0, ramp_cycles=ramp, warmup_cycles=max(1.0, ramp + 0.5))
        m = simulate(spec, [w.gait], w.kp[None], w.kv[None], cfg).metrics
        assert check.value == f"{m.footfall_order[0] or '-'} speed {m.speed_mps[0]:.3f}"
    assert "-" in slow.value.split()[0]  # it fell: no footfall order


def test_timestep_checks_halve_and_quarter_the_runs_own_timestep() -> None:
    """A walk optimised at 1 ms is checked at 0.5 and 0.25 ms, and its converged slip at 0.25 ms:
    neither timestep check may be the nominal run again."""
    spec = build_spec(365.0)
    w = default_walk(spec)
    report = check_walk(spec, w.gait, w.kp, w.kv, cycles=3.0, base=SimConfig(timestep=0.001))
    names = [c.name for c in report.checks]
    assert "same walk at 0.5 ms" in names and "same walk at 0.25 ms" in names
    assert "same walk at 1 ms" not in names and report.total == 19
    slip = {c.name: c for c in report.extra}["slip per stance <= 3 cm at 0.25 ms"]
    # the check reads the walk simulated at 0.25 ms, not the nominal 1 ms run
    fine = simulate(spec, [w.gait], w.kp[None], w.kv[None], SimConfig(cycles=3.0, timestep=0.00025)).metrics
    assert slip.value.split()[:4] == [f"{x:.2f}" for x in fine.slip_per_stance_m[0] * 100.0]
    walks = not (fine.fallen[0] or fine.diverged[0])
    assert slip.passed == (walks and bool(np.all(fine.slip_per_stance_m[0] <= 0.03)))


def test_nominal_passes_known_answers() -> None:
    """Each nominal check on hand-made metrics: the ideal walk passes all ten, and each candidate
    spoilt in one figure, just past its limit, fails that check and only it (candidates are rows)."""
    target = predict(HIP).speed_mps
    spoilt = {
        "lateral footfall": {"footfall_order": "LH,RF,RH,LF"},
        "duty factor 0.55-0.70": {"duty_factors": [0.6, 0.6, 0.549, 0.6]},
        "speed within 10% of Froude": {"speed_mps": target * 0.899},
        "1 touchdown per hoof per cycle": {"touchdowns_per_cycle": [1.0, 1.0, 1.0, 1.1]},
        "planted duty >= 0.50": {"planted_duty_factors": [0.6, 0.499, 0.6, 0.6]},
        "slip per stance <= 3 cm": {"slip_per_stance_m": [0.0, 0.0, 0.0301, 0.0]},
        "drift <= 0.3 m / 20 cycles": {"lateral_drift_m": -0.151},  # per 10 cycles
        "|crab| <= 2 deg": {"crab_angle_deg": 2.01},
        "peak fore load <= 10 N/kg": {"peak_hoof_load_n_per_kg": [10.01, 4.0]},
        "per-joint CoT <= 0.6": {"cost_of_transport": 0.61},
    }
    n = len(spoilt) + 1
    m = ideal_metrics(n, duty_factors=np.full((n, 4), 0.6))
    arrays = {
        k: np.array(getattr(m, k)) for k in {f for v in spoilt.values() for f in v} - {"footfall_order"}
    }
    orders = list(m.footfall_order)
    for row, change in enumerate(spoilt.values(), start=1):
        for field, value in change.items():
            if field == "footfall_order":
                orders[row] = value
            else:
                arrays[field][row] = value
    m = dataclasses.replace(m, footfall_order=tuple(orders), **arrays)
    ok = nominal_passes(m, target_speed_mps=target, measured_cycles=CYCLES)
    assert list(ok) == list(spoilt)
    assert all(bool(v[0]) for v in ok.values())  # the ideal walk
    for row, name in enumerate(spoilt, start=1):
        assert [k for k, v in ok.items() if not v[row]] == [name], name
    # nothing measured fails
    nan = dataclasses.replace(m, slip_per_stance_m=np.full((n, 4), np.nan))
    assert not nominal_passes(nan, target_speed_mps=target, measured_cycles=CYCLES)[
        "slip per stance <= 3 cm"
    ].any()
