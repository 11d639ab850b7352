"""Gait metrics of a whole batch from its recorded sensors, vectorised over (B, T, ...) arrays.

Sample t of a rollout's sensordata is the state at time t*dt (sensors are computed before the
step integrates), driven by control t; state row t is the state after that step, at (t+1)*dt.
Each candidate is measured over its own window of samples [start_b, end_b) (see SimConfig).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d

from equigait.anatomy import names
from equigait.physics.metrics_types import Metrics
from equigait.physics.sim_config import SimConfig
from equigait.physics.walk_metrics import contact_point_speed, walk_measures, window_sum

GRAVITY = 9.81
# Finite placeholder for the tracking error of a candidate whose simulation blew up.
DIVERGED_TRACKING_DEG = 180.0


def _columns(model: mujoco.MjModel, sensor_names: list[str]) -> slice | np.ndarray:
    """Sensordata columns of the named sensors: a slice where they are contiguous (no copy on read)."""
    cols = np.concatenate(
        [
            np.arange(model.sensor(n).adr[0], model.sensor(n).adr[0] + model.sensor(n).dim[0])
            for n in sensor_names
        ]
    )
    if np.array_equal(cols, np.arange(cols[0], cols[0] + cols.size)):
        return slice(int(cols[0]), int(cols[0]) + int(cols.size))
    return cols


@dataclass(frozen=True)
class SensorLayout:
    """Where each quantity sits in a model's sensordata and full-physics state rows."""

    pos: slice | np.ndarray  # joint angles, joint_names() order
    vel: slice | np.ndarray
    force: slice | np.ndarray
    touch: slice | np.ndarray  # HOOVES order
    trunk_pos: slice | np.ndarray
    trunk_quat: slice | np.ndarray
    hoof_contact: slice | np.ndarray  # per hoof (HOOVES order): world force (3), contact point (3)
    hoof_kinematics: slice | np.ndarray  # per hoof: body position (3), linear (3), angular velocity (3)
    qvel: slice  # columns of qvel in a mjSTATE_FULLPHYSICS row

    @staticmethod
    def of(model: mujoco.MjModel) -> SensorLayout:
        joints = names.joint_names()
        return SensorLayout(
            pos=_columns(model, [names.pos_sensor(j) for j in joints]),
            vel=_columns(model, [names.vel_sensor(j) for j in joints]),
            force=_columns(model, [names.force_sensor(j) for j in joints]),
            touch=_columns(model, [names.touch_sensor(h) for h in names.HOOVES]),
            trunk_pos=_columns(model, [names.TRUNK_POS_SENSOR]),
            trunk_quat=_columns(model, [names.TRUNK_QUAT_SENSOR]),
            hoof_contact=_columns(model, [names.hoof_contact_sensor(h) for h in names.HOOVES]),
            hoof_kinematics=_columns(
                model,
                [
                    s(h)
                    for h in names.HOOVES
                    for s in (names.hoof_pos_sensor, names.hoof_linvel_sensor, names.hoof_angvel_sensor)
                ],
            ),
            qvel=slice(1 + model.nq, 1 + model.nq + model.nv),  # time, qpos, qvel, ...
        )


@dataclass(frozen=True)
class Windows:
    """Per-candidate sample indices: measurement window [start, end), and the whole run [0, end]."""

    start: np.ndarray  # (B,) int
    end: np.ndarray  # (B,) int
    period_s: np.ndarray  # (B,)

    def take(self, rows: slice) -> Windows:
        """The windows of candidates `rows`, as a batch of their own."""
        return Windows(self.start[rows], self.end[rows], self.period_s[rows])


def _masked_mean(x: np.ndarray, mask: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Mean over the time axis (1) of x where mask, for x of shape (B, T) or (B, T, k): for 0/1
    flags only, whose sums are exact in any order (real values: walk_metrics.window_sum)."""
    if x.ndim == 3:
        return np.einsum("bt,btk->bk", mask, x) / count[:, None]
    return np.einsum("bt,bt->b", mask, x) / count


def _debounce(contact: np.ndarray, n: int) -> np.ndarray:
    """Remove gaps, then blips, shorter than n samples along axis 1 (binary closing, then opening)."""
    if n <= 1:
        return contact
    c = contact.view(np.uint8)
    c = minimum_filter1d(maximum_filter1d(c, n, axis=1, mode="nearest"), n, axis=1, mode="nearest")
    c = maximum_filter1d(minimum_filter1d(c, n, axis=1, mode="nearest"), n, axis=1, mode="nearest")
    return c.astype(bool)


def debounce_width(config: SimConfig, dt: float) -> int:
    """Samples in the debounce's window: an odd count covering `config.debounce_s`."""
    return 2 * int(np.ceil(round(config.debounce_s / dt) / 2)) + 1


def stance_contact(touch_n: np.ndarray, config: SimConfig, dt: float, mass_kg: float) -> np.ndarray:
    """(B, T, 4) bool: a hoof is on the ground, the duty factor's rule (touch force above
    `contact_fraction_bw` of body weight, gaps then blips shorter than the debounce removed)."""
    loaded = touch_n > config.contact_fraction_bw * (mass_kg * GRAVITY)
    return _debounce(loaded, debounce_width(config, dt))


def margin_samples(config: SimConfig, dt: float) -> int:
    """Samples simulated past every window's end so that each candidate's metrics depend on its own
    run only: the debounce (closing then opening, each 2 x half a window wide) and the 20 ms load
    smoothing look ahead of the window's end; with fewer samples after it than they reach, the
    array's edge (which sits wherever the batch's longest candidate ends) would change the result."""
    return 2 * (debounce_width(config, dt) - 1) + int(round(0.02 / dt)) + 2


def divergence_step(
    state: np.ndarray,
    layout: SensorLayout,
    dt: float,
    t0: float,
    max_qvel: float,
    *,
    first_row: int = 0,
) -> np.ndarray:
    """(B,) first sample index whose step went bad, or first_row + T where none did.

    MuJoCo flags an unstable step, resets the data and the rollout then repeats that state, so the
    time column stops advancing; NaN or runaway joint speeds catch the rest. `state` holds rows
    first_row .. first_row + T - 1 of the run.
    """
    nb, nt = state.shape[:2]
    rows = first_row + np.arange(nt)
    expected = t0 + dt * (rows + 1)
    speed = np.abs(state[:, :, layout.qvel]).max(axis=2)
    bad = (np.abs(state[:, :, 0] - expected) > 0.5 * dt) | ~(speed <= max_qvel)
    return np.where(bad.any(axis=1), first_row + bad.argmax(axis=1), first_row + nt)


def trunk_down(
    sensordata: np.ndarray, layout: SensorLayout, config: SimConfig, standing_height_m: float
) -> np.ndarray:
    """(B, T) bool: the fall rule at each sample, trunk below its height limit or tipped too far."""
    z = sensordata[:, :, layout.trunk_pos][:, :, 2]
    return (z < config.fall_height_fraction * standing_height_m) | _tilted(
        sensordata[:, :, layout.trunk_quat], np.deg2rad(config.fall_tilt_deg)
    )


def _tilted(quat: np.ndarray, limit_rad: float) -> np.ndarray:
    """Roll or pitch (ZYX Euler, so independent of heading) beyond the limit, from (w, x, y, z)."""
    w, x, y, z = (quat[..., i] for i in range(4))
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return (np.abs(roll) > limit_rad) | (np.abs(pitch) > limit_rad)


def _footfalls(touchdown: np.ndarray, dt: float, windows: Windows) -> tuple[np.ndarray, tuple[str, ...]]:
    """Touchdown phase of each hoof relative to LH (circular mean over the window) and the order."""
    nb, nt, _ = touchdown.shape
    angle = (2.0 * np.pi * dt) * np.arange(nt)[None, :] / windows.period_s[:, None]  # (B, T)
    td = touchdown.astype(np.float64)
    zc = window_sum(td, windows.start, windows.end, weight=np.cos(angle))
    zs = window_sum(td, windows.start, windows.end, weight=np.sin(angle))
    has = td.sum(axis=1) > 0  # (B, 4)
    lh = names.HOOVES.index("LH")
    rel = np.mod(
        (np.arctan2(zs, zc) - np.arctan2(zs[:, lh : lh + 1], zc[:, lh : lh + 1])) / (2.0 * np.pi), 1.0
    )
    # rounding can leave LH itself a hair below 1.0
    rel[:, lh] = 0.0
    defined = has & has[:, lh : lh + 1]
    rel = np.where(defined, rel, 0.0)
    orders = []
    for b in range(nb):  # string building only: B items, no time axis
        idx = [h for h in np.argsort(rel[b], kind="stable") if defined[b, h]]
        orders.append(",".join(names.HOOVES[h] for h in idx))
    return rel, tuple(orders)


def compute_metrics(
    sensordata: np.ndarray,
    state: np.ndarray,
    targets: np.ndarray,
    layout: SensorLayout,
    windows: Windows,
    config: SimConfig,
    *,
    dt: float,
    t0: float,
    mass_kg: float,
    hip_height_m: float,
    standing_height_m: float,
) -> Metrics:
    """Metrics of B candidates from sensordata (B, T, nsensor), full-physics states (B, T, nstate)
    and the targets that drove them (B, T, nj); every window must satisfy end < T.

    Failures (see `equigait.fitness.failure`): a candidate's run ends, for its metrics, at its
    first fall or divergence up to its window's end, whichever comes first. A fallen candidate
    keeps `fallen`, `upright_fraction` and `distance_m` measured up to its fall (from the window's
    start, 0 if it fell before it); a blow-up after the fall does not make it diverged. The
    window's measures of every failed candidate are placeholders, so nothing after the end of its
    run is read and a run that stops simulating it there gives the same Metrics bit for bit (the
    rows after it may hold anything: a stall there comes after the fall, which decides)."""
    nb, nt = sensordata.shape[:2]
    start, end = windows.start, windows.end
    tt = np.arange(nt)[None, :]
    mask_b = (tt >= start[:, None]) & (tt < end[:, None])
    mask = mask_b.astype(np.float64)
    count = (end - start).astype(np.float64)
    duration = count * dt

    # falls, over the whole run up to the window's end and before any divergence
    div = divergence_step(state, layout, dt, t0, config.max_qvel)
    down = trunk_down(sensordata, layout, config, standing_height_m)
    fell = down & (tt <= end[:, None]) & (tt < div[:, None])
    fallen = np.asarray(fell.any(axis=1))
    fall = np.where(fallen, fell.argmax(axis=1), end)
    # a fall settles the outcome; what follows it (a blow-up included) belongs to no measure
    diverged = (div <= end) & ~fallen
    failed = fallen | diverged
    # how long it stayed up ranks fallen candidates: a search needs that gradient to climb out of falls
    upright = fall / np.maximum(end, 1)

    # distance, speed, energy
    x = sensordata[:, :, layout.trunk_pos][:, :, 0]
    rows = np.arange(nb)
    distance = x[rows, end] - x[rows, start]
    speed = distance / duration
    stride = speed * windows.period_s

    # contact, duty factors, support, footfalls
    contact = stance_contact(sensordata[:, :, layout.touch], config, dt, mass_kg)
    duty = _masked_mean(contact.astype(np.float64), mask, count)
    support = _masked_mean((contact.sum(axis=2) >= 2).astype(np.float64), mask, count)
    touchdown = np.zeros_like(contact)
    touchdown[:, 1:] = contact[:, 1:] & ~contact[:, :-1]
    touchdown &= mask_b[:, :, None]
    phases, orders = _footfalls(touchdown, dt, windows)

    wrench = sensordata[:, :, layout.hoof_contact].reshape(nb, nt, len(names.HOOVES), 6)
    kin = sensordata[:, :, layout.hoof_kinematics].reshape(nb, nt, len(names.HOOVES), 9)
    walk = walk_measures(
        contact=contact,
        normal_force=wrench[..., 2],
        slip_speed=contact_point_speed(kin[..., 0:3], kin[..., 3:6], kin[..., 6:9], wrench[..., 3:6]),
        trunk_xy=sensordata[:, :, layout.trunk_pos][:, :, 0:2],
        trunk_quat=sensordata[:, :, layout.trunk_quat],
        joint_power=sensordata[:, :, layout.force] * sensordata[:, :, layout.vel],
        mask=mask,
        start=start,
        end=end,
        period_s=windows.period_s,
        distance_m=distance,
        dt=dt,
        mass_kg=mass_kg,
        measured_cycles=int(round(config.cycles - config.warmup_cycles)),
        gravity=GRAVITY,
    )

    # tracking
    err = sensordata[:, :, layout.pos] - targets
    mse = window_sum(err * err, start, end) / count[:, None]
    rms_joint = np.rad2deg(np.sqrt(mse))
    rms = np.rad2deg(np.sqrt(mse.mean(axis=1)))

    # a failed run gets finite placeholders (CoT stays inf, as for any non-positive distance)
    def fix(a: np.ndarray, value: float) -> np.ndarray:
        shape = (nb,) + (1,) * (a.ndim - 1)
        return np.where(failed.reshape(shape), value, a)

    # how far a fallen candidate got before its fall ranks it too (fitness.failure)
    to_fall = x[rows, fall] - x[rows, np.minimum(start, fall)]
    return Metrics(
        distance_m=np.where(diverged, 0.0, np.where(fallen, to_fall, distance)),
        speed_mps=fix(speed, 0.0),
        energy_j=fix(walk.energy_j, 0.0),
        cost_of_transport=fix(walk.cost_of_transport, np.inf),
        positive_work_cot=fix(walk.positive_work_cot, np.inf),
        mechanical_power_w_per_kg=fix(walk.mechanical_power_w_per_kg, 0.0),
        stride_length_m=fix(stride, 0.0),
        relative_stride_length=fix(stride / hip_height_m, 0.0),
        duty_factor=fix(duty.mean(axis=1), 0.0),
        duty_factors=fix(duty, 0.0),
        footfall_phases=fix(phases, 0.0),
        footfall_order=tuple("" if f else o for f, o in zip(failed, orders, strict=True)),
        support_fraction=fix(support, 0.0),
        planted_duty_factors=fix(walk.planted_duty_factors, 0.0),
        slip_per_stance_m=fix(walk.slip_per_stance_m, np.nan),
        touchdowns_per_cycle=fix(walk.touchdowns_per_cycle, 0.0),
        peak_hoof_load_n_per_kg=fix(walk.peak_hoof_load_n_per_kg, 0.0),
        lateral_drift_m=fix(walk.lateral_drift_m, 0.0),
        heading_change_deg=fix(walk.heading_change_deg, 0.0),
        crab_angle_deg=fix(walk.crab_angle_deg, 0.0),
        tracking_rms_deg=fix(rms, DIVERGED_TRACKING_DEG),
        tracking_rms_per_joint_deg=fix(rms_joint, DIVERGED_TRACKING_DEG),
        fallen=fallen,
        upright_fraction=np.where(diverged, 0.0, upright.astype(np.float64)),
        diverged=diverged,
        period_s=windows.period_s.copy(),
        hip_height_m=float(hip_height_m),
        mass_kg=float(mass_kg),
    )
