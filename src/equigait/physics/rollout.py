"""Batched simulation of gait candidates with `mujoco.rollout`, and their metrics.

One `BatchSimulator` holds what a generation needs between calls: a live `mujoco.rollout.Rollout`
thread pool (the function form rebuilds its pool on every call), one MjData per thread, one MjModel
copy per candidate slot (each candidate has its own spring-damper gains) and the output buffers.
Everything a run needs is computed by numpy over the whole batch: the control table, the metrics.

Early stop (`early_stop.py`; on unless a run records frames or trajectories) simulates each
candidate only until its outcome is settled, with the same Metrics bit for bit.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from equigait.anatomy import names
from equigait.gait.model import Gait
from equigait.physics.buffers import MAX_BATCH_BYTES, Buffer
from equigait.physics.control_table import batch_targets
from equigait.physics.early_stop import CHUNK_CYCLES, ChunkedRollout, StepCount, unconfirmed
from equigait.physics.metrics import SensorLayout, Windows, compute_metrics, margin_samples
from equigait.physics.metrics_types import Metrics, concat_metrics
from equigait.physics.sim_config import SimConfig

FULL_PHYSICS = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
CTRL = int(mujoco.mjtState.mjSTATE_CTRL)
XFRC = int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)
STAND_KEY = "stand"


@dataclass(frozen=True)
class BatchResult:
    metrics: Metrics
    qpos: np.ndarray | None = None  # (B, F, nq) at SimConfig.frame_rate, from t = 0
    frame_times: np.ndarray | None = None  # (F,) seconds
    frames_valid: np.ndarray | None = None  # (B,) frames within each candidate's own run
    trajectory: Trajectory | None = None  # every step of every candidate (record_trajectory=True)


@dataclass(frozen=True)
class Trajectory:
    """Every simulated step, sample k at time t0 + k dt (the state the step from it starts with).

    hoof_force: world-frame ground reaction force on each hoof's sole (order HOOVES: LF, RF, LH, RH),
    summed over its contacts. end: each candidate's own last sample (its window's end)."""

    time: np.ndarray  # (T,)
    qpos: np.ndarray  # (B, T, nq)
    qvel: np.ndarray  # (B, T, nv)
    ctrl: np.ndarray  # (B, T, nu)
    hoof_force: np.ndarray  # (B, T, 4, 3)
    start: np.ndarray  # (B,) first sample of each candidate's measurement window
    end: np.ndarray  # (B,)


@contextmanager
def _quiet_mujoco() -> Iterator[None]:
    """Keep MuJoCo's instability warnings off stdout (it would corrupt --json) and out of
    MUJOCO_LOG.TXT in the working directory; divergence is read from the returned states."""
    saved = mujoco.MjLogConfig.get()
    console, logfile = saved.logto_console, saved.logto_file
    saved.logto_console = False
    saved.logto_file = False
    saved.set()
    try:
        yield
    finally:
        saved.logto_console = console
        saved.logto_file = logfile
        saved.set()


def _as_batch(values: np.ndarray, nb: int, nj: int, what: str) -> np.ndarray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.shape not in ((nb, nj), (nj,), ()):
        raise ValueError(f"{what} must have shape ({nb}, {nj}) or ({nj},), got {arr.shape}")
    return np.broadcast_to(arr, (nb, nj))


class BatchSimulator:
    """Simulates batches of gaits on one horse model; reuse it across generations.

    spec_or_model: a `HorseSpec` (built with `equigait.physics.model.build_model`) or an MjModel
    following the names/sensors contract with a "stand" keyframe. For a bare MjModel, mass is its
    total mass and hip height the mean height of the hip joints at the stand keyframe, unless given.
    """

    def __init__(
        self,
        spec_or_model: Any,
        config: SimConfig | None = None,
        *,
        mass_kg: float | None = None,
        hip_height_m: float | None = None,
        early_stop: bool = True,
        chunk_cycles: float = CHUNK_CYCLES,
        max_batch_bytes: int = MAX_BATCH_BYTES,
    ) -> None:
        self.config = config or SimConfig()
        self.max_batch_bytes = int(max_batch_bytes)
        self.early_stop = bool(early_stop)
        self.steps = StepCount()
        if isinstance(spec_or_model, mujoco.MjModel):
            base = copy.copy(spec_or_model)
        else:
            from equigait.physics.model import build_model

            c = self.config
            base = build_model(spec_or_model, timestep=c.timestep, friction=c.friction, cone=c.cone)
            mass_kg = mass_kg if mass_kg is not None else float(spec_or_model.mass_kg)
            hip_height_m = hip_height_m if hip_height_m is not None else float(spec_or_model.hip_height_m)
        base.opt.timestep = self.config.timestep
        base.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{self.config.integrator.upper()}")
        base.opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{self.config.cone.upper()}")
        from equigait.physics.model import set_ground_friction

        set_ground_friction(base, self.config.friction)
        self.model = base
        self.joints = names.joint_names()
        if base.nu != len(self.joints):
            raise ValueError(f"model has {base.nu} actuators, expected {len(self.joints)} (one per joint)")
        self.layout = SensorLayout.of(base)

        data = mujoco.MjData(base)
        key = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_KEY, STAND_KEY)
        if key < 0:
            raise ValueError(f"model has no {STAND_KEY!r} keyframe")
        mujoco.mj_resetDataKeyframe(base, data, key)
        data.ctrl[:] = 0.0  # square standing
        mujoco.mj_forward(base, data)
        self.initial_state = np.empty(mujoco.mj_stateSize(base, FULL_PHYSICS))
        mujoco.mj_getState(base, data, self.initial_state, FULL_PHYSICS)
        self.t0 = float(data.time)
        self.standing_height_m = float(data.sensordata[self.layout.trunk_pos][2])
        self.mass_kg = float(mass_kg) if mass_kg is not None else float(base.body_subtreemass[0])
        if hip_height_m is None:
            hips = [data.joint(f"{names.limb_prefix(s, 'hind')}_hip").xanchor[2] for s in names.SIDES]
            hip_height_m = float(np.mean(hips))
        self.hip_height_m = float(hip_height_m)

        self.nthread = self.config.threads
        # nthread 0: the pool is not started and a single MjData runs on the calling thread
        self._pool = mj_rollout.Rollout(nthread=self.nthread if self.nthread > 1 else 0)
        self._datas = [mujoco.MjData(base) for _ in range(self.nthread)]
        self._models: list[mujoco.MjModel] = []
        self._chunks = ChunkedRollout(
            base, self.config, self.layout, t0=self.t0, standing_height_m=self.standing_height_m,
            nthread=self.nthread, chunk_cycles=chunk_cycles,
        )  # fmt: skip
        self._control = Buffer()
        self._state = Buffer()
        self._sensordata = Buffer()

    # -- lifecycle -------------------------------------------------------------------------------
    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None  # type: ignore[assignment]
        self._chunks.close()

    def __enter__(self) -> BatchSimulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- running ---------------------------------------------------------------------------------
    def schedule(self, gaits: Sequence[Gait], config: SimConfig | None = None) -> tuple[Windows, int]:
        """Each candidate's measurement window in samples and the batch's number of steps; `config`
        (default the simulator's) may measure another window (its warmup_cycles and cycles)."""
        c = config or self.config
        dt = self.config.timestep
        periods = np.array([g.period_s for g in gaits], dtype=np.float64)
        start = np.rint(c.warmup_cycles * periods / dt).astype(np.int64)
        end = np.maximum(np.rint(c.cycles * periods / dt).astype(np.int64), start + 1)
        # past the longest window by the metrics' look-ahead, so every candidate's metrics depend on
        # its own samples only, never on the batch it shares (see metrics.margin_samples)
        return Windows(start=start, end=end, period_s=periods), int(end.max()) + margin_samples(
            self.config, dt
        )

    def batch_limit(self, nstep: int) -> int:
        """How many candidates of `nstep` steps one rollout call holds within `max_batch_bytes` (>= 1)."""
        width = self.initial_state.size + self.model.nsensordata + len(self.joints)
        if self.config.perturbed:
            width += 6 * self.model.nbody  # the applied body forces travel with the controls
        return max(1, self.max_batch_bytes // (8 * nstep * width))

    def models_for(self, kp: np.ndarray, kv: np.ndarray) -> list[mujoco.MjModel]:
        """A model per candidate with its gains: one copy per distinct gain row (bit for bit), shared
        by the candidates that have it; copies are kept and reused between calls. Sharing matters:
        a gait phase gives every candidate the same gains, and stepping 75 copies of the model
        cost 27.4 us/step against 24.5 for one shared (cache misses; 365-day horse, 1 thread,
        2026-12-20), and the model is read-only while it steps."""
        from equigait.physics.model import set_gains

        slot: dict[bytes, int] = {}  # gain row -> its copy's index
        rows = []
        for k, b in zip(kp, kv, strict=True):
            key = k.tobytes() + b.tobytes()
            if key not in slot:
                slot[key] = len(slot)
                if len(self._models) < len(slot):
                    self._models.append(copy.copy(self.model))
                set_gains(self._models[slot[key]], k, b)
            rows.append(slot[key])
        return [self._models[j] for j in rows]

    def control_table(self, gaits: Sequence[Gait], nstep: int, out: np.ndarray | None = None) -> np.ndarray:
        """(B, nstep, nu) targets; control t drives the step from time t0 + t*dt."""
        times = self.t0 + self.config.timestep * np.arange(nstep)
        ramp = self.config.ramp_cycles * np.array([g.period_s for g in gaits])
        return batch_targets(gaits, self.joints, times - self.t0, ramp_s=ramp, out=out)

    def run(
        self,
        gaits: Sequence[Gait],
        kp: np.ndarray,
        kv: np.ndarray,
        *,
        record_qpos: bool = False,
        record_trajectory: bool = False,
        early_stop: bool | None = None,
    ) -> BatchResult:
        """Simulate every gait with its gains (kp, kv: (B, nj) or (nj,), joint_names() order).
        early_stop None: the simulator's setting; recording frames or trajectories runs full length."""
        if self._pool is None:
            raise RuntimeError("BatchSimulator is closed")
        nb, nj = len(gaits), len(self.joints)
        if nb == 0:
            raise ValueError("run() needs at least one gait")
        kp_b = _as_batch(kp, nb, nj, "kp")
        kv_b = _as_batch(kv, nb, nj, "kv")
        windows, nstep = self.schedule(gaits)
        limit = self.batch_limit(nstep)
        if nb > limit and not (record_qpos or record_trajectory):
            # balanced sub-batches, one after another: memory bounded by max_batch_bytes
            parts = -(-nb // limit)
            size = -(-nb // parts)
            part_metrics: list[Metrics] = []
            part_rows: list[np.ndarray] = []
            for i in range(0, nb, size):
                sl = slice(i, i + size)
                part_metrics.append(self.run(gaits[sl], kp_b[sl], kv_b[sl], early_stop=early_stop).metrics)
                assert self.steps.last_rows is not None  # set by the run just made
                part_rows.append(self.steps.last_rows)
            self.steps.last_rows = np.concatenate(part_rows)  # the whole batch's, as for one call
            return BatchResult(metrics=concat_metrics(part_metrics))
        models = self.models_for(kp_b, kv_b)

        control_spec = CTRL
        if self.config.perturbed:
            # controls plus the applied body forces of the kick and the push (mjSTATE_XFRC_APPLIED)
            width = nj + 6 * self.model.nbody
            control = self._control.view(nb, nstep, width)
            control[:] = 0.0
            control[:, :, :nj] = self.control_table(gaits, nstep)
            control[:, :, nj:] = self.perturbation_forces(windows, nstep).reshape(nb, nstep, -1)
            control_spec = CTRL | XFRC
        else:
            control = self.control_table(gaits, nstep, out=self._control.view(nb, nstep, nj))
        state = self._state.view(nb, nstep, self.initial_state.size)
        sensordata = self._sensordata.view(nb, nstep, self.model.nsensordata)
        stop = self.early_stop if early_stop is None else bool(early_stop)
        simulated = None
        with _quiet_mujoco():
            if stop and not (record_qpos or record_trajectory):
                simulated = self._chunks.run(
                    models, self.initial_state, control, control_spec, state, sensordata, windows
                )
            else:
                self._pool.rollout(
                    models,
                    self._datas,
                    self.initial_state[None, :],
                    control,
                    control_spec=control_spec,
                    state=state,
                    sensordata=sensordata,
                )
        metrics = self.metrics_of(sensordata, state, control[:, :, :nj], windows)
        lost = None if simulated is None else unconfirmed(metrics, windows, self.config, simulated, nstep)
        if simulated is not None and lost is not None and lost.size:
            # the early stop's safety net (see `early_stop.unconfirmed`): these run in full
            st, sd = np.empty((lost.size, *state.shape[1:])), np.empty((lost.size, *sensordata.shape[1:]))
            with _quiet_mujoco():
                self._pool.rollout(
                    [models[i] for i in lost], self._datas, self.initial_state[None, :],
                    np.ascontiguousarray(control[lost]), control_spec=control_spec, state=st, sensordata=sd,
                )  # fmt: skip
            state[lost], sensordata[lost] = st, sd
            simulated[lost] = nstep
            metrics = self.metrics_of(sensordata, state, control[:, :, :nj], windows)
        control = control[:, :, :nj]
        self.steps.add(metrics, windows, nstep, simulated)
        trajectory = self._trajectory(state, sensordata, control, windows) if record_trajectory else None
        if not record_qpos:
            return BatchResult(metrics=metrics, trajectory=trajectory)
        return replace(self._with_frames(metrics, state, windows, nstep), trajectory=trajectory)

    def _trajectory(
        self, state: np.ndarray, sensordata: np.ndarray, control: np.ndarray, windows: Windows
    ) -> Trajectory:
        nb, nt = state.shape[:2]
        nq, nv = self.model.nq, self.model.nv
        full = np.empty((nb, nt, state.shape[2]))
        full[:, 0] = self.initial_state
        full[:, 1:] = state[:, :-1]
        force = sensordata[:, :, self.layout.hoof_contact].reshape(nb, nt, len(names.HOOVES), 6)[..., 0:3]
        return Trajectory(
            time=self.t0 + self.config.timestep * np.arange(nt),
            qpos=full[:, :, 1 : 1 + nq].copy(),
            qvel=full[:, :, 1 + nq : 1 + nq + nv].copy(),
            ctrl=np.array(control),
            hoof_force=np.array(force),
            start=windows.start.copy(),
            end=windows.end.copy(),
        )

    def perturbation_forces(self, windows: Windows, nstep: int) -> np.ndarray:
        """(B, nstep, nbody, 6) applied forces (world frame, at each body's centre of mass) of the
        configured kick and push; each candidate's cycles are counted in its own period."""
        cfg, dt = self.config, self.config.timestep
        nb = windows.period_s.shape[0]
        xfrc = np.zeros((nb, nstep, self.model.nbody, 6))
        if cfg.kick_mps != 0.0:
            # m_i dv / dt on every body for one step: the whole horse's lateral velocity changes by dv
            k = np.rint(cfg.kick_cycle * windows.period_s / dt).astype(np.int64)
            xfrc[np.arange(nb), np.minimum(k, nstep - 1), :, 1] = self.model.body_mass * (cfg.kick_mps / dt)
        if cfg.push_n != 0.0:
            trunk = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
            k0 = np.rint(cfg.push_cycle * windows.period_s / dt).astype(np.int64)
            n = max(1, int(round(cfg.push_duration_s / dt)))
            for b in range(nb):
                xfrc[b, k0[b] : k0[b] + n, trunk, 1] = cfg.push_n
        return xfrc

    def metrics_of(
        self,
        sensordata: np.ndarray,
        state: np.ndarray,
        control: np.ndarray,
        windows: Windows,
        config: SimConfig | None = None,
    ) -> Metrics:
        """Metrics of recorded runs of this simulator's horse (from `run`, or any loop that records
        the same state and sensor arrays); `config`: the one whose `schedule` gave `windows`. The
        batch is measured in one part per thread: numpy releases the GIL in its array loops, and
        a candidate's figures are the same bits in any part (walk_metrics.window_sum)."""
        c, nb = config or self.config, state.shape[0]
        n = max(1, min(self.nthread, nb))
        horse = {"dt": self.config.timestep, "t0": self.t0, "mass_kg": self.mass_kg}
        horse |= {"hip_height_m": self.hip_height_m, "standing_height_m": self.standing_height_m}

        def part(r: slice) -> Metrics:
            return compute_metrics(
                sensordata[r], state[r], control[r], self.layout, windows.take(r), c, **horse
            )

        return concat_metrics(
            self._chunks.map(part, [slice(i * nb // n, (i + 1) * nb // n) for i in range(n)])
        )

    def _with_frames(self, metrics: Metrics, state: np.ndarray, windows: Windows, nstep: int) -> BatchResult:
        dt = self.config.timestep
        stride = max(1, int(round(1.0 / (self.config.frame_rate * dt))))
        steps = np.arange(0, nstep + 1, stride)  # qpos at t0 + k*dt is state row k-1 (row -1: initial)
        nq = self.model.nq
        qpos = np.empty((state.shape[0], steps.size, nq))
        qpos[:, 0] = self.initial_state[1 : 1 + nq]
        qpos[:, 1:] = state[:, steps[1:] - 1, 1 : 1 + nq]
        frames_valid = np.searchsorted(steps, windows.end, side="right")
        return BatchResult(
            metrics=metrics, qpos=qpos, frame_times=self.t0 + steps * dt, frames_valid=frames_valid
        )


def simulate(
    spec_or_model: Any,
    gaits: Sequence[Gait],
    kp: np.ndarray,
    kv: np.ndarray,
    config: SimConfig | None = None,
    *,
    record_qpos: bool = False,
    record_trajectory: bool = False,
) -> BatchResult:
    """One-off convenience: build a simulator, run one batch, release its threads."""
    with BatchSimulator(spec_or_model, config) as sim:
        return sim.run(gaits, kp, kv, record_qpos=record_qpos, record_trajectory=record_trajectory)
