"""A floor changed once walking: each gait runs on the configured floor up to `switch_cycle` of its
own cycles, then on other floors (friction, cone), and is measured over cycles [switch_cycle, cycles].

Why: a replay from standing on another floor tests the start (the targets ramped in from square
standing) together with the floor, and the start is a knife edge: a start 0.1-0.5 cycle quicker or
slower fells about a quarter of the walks the searches select (bench/results/
floor_switch_2026-12-24.md). A walk that needs its hooves to slide falls or changes its walk on a
grippier floor it meets once walking; one that needs more grip than the floor gives, on a
slipperier one. On MuJoCo's pyramid each floor keeps the nominal floor's softness
(`model.set_ground_friction`, sim_config.floor_impratio), as every friction replay does.

The state carried across the switch is MuJoCo's full physics state (time, qpos, qvel, act); the
solver's warm start is not, so a switch to the same floor continues the walk to within a fraction
of a per cent, not bit for bit (tests/physics/test_floor_switch.py). Kicks and pushes are not
supported here (the continuation carries controls only).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from equigait.gait import Gait
from equigait.physics.metrics_types import Metrics
from equigait.physics.model import set_ground_friction
from equigait.physics.rollout import BatchSimulator, _quiet_mujoco
from equigait.physics.sim_config import CONES, SimConfig
from equigait.physics.windows import measure, record


def on_floor(model: mujoco.MjModel, friction: float, cone: str) -> mujoco.MjModel:
    """A copy of `model` on another floor: its cone, and its friction with the floor's softness kept."""
    if cone not in CONES:
        raise ValueError(f"cone must be one of {', '.join(CONES)}, got {cone!r}")
    m = copy.copy(model)
    m.opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")
    set_ground_friction(m, friction)  # on the pyramid it rescales impratio from the floor's own
    return m


@dataclass(frozen=True)
class SwitchedRun:
    """One rollout on the configured floor, continued on other floors from the switch."""

    whole: Metrics  # the configured floor over the config's own window [warmup_cycles, cycles]
    nominal: Metrics  # the configured floor over [switch_cycle, cycles]
    switched: tuple[Metrics, ...]  # each other floor over [switch_cycle, cycles]


def simulate_switched(
    spec_or_model: Any,
    gaits: Sequence[Gait],
    kp: np.ndarray,
    kv: np.ndarray,
    config: SimConfig,
    floors: Sequence[tuple[float, str]],
    *,
    switch_cycle: float,
) -> SwitchedRun:
    """Every gait (kp, kv: (B, nj)) run on `config`'s floor, and again from `switch_cycle` of its own
    period on each (friction, cone) floor, measured over cycles [switch_cycle, config.cycles] (a
    fall counts from the start, as in every run); and the nominal run over `config`'s own window
    too, read from the same rollout (physics/windows.py): what a run of `config` alone measures, bit
    for bit."""
    if config.perturbed:
        raise ValueError("the floor switch runs unperturbed walks (no kick or push)")
    if not 0.0 < switch_cycle < config.cycles:
        raise ValueError(
            f"switch_cycle must be inside the run's {config.cycles:g} cycles, got {switch_cycle}"
        )
    measured = replace(config, warmup_cycles=switch_cycle)
    nb = len(gaits)
    with BatchSimulator(spec_or_model, measured) as sim:
        rec = record(sim, gaits, kp, kv)
        windows, nstep, control = rec.windows, rec.nstep, rec.control
        state, sensordata = rec.state, rec.sensordata
        nominal = sim.metrics_of(sensordata, state, control, windows)
        whole = measure(sim, rec, gaits, config)
        k = windows.start  # the switch: the first measured sample, step k starts from state row k - 1
        n2 = int(nstep - k.min())
        start = state[np.arange(nb), k - 1]
        # the controls from step k on; past the table's end its last row (those steps are not measured)
        rows = np.minimum(k[:, None] + np.arange(n2)[None, :], nstep - 1)
        rest = np.ascontiguousarray(control[np.arange(nb)[:, None], rows])
        switched = []
        for friction, cone in floors:
            after = np.empty((nb, n2, state.shape[2]))
            after_sd = np.empty((nb, n2, sensordata.shape[2]))
            with _quiet_mujoco():
                mj_rollout.rollout(
                    [on_floor(m, friction, cone) for m in rec.models], rec.datas, start, rest,
                    state=after, sensordata=after_sd,
                )  # fmt: skip
            st, sd = state.copy(), sensordata.copy()
            for i in range(nb):
                n = nstep - int(k[i])
                st[i, k[i] :], sd[i, k[i] :] = after[i, :n], after_sd[i, :n]
            switched.append(sim.metrics_of(sd, st, control, windows))
    return SwitchedRun(whole=whole, nominal=nominal, switched=tuple(switched))
