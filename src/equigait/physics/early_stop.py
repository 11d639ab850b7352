"""Early stop: simulate each candidate of a batch only until its outcome is settled.

Each candidate runs in chunks of `chunk_cycles` of its own period and stops as soon as it fell or diverged up to its window's end (the tests of `metrics.compute_metrics`, which
then reads nothing of it after that), or reached its window's end plus the metrics' look-ahead
(`metrics.margin_samples`; a batch otherwise runs every candidate to its longest member's end).
A chunk starts from the previous chunk's last full-physics state AND the solver's warm start
(`qacc_warmstart`, which mjSTATE_FULLPHYSICS does not hold: without it the next step differs in the
last bits), so every simulated row is bit-identical to one full-length `mujoco.rollout`'s, and so
is every Metrics field (tests/physics/test_early_stop.py).

Threads: the candidates are shared out to `nthread` Python threads, each calling a calling-thread
`mujoco.rollout.Rollout` (it releases the GIL while it steps) on the thread's own MjData; a
candidate is one task from its first chunk to its stop, so no thread waits for another between
chunks. One MjData per thread, not per candidate: a candidate's data stays in cache (one MjData per
candidate cost ~5 % more CPU per step, measured with bench/simulation.py's batch).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, TypeVar

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from equigait.physics.metrics import SensorLayout, Windows, divergence_step, margin_samples, trunk_down
from equigait.physics.metrics_types import Metrics
from equigait.physics.sim_config import SimConfig

T = TypeVar("T")

# Chunk length, in the candidate's own cycles: a fallen candidate runs at most this far past its
# fall; each chunk costs one rollout call and one fall check (~0.06 ms, against ~6 ms of stepping
# half a 1.2 s cycle at dt 2 ms).
CHUNK_CYCLES = 0.5


@dataclass
class StepCount:
    """Physics steps of a simulator's runs so far: simulated, and what full-length runs would take.
    `fallen_after`: steps simulated past a fallen candidate's first fall (work no metric reads).
    `last_rows`: (B,) the rows each candidate of the latest run simulated (a benchmark's like-for-like
    baseline steps exactly these)."""

    runs: int = 0
    candidates: int = 0
    simulated: int = 0
    full: int = 0
    fallen_after: int = 0
    fallen_after_full: int = 0
    last_rows: np.ndarray | None = None

    def add(self, metrics: Metrics, windows: Windows, nstep: int, simulated: np.ndarray | None) -> None:
        nb = windows.end.shape[0]
        full = np.full(nb, nstep, dtype=np.int64)
        rows = full if simulated is None else simulated
        fallen = np.asarray(metrics.fallen)
        fall = fall_sample(metrics, windows)
        self.runs += 1
        self.candidates += nb
        self.simulated += int(rows.sum())
        self.full += int(full.sum())
        self.fallen_after += int(np.maximum(rows - fall, 0)[fallen].sum())
        self.fallen_after_full += int((full - fall)[fallen].sum())
        self.last_rows = rows.copy()


def fall_sample(metrics: Metrics, windows: Windows) -> np.ndarray:
    """(B,) a fallen candidate's first fall sample (upright_fraction = fall / end); end otherwise."""
    return np.rint(np.asarray(metrics.upright_fraction) * np.maximum(windows.end, 1)).astype(np.int64)


def needed_rows(windows: Windows, config: SimConfig, nstep: int) -> np.ndarray:
    """(B,) rows each candidate's metrics read when it does not fail: to its window's end plus the
    metrics' look-ahead."""
    return np.minimum(windows.end + margin_samples(config, config.timestep), nstep)


def unconfirmed(
    metrics: Metrics, windows: Windows, config: SimConfig, simulated: np.ndarray, nstep: int
) -> np.ndarray:
    """Candidates stopped before their needed rows for a fall or divergence that compute_metrics, on
    the whole run, does not find among the simulated rows. The chunk test reads the same rows with
    the same functions, so only a last-bit difference of a vectorised arctan2 could do it; the
    caller simulates them again in full (`BatchSimulator.run`)."""
    fall = fall_sample(metrics, windows)
    settled = np.asarray(metrics.diverged) | (np.asarray(metrics.fallen) & (fall < simulated))
    need = needed_rows(windows, config, nstep)
    return np.flatnonzero((simulated < need) & ~settled)


class ChunkedRollout:
    """The early-stop loop of one simulator: per worker thread, one calling-thread Rollout and one
    MjData; a candidate runs all its chunks in one task on one thread, its warm start carried."""

    def __init__(
        self,
        model: mujoco.MjModel,
        config: SimConfig,
        layout: SensorLayout,
        *,
        t0: float,
        standing_height_m: float,
        nthread: int,
        chunk_cycles: float = CHUNK_CYCLES,
    ) -> None:
        if not chunk_cycles > 0:
            raise ValueError(f"chunk_cycles must be > 0, got {chunk_cycles}")
        self.model, self.config, self.layout = model, config, layout
        self.t0, self.standing_height_m = t0, standing_height_m
        self.chunk_cycles = float(chunk_cycles)
        self._local = threading.local()
        self._workers = ThreadPoolExecutor(nthread) if nthread > 1 else None

    def map(self, fn: Callable[[Any], T], items: Sequence[Any]) -> list[T]:
        """fn over items on the worker threads, in order (on this thread when there is one thread)."""
        if self._workers is None:
            return [fn(x) for x in items]
        return list(self._workers.map(fn, items))

    def close(self) -> None:
        if self._workers is not None:
            self._workers.shutdown()
            self._workers = None

    def run(
        self,
        models: list[mujoco.MjModel],
        initial_state: np.ndarray,
        control: np.ndarray,
        control_spec: int,
        state: np.ndarray,
        sensordata: np.ndarray,
        windows: Windows,
    ) -> np.ndarray:
        """Fill state/sensordata (B, nstep, .) as one full-length rollout would, each candidate
        simulated only until its outcome is settled; returns the (B,) rows simulated."""
        nb, nstep = state.shape[:2]
        chunk = np.maximum(1, np.rint(self.chunk_cycles * windows.period_s / self.config.timestep))
        need = needed_rows(windows, self.config, nstep)
        jobs = [(b, models[b], int(chunk[b]), int(need[b]), int(windows.end[b])) for b in range(nb)]

        def one(job: tuple[int, mujoco.MjModel, int, int, int]) -> int:
            return self.candidate(*job, initial_state, control, control_spec, state, sensordata)

        return np.asarray(self.map(one, jobs), dtype=np.int64)

    def candidate(
        self,
        b: int,
        model: mujoco.MjModel,
        chunk: int,
        need: int,
        end: int,
        initial_state: np.ndarray,
        control: np.ndarray,
        control_spec: int,
        state: np.ndarray,
        sensordata: np.ndarray,
    ) -> int:
        """Candidate b chunk by chunk on this thread's MjData; returns the rows it simulated."""
        roll = getattr(self._local, "rollout", None)
        if roll is None:
            roll = self._local.rollout = mj_rollout.Rollout(nthread=0)
            self._local.data = mujoco.MjData(self.model)
        d = self._local.data
        nstep = state.shape[1]
        state0 = initial_state[None, :]
        warm = np.zeros((1, self.model.nv))  # what a full rollout starts from
        a = e = rows = 0
        while a < need:
            e = rows = min(a + chunk, need)
            # every array is a C-contiguous view: the rollout writes straight into the batch's rows
            roll.rollout(
                [model], [d], state0, control[b : b + 1, a:e], control_spec=control_spec,
                skip_checks=True, nstep=e - a, initial_warmstart=warm,
                state=state[b : b + 1, a:e], sensordata=sensordata[b : b + 1, a:e],
            )  # fmt: skip
            if np.any(d.warning.number):
                # a full-length rollout stops at a warning and repeats its last row to the end:
                # the fill below is then that rollout's own rows
                rows = nstep
                break
            if self.settled(b, a, e, end, state, sensordata):
                break
            state0 = state[b : b + 1, e - 1]
            warm = d.qacc_warmstart[None, :].copy()
            a = e
        state[b, e:] = state[b, e - 1]
        sensordata[b, e:] = sensordata[b, e - 1]
        if rows < nstep:
            # fill, not simulation: the clock keeps running so that the fill is no stall (which
            # would read as a divergence); nothing reads these rows, `unconfirmed` checks that
            state[b, e:, 0] = self.t0 + self.config.timestep * np.arange(e + 1, nstep + 1)
        return rows

    def settled(self, b: int, a: int, e: int, end: int, state: np.ndarray, sensordata: np.ndarray) -> bool:
        """Did candidate b fall or diverge in rows [a, e), at or before its window's end?"""
        hi = min(e, end + 1)
        if hi <= a:
            return False
        cfg = self.config
        div = divergence_step(
            state[b : b + 1, a:hi], self.layout, cfg.timestep, self.t0, cfg.max_qvel, first_row=a
        )
        down = trunk_down(sensordata[b : b + 1, a:hi], self.layout, cfg, self.standing_height_m)
        return bool(div[0] < hi or down.any())
