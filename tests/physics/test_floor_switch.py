"""physics/floor_switch.py on cases with known answers: a switch to the floor the walk is already on
continues it (the solver's warm start is not carried, so to a fraction of a per cent), a floor with
almost no grip fells it, a walk's figures do not depend on its batch, and kicks or a switch outside
the run are refused."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from equigait.anatomy import build_spec
from equigait.optimise.default_walk import default_walk
from equigait.physics.floor_switch import on_floor, simulate_switched
from equigait.physics.model import build_model
from equigait.physics.sim_config import DEFAULT_CONE, DEFAULT_FRICTION, SimConfig, floor_impratio

CONFIG = SimConfig(cycles=8.0, timestep=0.001)


def test_the_same_floor_continues_the_walk_and_ice_fells_it(adult_walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    slower = replace(w.gait, period_s=1.05 * w.gait.period_s)
    kp, kv = np.stack([w.kp, w.kp]), np.stack([w.kv, w.kv])
    run = simulate_switched(
        spec, [w.gait, slower], kp, kv, CONFIG, [(DEFAULT_FRICTION, DEFAULT_CONE), (0.05, "pyramidal")],
        switch_cycle=3.0,
    )  # fmt: skip
    nominal, (same, ice) = run.nominal, run.switched
    assert not nominal.fallen.any() and np.all(nominal.speed_mps > 1.0)
    assert not same.fallen.any()
    np.testing.assert_allclose(same.speed_mps, nominal.speed_mps, rtol=0.005)
    np.testing.assert_allclose(same.duty_factors, nominal.duty_factors, atol=0.01)
    assert same.footfall_order == nominal.footfall_order
    assert ice.fallen.all()  # at friction 0.05 the hooves cannot push off
    # the slower walk alone gets the figures it got in the batch
    run = simulate_switched(
        spec, [slower], w.kp[None], w.kv[None], CONFIG, [(DEFAULT_FRICTION, DEFAULT_CONE)], switch_cycle=3.0
    )
    alone, (alone_same,) = run.nominal, run.switched
    assert float(alone.speed_mps[0]) == float(nominal.speed_mps[1])
    assert float(alone_same.speed_mps[0]) == float(same.speed_mps[1])


def test_a_walk_that_needs_its_hooves_to_slide_changes_on_a_grippier_floor() -> None:
    """The 365 d default walk of the calibration shipped until 2026-12-24 (tests/data), switched to
    friction 1.2 after 6 of its 20 cycles at 1 ms, drops to about half its speed (0.54 against 1.08
    m/s: bench/results/floor_switch_2026-12-24.md); the same walk switched to friction 0.6 walks on."""
    from pathlib import Path

    pinned = Path(__file__).resolve().parents[1] / "data" / "calibration_aefa186"
    spec = build_spec(365.0)
    w = default_walk(
        spec, base_gait_file=pinned / "base_gait.toml", base_range_file=pinned / "sd_base_range.toml"
    )
    run = simulate_switched(
        spec, [w.gait], w.kp[None], w.kv[None], SimConfig(cycles=20.0, timestep=0.001),
        [(1.2, "pyramidal"), (0.6, "pyramidal")], switch_cycle=6.0,
    )  # fmt: skip
    nominal, (grip, low) = run.nominal, run.switched
    assert not nominal.fallen[0] and not low.fallen[0]
    assert float(grip.speed_mps[0]) < 0.7 * float(nominal.speed_mps[0])


def test_another_floor_keeps_the_floor_softness_and_bad_runs_are_refused(adult_walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    m = on_floor(build_model(spec), 1.2, "pyramidal")
    assert m.opt.impratio == pytest.approx(floor_impratio(1.2, "pyramidal"))
    assert on_floor(build_model(spec), 1.2, "elliptic").opt.impratio == 1.0
    with pytest.raises(ValueError, match="cone"):
        on_floor(build_model(spec), 1.2, "round")
    with pytest.raises(ValueError, match="unperturbed"):
        simulate_switched(
            spec, [w.gait], w.kp[None], w.kv[None], replace(CONFIG, kick_mps=0.1), [], switch_cycle=3.0
        )
    with pytest.raises(ValueError, match="switch_cycle"):
        simulate_switched(spec, [w.gait], w.kp[None], w.kv[None], CONFIG, [], switch_cycle=8.0)
