"""bench/floor_switch.py on cases with known answers: a switch to the nominal floor itself continues the
walk (to a fraction of a per cent: the solver's warm start is not carried), a floor with almost no
grip is not the same walk (the check can fail), the start at the runs' own ramp is the runs' start,
and a bad floor is one line naming it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import floor_switch as fs  # bench/, on the tests' path (pyproject.toml)
from equigait.errors import InputError
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import DEFAULT_CONE, DEFAULT_FRICTION, SimConfig

CYCLES, SWITCH = 8.0, 3.0


def test_a_switch_to_the_same_floor_walks_on_and_a_floor_without_grip_does_not(adult_walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    # two walks in one batch, the second at another period (each switched at its own cycle 3)
    slower = replace(w.gait, period_s=w.gait.period_s * 1.05)
    (same, ice), (same_slow, _) = fs.switch_floors(
        spec, [w.gait, slower], np.stack([w.kp, w.kp]), np.stack([w.kv, w.kv]),
        [(DEFAULT_FRICTION, DEFAULT_CONE), (0.05, "pyramidal")], timestep=0.001, cycles=CYCLES,
        switch_cycle=SWITCH,
    )  # fmt: skip
    alone = fs.switch_floors(
        spec, [slower], w.kp[None], w.kv[None], [(DEFAULT_FRICTION, DEFAULT_CONE)], timestep=0.001,
        cycles=CYCLES, switch_cycle=SWITCH,
    )[0][0]  # fmt: skip
    assert same_slow == alone  # a walk's figures do not depend on its batch
    assert same_slow.same_walk
    assert same.nominal_speed_mps > 1.0  # the unswitched run walks
    assert not same.fell
    assert same.speed_mps == pytest.approx(same.nominal_speed_mps, rel=0.005)
    assert same.same_walk
    assert not ice.same_walk  # at friction 0.05 the hooves cannot push off
    assert ice.fell or ice.speed_mps < 0.95 * ice.nominal_speed_mps


def test_the_start_at_the_runs_ramp_is_the_runs_start(adult_walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    ((fell, speed),) = fs.starts(spec, w.gait, w.kp, w.kv, [0.5], timestep=0.001, cycles=CYCLES)
    m = simulate(spec, [w.gait], w.kp[None], w.kv[None], SimConfig(cycles=CYCLES, timestep=0.001)).metrics
    assert not fell
    assert speed == float(m.speed_mps[0])


def test_floors_are_parsed_and_a_bad_one_is_named() -> None:
    assert fs.parse_floors("0.6@pyramidal,1.2@elliptic") == [(0.6, "pyramidal"), (1.2, "elliptic")]
    for bad in ("1.2@round", "x@pyramidal", "0@elliptic", "1.2"):
        with pytest.raises(InputError, match="--floors") as exc:
            fs.parse_floors(bad)
        assert repr(bad) in str(exc.value)
