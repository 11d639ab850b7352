"""physics/windows.py: windows read from one rollout measure what runs of their own length measure,
bit for bit (every Metrics field), for walking and for falling candidates; the nominal run of a
floor switch is the run of its config; windows outside the run are refused."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from equigait.physics.floor_switch import simulate_switched
from equigait.physics.metrics_types import Metrics, slice_metrics
from equigait.physics.rollout import BatchSimulator, simulate
from equigait.physics.sim_config import SimConfig
from equigait.physics.windows import record, simulate_windows

CONFIG = SimConfig(cycles=8.0, timestep=0.001)


def _same(a: Metrics, b: Metrics) -> None:
    for f in fields(Metrics):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y, equal_nan=True), f.name
        else:
            assert x == y, f.name


def _batch(walk):  # type: ignore[no-untyped-def]
    """The adult's default walk, the same 5 % slower, and the walk on a fifth of its stiffness (it
    falls in its first cycles)."""
    gaits = [walk.gait, replace(walk.gait, period_s=1.05 * walk.gait.period_s), walk.gait]
    kp = np.stack([walk.kp, walk.kp, 0.2 * walk.kp])
    kv = np.stack([walk.kv, walk.kv, walk.kv])
    return gaits, kp, kv


def test_windows_of_one_rollout_measure_what_their_own_runs_measure(adult_walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    gaits, kp, kv = _batch(w)
    windows = [(1.0, 8.0), (1.0, 4.0), (3.0, 8.0), (0.5, 2.5)]
    measured = simulate_windows(spec, gaits, kp, kv, CONFIG, windows)
    own = [
        simulate(spec, gaits, kp, kv, replace(CONFIG, warmup_cycles=a, cycles=b)).metrics for a, b in windows
    ]
    # the case is what it says: two walkers and a faller, and the windows measure different walks
    assert list(own[0].fallen) == [False, False, True]
    assert own[1].distance_m[0] < 0.6 * own[0].distance_m[0]
    for one, alone in zip(measured, own, strict=True):
        _same(one, alone)


def test_a_walk_alone_measures_what_it_measures_in_any_batch(adult_walk) -> None:  # type: ignore[no-untyped-def]
    """Every figure of a candidate is its own: alone, it gets the bits it gets beside a slower walk
    (which runs the batch longer) and a faller. Before 2026-12-25 its energy, cost of transport
    and mechanical power differed in the last bit (a masked einsum over the batch's time axis)."""
    spec, w = adult_walk
    gaits, kp, kv = _batch(w)
    batch = simulate(spec, gaits, kp, kv, CONFIG).metrics
    for b in range(len(gaits)):
        alone = simulate(spec, [gaits[b]], kp[b : b + 1], kv[b : b + 1], CONFIG).metrics
        _same(alone, slice_metrics(batch, b, b + 1))


def test_a_batch_measured_in_one_part_per_thread_is_the_batch_measured_whole(adult_walk) -> None:  # type: ignore[no-untyped-def]
    """BatchSimulator.metrics_of measures a batch in one part per thread: the same recorded runs
    measured by a one-thread and a three-thread simulator (parts of 1 candidate) agree bit for bit."""
    spec, w = adult_walk
    gaits, kp, kv = _batch(w)
    with (
        BatchSimulator(spec, replace(CONFIG, nthread=1)) as one,
        BatchSimulator(spec, replace(CONFIG, nthread=3)) as three,
    ):
        rec = record(one, gaits, kp, kv)
        _same(
            three.metrics_of(rec.sensordata, rec.state, rec.control, rec.windows),
            one.metrics_of(rec.sensordata, rec.state, rec.control, rec.windows),
        )


def test_the_nominal_run_of_a_floor_switch_is_its_configs_run(adult_walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    gaits, kp, kv = _batch(w)
    run = simulate_switched(spec, gaits, kp, kv, CONFIG, [(1.2, "pyramidal")], switch_cycle=3.0)
    _same(run.whole, simulate(spec, gaits, kp, kv, CONFIG).metrics)
    _same(run.nominal, simulate(spec, gaits, kp, kv, replace(CONFIG, warmup_cycles=3.0)).metrics)


@pytest.mark.parametrize("window", [(4.0, 4.0), (1.0, 9.0), (-0.5, 4.0)])
def test_a_window_outside_the_run_is_refused(adult_walk, window: tuple[float, float]) -> None:  # type: ignore[no-untyped-def]
    spec, w = adult_walk
    with pytest.raises(ValueError, match="inside the run's 8 cycles"):
        simulate_windows(spec, [w.gait], w.kp[None], w.kv[None], CONFIG, [window])
    with pytest.raises(ValueError, match="unperturbed"):
        simulate_windows(spec, [w.gait], w.kp[None], w.kv[None], replace(CONFIG, kick_mps=0.1), [(1.0, 4.0)])
