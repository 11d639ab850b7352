"""A recorded gait cycle, ready to export: one looping cycle of joint positions at a fixed rate.

`motion_from_qpos` turns a steady-state stretch of a simulation into such a cycle:

1. take one period of the recording (by default the last one: the most settled);
2. resample it at a whole number of frames per cycle (`fps` is adjusted so frame N lands exactly on
   the period; a quaternion-aware interpolation handles free and ball joints);
3. remove the forward drift: the root's x advances by v*T over the cycle, v = (x(T) - x(0)) / T is
   the root speed, and the in-place clip subtracts v*t; the clip is then centred horizontally on
   the origin so horses placed side by side stay where they are put;
4. close the loop: whatever still differs between frame N and frame 0 (lateral drift, turning,
   the cycle-to-cycle variation of a real simulation) is reported as `loop_closure_error` and spread
   linearly over the cycle, and frame N is set to frame 0 exactly.

The root-motion variant (`root_motion_qpos`) adds v*t back to the root's x.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from equigait.errors import InputError
from equigait.export import quat


@dataclass(frozen=True)
class Motion:
    fps: float  # frames per second; (frames - 1) / fps == period_s
    qpos: np.ndarray  # (frames, nq) one in-place cycle; qpos[-1] == qpos[0]
    root_speed_mps: float  # mean forward (+x) speed of the root over the cycle
    period_s: float
    metadata: Mapping[str, Any] = field(default_factory=dict)  # JSON-ready: horse_id, age_days, ...

    def __post_init__(self) -> None:
        if self.qpos.ndim != 2 or self.qpos.shape[0] < 2:
            raise ValueError(f"Motion.qpos must be (frames >= 2, nq), got shape {self.qpos.shape}")
        if not (self.fps > 0 and self.period_s > 0):
            raise ValueError(f"Motion needs fps > 0 and period_s > 0, got {self.fps}, {self.period_s}")
        span = (self.qpos.shape[0] - 1) / self.fps
        if abs(span - self.period_s) > 1e-6 * self.period_s:
            raise ValueError(f"Motion frames span {span} s but period_s is {self.period_s} s")

    @property
    def n_frames(self) -> int:
        return int(self.qpos.shape[0])

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_frames) / self.fps

    @property
    def horse_id(self) -> str:
        return str(self.metadata.get("horse_id", "horse"))


def free_joint_qposadr(model: mujoco.MjModel) -> int | None:
    """qpos address of the root's free joint (the first free joint), or None for a fixed base."""
    free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    return int(model.jnt_qposadr[free[0]]) if free.size else None


def _quat_starts(model: mujoco.MjModel) -> np.ndarray:
    """qpos addresses where a quaternion (free or ball joint) starts."""
    starts = []
    for j in range(model.njnt):
        adr = int(model.jnt_qposadr[j])
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            starts.append(adr + 3)
        elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            starts.append(adr)
    return np.array(starts, dtype=int)


def _quat_cols(starts: np.ndarray) -> np.ndarray:
    return (starts[:, None] + np.arange(4)).astype(int)


def resample_qpos(
    model: mujoco.MjModel, times: np.ndarray, qpos: np.ndarray, new_times: np.ndarray
) -> np.ndarray:
    """Interpolate qpos rows at new_times: linear for scalars, nlerp for quaternions."""
    times = np.asarray(times, dtype=np.float64)
    new_times = np.asarray(new_times, dtype=np.float64)
    hi = np.clip(np.searchsorted(times, new_times, side="right"), 1, len(times) - 1)
    lo = hi - 1
    w = np.clip((new_times - times[lo]) / (times[hi] - times[lo]), 0.0, 1.0)
    out = qpos[lo] + (qpos[hi] - qpos[lo]) * w[:, None]
    cols = _quat_cols(_quat_starts(model))
    if cols.size:
        out[:, cols] = quat.nlerp(qpos[lo][:, cols], qpos[hi][:, cols], w[:, None])
    return out


def closure_error(model: mujoco.MjModel, first: np.ndarray, last: np.ndarray) -> tuple[float, float]:
    """(position error in m of the root, largest angle error in rad of any joint) between two rows."""
    free = free_joint_qposadr(model)
    qcols = _quat_cols(_quat_starts(model))
    angle = 0.0
    if qcols.size:
        angle = float(np.max(quat.angle_between(quat.normalize(first[qcols]), quat.normalize(last[qcols]))))
    scalar = np.ones(model.nq, dtype=bool)
    scalar[qcols.ravel()] = False
    pos = 0.0
    if free is not None:
        scalar[free : free + 3] = False
        pos = float(np.linalg.norm(last[free : free + 3] - first[free : free + 3]))
    if scalar.any():
        # Hinges are radians; slide joints (metres) would mix in, but a horse has none.
        angle = max(angle, float(np.max(np.abs(last[scalar] - first[scalar]))))
    return pos, angle


def _close_loop(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """Spread the frame-N minus frame-0 difference linearly over the cycle; frame N := frame 0."""
    w = np.linspace(0.0, 1.0, qpos.shape[0])
    out = qpos - w[:, None] * (qpos[-1] - qpos[0])
    cols = _quat_cols(_quat_starts(model))
    if cols.size:
        q = quat.make_continuous(quat.normalize(qpos[:, cols]), axis=0)
        # Right-multiplying by exp(w * log(q_N^-1 q_0)) turns q_N into q_0 and leaves q_0 alone.
        err = quat.log(quat.mul(quat.conj(q[-1]), q[0]))
        out[:, cols] = quat.normalize(quat.mul(q, quat.exp(w[:, None, None] * err)))
    out[-1] = out[0]
    return out


def motion_from_qpos(
    model: mujoco.MjModel,
    times: np.ndarray,
    qpos: np.ndarray,
    period_s: float,
    fps: float = 30.0,
    *,
    start_s: float | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> Motion:
    """One looping in-place cycle from a recording (times (T,), qpos (T, nq)) of period period_s.

    start_s picks where the cycle starts; by default the last whole period of the recording.
    metadata (JSON-ready) is copied into the Motion, with `loop_closure_error` and its parts added.
    """
    times = np.asarray(times, dtype=np.float64)
    qpos = np.asarray(qpos, dtype=np.float64)
    if qpos.ndim != 2 or qpos.shape[1] != model.nq or times.shape != (qpos.shape[0],):
        raise InputError(
            f"recorded motion: expected times (T,) and qpos (T, nq={model.nq}), "
            f"got {times.shape} and {qpos.shape}"
        )
    if not (period_s > 0 and fps > 0):
        raise InputError(f"recorded motion: period_s and fps must be > 0, got {period_s} and {fps}")
    if np.any(np.diff(times) <= 0):
        raise InputError("recorded motion: times must be strictly increasing")
    t0 = times[-1] - period_s if start_s is None else float(start_s)
    eps = 1e-9 * max(1.0, abs(times[-1]))
    if t0 < times[0] - eps or t0 + period_s > times[-1] + eps:
        raise InputError(
            f"recorded motion: a cycle of {period_s} s from t={t0} s does not fit in the recording "
            f"[{times[0]}, {times[-1]}] s"
        )
    n = max(1, round(period_s * fps))
    cycle = resample_qpos(model, times, qpos, t0 + np.linspace(0.0, period_s, n + 1))
    t = np.linspace(0.0, period_s, n + 1)

    free = free_joint_qposadr(model)
    speed = 0.0
    if free is not None:
        speed = float((cycle[-1, free] - cycle[0, free]) / period_s)
        cycle[:, free] -= speed * t
        cycle[:, free : free + 2] -= cycle[:, free : free + 2].mean(axis=0)
    pos_err, ang_err = closure_error(model, cycle[0], cycle[-1])
    cycle = _close_loop(model, cycle)

    meta = dict(metadata or {})
    meta.update(
        loop_closure_error=max(pos_err, ang_err),
        loop_closure_error_position_m=pos_err,
        loop_closure_error_angle_rad=ang_err,
        cycle_start_s=float(t0),
    )
    return Motion(fps=n / period_s, qpos=cycle, root_speed_mps=speed, period_s=float(period_s), metadata=meta)


def root_motion_qpos(model: mujoco.MjModel, motion: Motion) -> np.ndarray:
    """The cycle with the root advancing at root speed: x(t) = x_in_place(t) + v t."""
    out = motion.qpos.copy()
    free = free_joint_qposadr(model)
    if free is not None:
        out[:, free] += motion.root_speed_mps * motion.times
    return out


def qpos_at(model: mujoco.MjModel, motion: Motion, t: np.ndarray, *, root_motion: bool = True) -> np.ndarray:
    """qpos at any times t (s), looping the cycle; with root_motion the root keeps walking forward."""
    t = np.asarray(t, dtype=np.float64)
    phase_t = np.mod(t, motion.period_s)
    out = resample_qpos(model, motion.times, motion.qpos, phase_t)
    free = free_joint_qposadr(model)
    if root_motion and free is not None:
        out[:, free] += motion.root_speed_mps * t
    return out
