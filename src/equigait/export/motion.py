"""A recorded gait cycle, ready to export: one looping cycle of joint positions at an exact frame rate.

Long (over 400 lines) because the steps below share the cycle's arrays and each one's correctness
depends on the one before (resampling, heading, per-limb closure, ground contact): split across
modules they would pass half-built cycles around.

`motion_from_qpos` turns a steady-state stretch of a simulation into such a cycle:

1. take one period T of the recording (by default the last one: the most settled);
2. resample it at a whole number of frames N = round(T * fps) at exactly `fps` (24, 25, 30, 50 or
   60): the cycle is stretched by at most half a frame, so every key sits on an integer frame of a
   scene at that rate; the clip's period is N / fps and `time_scale` (clip period / simulated
   period) says by how much it was stretched. A quaternion-aware interpolation handles free and
   ball joints;
3. align the heading: the root's horizontal displacement over the cycle is the direction the horse
   walked; the whole cycle is rotated about the vertical so that this direction is +x (exports'
   forward), so the trunk faces the way it walks instead of crabbing sideways along +x;
4. remove the forward drift: x advances by v * N/fps over the cycle, the in-place clip subtracts
   v * t; the clip is then centred horizontally on the origin so horses placed side by side stay
   where they are put;
5. close the loop: whatever still differs between frame N and frame 0 (the cycle-to-cycle change of
   a real simulation: turning, bobbing, joint angles) is reported as `loop_closure_error` and spread
   over the cycle, and frame N is set to frame 0 exactly; a limb's joints are corrected only while
   its hoof is in the air (`swing_schedule`), so the correction does not slide a hoof on the ground;
   the root, neck and head are corrected linearly, the root's turn centred on the cycle (half at
   each end) so the trunk's mean heading stays the simulated one;
6. put the hooves on the ground: at every frame where a hoof touches (its lowest point within
   `CONTACT_HEIGHT_M` of the floor) the root is moved vertically so the lowest hoof sits exactly on
   the plane z = 0 (simulated contacts sink by a few millimetres); frames with no hoof in contact
   take the offset interpolated between their neighbours. Only the vertical moves, so no horizontal
   hoof motion (skate) is added.

The root-motion variant (`root_motion_qpos`) adds v * t back to the root's x. Every step is a rigid
rotation, a pure translation, a re-timing, or the spread of a residual that `loop_closure_error`
reports (over swing for the legs), so the root-motion clip's hooves slide on the ground as much as the
simulated ones and no more, up to the root's residual (turn, vertical drift) spread linearly: on a
quick 4-horse herd (`equigait herd --count 4 --ages 150:3000 --budget 1x6`) the stance slide per
hoof and cycle changed by at most 6 mm where the cycle closes to 0.02 rad, and by 16 mm for a foal
whose cycle closed only to 0.25 rad.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

import mujoco
import numpy as np

from equigait.errors import InputError
from equigait.export import quat

FPS_CHOICES: Final = (24, 25, 30, 50, 60)  # film, PAL, NTSC-integer and their doubles
DEFAULT_FPS: Final = 30
# [ESTIMATE] A hoof whose lowest point is within 1 cm of the floor touches it: MuJoCo contacts sink a
# few millimetres, and a swinging hoof clears the ground by several centimetres at a walk.
CONTACT_HEIGHT_M: Final = 0.01
_MIN_TRAVEL_M = 1e-4  # below this the horse stands still and has no heading to align with
_MEASURED_ON_THE_SIMULATION: Final[tuple[str, ...]] = (
    "loop_closure_error",
    "loop_closure_error_position_m",
    "loop_closure_error_angle_rad",
)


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


def check_fps(fps: float, source: str = "--fps") -> int:
    """The frame rate as an int; InputError unless it is one of FPS_CHOICES."""
    if isinstance(fps, bool) or not isinstance(fps, int | float) or fps not in FPS_CHOICES:
        raise InputError(
            f"frame rate {fps!r} is not supported: expected one of {', '.join(map(str, FPS_CHOICES))}",
            source=source,
        )
    return int(fps)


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


def _close_loop(model: mujoco.MjModel, qpos: np.ndarray, schedule: np.ndarray | None = None) -> np.ndarray:
    """Spread the frame-N minus frame-0 difference over the cycle; frame N := frame 0.

    schedule (F, nq), rising from 0 at frame 0 to 1 at frame N, says how much of each column's
    residual is removed by each frame (default: linearly). Quaternions use their first column's.
    Frame 0 stays the simulation's, except the root's orientation (see below).
    """
    w = np.linspace(0.0, 1.0, qpos.shape[0])
    sched = np.array(np.broadcast_to(w[:, None], qpos.shape) if schedule is None else schedule)
    out = qpos - sched * (qpos[-1] - qpos[0])
    cols = _quat_cols(_quat_starts(model))
    if cols.size:
        q = quat.make_continuous(quat.normalize(qpos[:, cols]), axis=0)
        # Right-multiplying by exp(w log(q_N^-1 q_0)) turns q_N into q_0 and leaves q_0 alone.
        err = quat.log(quat.mul(quat.conj(q[-1]), q[0]))
        wq = sched[:, cols[:, 0]]
        free = free_joint_qposadr(model)
        if free is not None:
            # The root's turn is centred instead (half added at frame 0, half taken off at frame N),
            # so the trunk's mean heading over the cycle stays the simulated one.
            wq[:, np.flatnonzero(cols[:, 0] == free + 3)] -= 0.5
        out[:, cols] = quat.normalize(quat.mul(q, quat.exp(wq[:, :, None] * err)))
    out[-1] = out[0]  # equal up to rounding already; make it exact
    return out


def _limb_columns(model: mujoco.MjModel, hooves: np.ndarray) -> list[np.ndarray]:
    """Per hoof, the qpos addresses of the hinge/slide joints between the root body and that hoof."""
    free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    root = int(model.jnt_bodyid[free[0]]) if free.size else 0
    out = []
    for hoof in hooves:
        chain, b = [], int(hoof)
        while b not in (0, root):
            chain.append(b)
            b = int(model.body_parentid[b])
        cols = [
            int(model.jnt_qposadr[j])
            for j in range(model.njnt)
            if int(model.jnt_bodyid[j]) in chain
            and int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        ]
        out.append(np.array(cols, dtype=int))
    return out


def swing_schedule(model: mujoco.MjModel, cycle: np.ndarray) -> np.ndarray:
    """The closing schedule (F, nq) that adds no foot skate from a limb's own joints.

    A limb's joint residuals are removed only while its hoof is in the air (above its lowest point
    in the cycle by more than CONTACT_HEIGHT_M), in equal steps over its swing frames: a hoof on the
    ground keeps its joint angles' correction constant, so the closure does not slide it. Every
    other column (root, neck, head, a limb that never lifts) is closed linearly.
    """
    f = cycle.shape[0]
    sched = np.tile(np.linspace(0.0, 1.0, f)[:, None], (1, model.nq))
    hooves = hoof_bodies(model)
    if not hooves.size:
        return sched
    heights = hoof_heights(model, cycle)
    swing = heights > heights.min(axis=0) + CONTACT_HEIGHT_M
    for h, cols in enumerate(_limb_columns(model, hooves)):
        steps = swing[1:, h].astype(float)
        if cols.size == 0 or steps.sum() == 0:
            continue
        w = np.concatenate(([0.0], np.cumsum(steps) / steps.sum()))
        sched[:, cols] = w[:, None]
    return sched


def _yaw_quat(angle: float) -> np.ndarray:
    return np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])


def _rotate_about_z(qpos: np.ndarray, free: int, angle: float) -> np.ndarray:
    """The whole cycle turned by `angle` (rad) about the vertical through the world origin."""
    out = qpos.copy()
    c, s = math.cos(angle), math.sin(angle)
    x, y = qpos[:, free], qpos[:, free + 1]
    out[:, free], out[:, free + 1] = c * x - s * y, s * x + c * y
    out[:, free + 3 : free + 7] = quat.normalize(quat.mul(_yaw_quat(angle), qpos[:, free + 3 : free + 7]))
    return out


def trunk_heading_deg(qpos: np.ndarray, free: int) -> float:
    """Mean heading of the root body's forward (+x) axis over the rows, degrees from +x, CCW from above."""
    fwd = quat.rotate(quat.normalize(qpos[:, free + 3 : free + 7]), np.array([1.0, 0.0, 0.0]))
    mean = fwd[:, :2].mean(axis=0)
    return math.degrees(math.atan2(mean[1], mean[0]))


def _wrap_deg(angle: float) -> float:
    return (angle + 180.0) % 360.0 - 180.0


def hoof_bodies(model: mujoco.MjModel) -> np.ndarray:
    """Ids of bodies named `*hoof` that carry geometry: what stands on the ground."""
    ids = []
    for b in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or ""
        if name.endswith("hoof") and model.body_geomnum[b] > 0:
            ids.append(b)
    return np.array(ids, dtype=int)


def hoof_heights(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """(F, H) lowest point (m above z = 0) of each hoof's geometry at each qpos row (`hoof_bodies` order).

    Uses the vertices of each geom's preview mesh: exact for the box soles that touch the ground.
    """
    from equigait.export import mesh

    points = []  # per hoof: [(geom id, (V, 3) vertices in the geom frame)]
    for b in hoof_bodies(model):
        start, count = int(model.body_geomadr[b]), int(model.body_geomnum[b])
        points.append(
            [
                (g, mesh.geom_mesh(int(model.geom_type[g]), model.geom_size[g]).positions)
                for g in range(start, start + count)
                if int(model.geom_type[g]) in mesh.MESHABLE
            ]
        )
    data = mujoco.MjData(model)
    out = np.empty((qpos.shape[0], len(points)))
    for f, row in enumerate(qpos):
        data.qpos[:] = row
        mujoco.mj_kinematics(model, data)
        for h, geoms in enumerate(points):
            out[f, h] = min(
                float((data.geom_xpos[g, 2] + pts @ data.geom_xmat[g].reshape(3, 3)[2]).min())
                for g, pts in geoms
            )
    return out


def ground_offsets(heights: np.ndarray, contact_m: float = CONTACT_HEIGHT_M) -> np.ndarray:
    """(F,) vertical shift per frame putting the lowest touching hoof on z = 0 (see module doc, step 6).

    heights (F, H) of a closed cycle (row F-1 == row 0). Frames with no hoof within contact_m of the
    floor take the offset interpolated (periodically) between their touching neighbours; with no
    touching frame at all the motion is left where it is.
    """
    low = heights.min(axis=1)
    touching = low <= contact_m
    if not touching.any():
        return np.zeros(heights.shape[0])
    f = np.arange(heights.shape[0])
    period = heights.shape[0] - 1
    return np.interp(f, f[touching], -low[touching], period=period) if not touching.all() else -low


def motion_from_qpos(
    model: mujoco.MjModel,
    times: np.ndarray,
    qpos: np.ndarray,
    period_s: float,
    fps: float = DEFAULT_FPS,
    *,
    start_s: float | None = None,
    metadata: Mapping[str, Any] | None = None,
    ground: bool = True,
) -> Motion:
    """One looping in-place cycle from a recording (times (T,), qpos (T, nq)) of period period_s.

    fps is one of FPS_CHOICES. start_s picks where the cycle starts; by default the last whole
    period of the recording. metadata (JSON-ready) is copied into the Motion, with the closure
    error, heading and timing added (see the module doc). ground=False skips step 6.
    """
    fps_i = check_fps(fps, "fps")
    times = np.asarray(times, dtype=np.float64)
    qpos = np.asarray(qpos, dtype=np.float64)
    if qpos.ndim != 2 or qpos.shape[1] != model.nq or times.shape != (qpos.shape[0],):
        raise InputError(
            f"recorded motion: expected times (T,) and qpos (T, nq={model.nq}), "
            f"got {times.shape} and {qpos.shape}"
        )
    if not period_s > 0:
        raise InputError(f"recorded motion: period_s must be > 0, got {period_s}")
    if np.any(np.diff(times) <= 0):
        raise InputError("recorded motion: times must be strictly increasing")
    t0 = times[-1] - period_s if start_s is None else float(start_s)
    eps = 1e-9 * max(1.0, abs(times[-1]))
    if t0 < times[0] - eps or t0 + period_s > times[-1] + eps:
        raise InputError(
            f"recorded motion: a cycle of {period_s} s from t={t0} s does not fit in the recording "
            f"[{times[0]}, {times[-1]}] s"
        )
    n = max(2, round(period_s * fps_i))
    cycle = resample_qpos(model, times, qpos, t0 + np.linspace(0.0, period_s, n + 1))
    return _finish(
        model, cycle, fps_i, float(period_s), dict(metadata or {}), {"cycle_start_s": float(t0)}, ground
    )


def _finish(
    model: mujoco.MjModel,
    cycle: np.ndarray,
    fps: int,
    simulated_period_s: float,
    meta: dict[str, Any],
    extra: dict[str, Any],
    ground: bool,
) -> Motion:
    n = cycle.shape[0] - 1
    clip_period = n / fps
    t = np.arange(n + 1) / fps
    free = free_joint_qposadr(model)
    speed, heading = 0.0, 0.0
    if free is not None:
        travel = cycle[-1, free : free + 2] - cycle[0, free : free + 2]
        if np.linalg.norm(travel) > _MIN_TRAVEL_M:
            heading = math.atan2(travel[1], travel[0])
            facing = math.radians(trunk_heading_deg(cycle, free))
            if math.cos(heading - facing) < 0.0:
                # Sliding backwards (a horse that has not learnt to walk): keep it facing +x, speed < 0.
                heading += math.pi
            cycle = _rotate_about_z(cycle, free, -heading)
        speed = float((cycle[-1, free] - cycle[0, free]) / clip_period)
        cycle[:, free] -= speed * t
        cycle[:, free : free + 2] -= cycle[:, free : free + 2].mean(axis=0)
    pos_err, ang_err = closure_error(model, cycle[0], cycle[-1])
    cycle = _close_loop(model, cycle, swing_schedule(model, cycle))
    offset = np.zeros(n + 1)
    if ground and free is not None and hoof_bodies(model).size:
        offset = ground_offsets(hoof_heights(model, cycle))
        offset[-1] = offset[0]
        cycle[:, free + 2] += offset

    meta.update(extra)
    meta.update(
        loop_closure_error=max(pos_err, ang_err),
        loop_closure_error_position_m=pos_err,
        loop_closure_error_angle_rad=ang_err,
        travel_heading_deg=_wrap_deg(math.degrees(heading)),
        trunk_heading_error_deg=_wrap_deg(trunk_heading_deg(cycle, free)) if free is not None else 0.0,
        ground_offset_m=float(offset.mean()),
        simulated_period_s=simulated_period_s,
        time_scale=clip_period / simulated_period_s,
        fps=fps,
    )
    return Motion(fps=float(fps), qpos=cycle, root_speed_mps=speed, period_s=clip_period, metadata=meta)


def retime(model: mujoco.MjModel, motion: Motion, fps: float) -> Motion:
    """The same cycle at another frame rate (one of FPS_CHOICES), keys on its integer frames.

    A stored cycle is already in place and closed: it is resampled (periodically) at
    round(period * fps) frames, then aligned, closed and grounded again, which leaves an already
    exported cycle as it was.
    """
    fps_i = check_fps(fps)
    if motion.fps == fps_i:
        return motion
    n = max(2, round(motion.period_s * fps_i))
    # Resample the root-motion cycle so the travel is kept, then process it as a recording.
    rm = root_motion_qpos(model, motion)
    cycle = resample_qpos(model, motion.times, rm, np.linspace(0.0, motion.period_s, n + 1))
    sim_period = float(motion.metadata.get("simulated_period_s", motion.period_s))
    meta = dict(motion.metadata)
    out = _finish(model, cycle, fps_i, sim_period, dict(meta), {}, True)
    # The closure error, heading and ground offset were measured on the simulation when the cycle
    # was first made (the stored cycle closes already): keep reporting those, adding what re-timing
    # changed.
    kept: dict[str, Any] = {k: meta[k] for k in _MEASURED_ON_THE_SIMULATION if k in meta}
    kept["travel_heading_deg"] = _wrap_deg(
        float(meta.get("travel_heading_deg", 0.0)) + out.metadata["travel_heading_deg"]
    )
    kept["ground_offset_m"] = float(meta.get("ground_offset_m", 0.0)) + out.metadata["ground_offset_m"]
    return Motion(
        fps=out.fps,
        qpos=out.qpos,
        root_speed_mps=out.root_speed_mps,
        period_s=out.period_s,
        metadata={**out.metadata, **kept},
    )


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
