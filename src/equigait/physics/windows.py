"""Several measurement windows read from one rollout.

A walk is judged over more than one window of cycles: the walk checks read cycles [1, 20], the
searches' fitness [1, 4] (bench/cadence.py asks both of each cadence), and a floor switch compares
the walk after the switch with the nominal walk over the same cycles while the checks read the
nominal walk over their own window (physics/floor_switch.py, fitness/walk_checks.check_walk).
A window's metrics depend on its samples up to its end and the metrics' look-ahead past it
(metrics.margin_samples), never on what the run does later, so they read the same from one long
run as from a run of the window's own length: one rollout serves every window, bit for bit
(tests/physics/test_windows.py), at the cost of the longest.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from equigait.gait import Gait
from equigait.physics.metrics import Windows
from equigait.physics.metrics_types import Metrics
from equigait.physics.rollout import BatchSimulator, _quiet_mujoco
from equigait.physics.sim_config import SimConfig


@dataclass(frozen=True)
class Recorded:
    """A full-length rollout of a batch on the simulator's own config and floor."""

    windows: Windows  # the simulator config's windows
    nstep: int
    control: np.ndarray  # (B, nstep, nu)
    state: np.ndarray  # (B, nstep, nstate): row t is the state after step t
    sensordata: np.ndarray  # (B, nstep, nsensordata): row t is the state at time t0 + t dt
    models: list[mujoco.MjModel]  # each candidate's model (its gains)
    datas: list[mujoco.MjData]  # one per simulator thread, for runs that continue from these rows


def record(sim: BatchSimulator, gaits: Sequence[Gait], kp: np.ndarray, kv: np.ndarray) -> Recorded:
    """Every gait (kp, kv: (B, nj)) run to the end of the batch with no early stop and no
    perturbation (callers refuse a perturbed config), every state and sensor row kept."""
    nb = len(gaits)
    kp_b, kv_b = np.broadcast_to(kp, (nb, np.shape(kp)[-1])), np.broadcast_to(kv, (nb, np.shape(kv)[-1]))
    windows, nstep = sim.schedule(gaits)
    control = sim.control_table(gaits, nstep)
    models = sim.models_for(np.ascontiguousarray(kp_b), np.ascontiguousarray(kv_b))
    datas = [mujoco.MjData(models[0]) for _ in range(max(1, sim.nthread))]
    state = np.empty((nb, nstep, sim.initial_state.size))
    sensordata = np.empty((nb, nstep, sim.model.nsensordata))
    with _quiet_mujoco():
        mj_rollout.rollout(
            models, datas, sim.initial_state[None], control, state=state, sensordata=sensordata
        )
    return Recorded(windows, nstep, control, state, sensordata, models, datas)


def window_config(config: SimConfig, warmup_cycles: float, cycles: float) -> SimConfig:
    """`config` measuring cycles [warmup_cycles, cycles] of a run of `config.cycles`; refused
    (ValueError) unless 0 <= warmup_cycles < cycles <= config.cycles."""
    if not 0.0 <= warmup_cycles < cycles <= config.cycles:
        raise ValueError(
            f"a window must lie inside the run's {config.cycles:g} cycles with warm-up before its end, "
            f"got cycles [{warmup_cycles:g}, {cycles:g}]"
        )
    return replace(config, warmup_cycles=float(warmup_cycles), cycles=float(cycles))


def measure(sim: BatchSimulator, rec: Recorded, gaits: Sequence[Gait], window: SimConfig) -> Metrics:
    """The metrics of `rec` over `window`'s cycles (a `window_config` of the simulator's config)."""
    return sim.metrics_of(rec.sensordata, rec.state, rec.control, sim.schedule(gaits, window)[0], window)


def simulate_windows(
    spec_or_model: Any,
    gaits: Sequence[Gait],
    kp: np.ndarray,
    kv: np.ndarray,
    config: SimConfig,
    windows: Sequence[tuple[float, float]],
) -> list[Metrics]:
    """Each gait run once for `config.cycles`; its metrics over each (warmup_cycles, cycles) window,
    as a run of that window's own length would measure them (a fall counts from the start, up to
    the window's end)."""
    if config.perturbed:
        raise ValueError("simulate_windows runs unperturbed walks (no kick or push)")
    wins = [window_config(config, w, c) for w, c in windows]
    with BatchSimulator(spec_or_model, config) as sim:
        rec = record(sim, gaits, kp, kv)
        return [measure(sim, rec, gaits, w) for w in wins]
