"""Walk measurements that say whether a walk is physically credible, vectorised over a batch.

Every figure is computed from the simulation's own sensors (see physics/model.py), on each
candidate's measurement window [start, end) of samples, and names what it physically means:

- Planted: a hoof is *planted* at a sample when it is loaded (ground normal force above
  `contact_fraction_bw` of body weight, debounced as for the duty factor) and its contact point is
  still: the sole's material point under the force-weighted contact centroid moves horizontally at
  less than `planted_speed_mps` (0.1 m/s). That speed is v_hoof + omega_hoof x (p_contact - x_hoof),
  the velocity of the hoof's own material at the contact point, so a hoof rolling over its toe
  (pivoting about the contact) is still planted, and a hoof sliding on its toe is not.
  `planted_duty_factors` is the fraction of the window each hoof is planted. A contact-only duty
  factor counts a sliding hoof as stance; this one does not.
- `slip_per_stance_m`: per hoof, the median over the window's complete stances (touchdown and
  lift-off both inside the window) of the horizontal distance the sole's contact point slid over
  the ground during the stance (integral of that contact-point speed while loaded). NaN when no
  stance is complete.
- `touchdowns_per_cycle`: loaded-after-unloaded transitions (debounced) per hoof per gait cycle;
  a clean walk has exactly 1.
- `peak_hoof_load_n_per_kg` (fore, hind): the ground normal force smoothed over 20 ms (single solver
  steps spike), its peak in each measured cycle, averaged over the cycles and the two hooves of the
  pair, divided by body mass. Walking horses: fore 7.1 +- 0.3, hind 4.7 +- 0.3 N/kg (Bobbert et al.
  2007, 1.6 m/s; equine-data.md).
- `lateral_drift_m`: sideways (world y, the horse's left positive) displacement of the trunk over
  the window, scaled to 10 cycles. `heading_change_deg`: trunk yaw at the window's end minus at its
  start. `crab_angle_deg`: trunk heading minus direction of travel, per cycle (travel = the trunk's
  displacement over that cycle, heading = the circular mean of its yaw), averaged over the cycles.
- Energy, counted joint by joint so one joint's negative work cannot cancel another's positive work:
  `cost_of_transport` = integral of sum_j |tau_j qdot_j| dt / (m g d); `positive_work_cot` = integral
  of sum_j max(tau_j qdot_j, 0) dt / (m g d); `mechanical_power_w_per_kg` = integral of
  sum_j |tau_j qdot_j| dt / (duration m). Real horses: about 2 W/kg of total mechanical power at the
  walk (Heglund et al. 1982).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d

PLANTED_SPEED_MPS = 0.1  # walking-notes.md: "contact point still (horizontal speed < 0.1 m/s)"
LOAD_SMOOTHING_S = 0.02  # walking-notes.md: "smooth the normal force over ~20 ms"


@dataclass(frozen=True)
class WalkMeasures:
    planted_duty_factors: np.ndarray  # (B, 4)
    slip_per_stance_m: np.ndarray  # (B, 4)
    touchdowns_per_cycle: np.ndarray  # (B, 4)
    peak_hoof_load_n_per_kg: np.ndarray  # (B, 2) fore, hind
    lateral_drift_m: np.ndarray  # (B,)
    heading_change_deg: np.ndarray  # (B,)
    crab_angle_deg: np.ndarray  # (B,)
    cost_of_transport: np.ndarray  # (B,)
    positive_work_cot: np.ndarray  # (B,)
    mechanical_power_w_per_kg: np.ndarray  # (B,)
    energy_j: np.ndarray  # (B,)


def window_sum(
    x: np.ndarray, start: np.ndarray, end: np.ndarray, weight: np.ndarray | None = None
) -> np.ndarray:
    """sum over t in [start_b, end_b) of x[b, t, ...] (times weight[b, t]) per candidate, (B, ...).

    Each row sums exactly its own window's samples, so its figure is the same bits in any batch:
    a masked einsum over the batch's whole time axis sums in an order set by the operands' shapes
    (a walk alone and in a batch differed in the last bit of its energy; tests/physics/
    test_windows.py). Real-valued sums only: sums of 0/1 flags are exact in any order."""
    out = np.empty((x.shape[0], *x.shape[2:]))
    for b in range(x.shape[0]):  # B slices; the time axis stays in numpy
        s, e = int(start[b]), int(end[b])
        xb = x[b, s:e]
        if weight is not None:
            wb = weight[b, s:e]
            xb = xb * (wb[:, None] if xb.ndim == 2 else wb)
        out[b] = xb.sum(axis=0)
    return out


def contact_point_speed(
    hoof_pos: np.ndarray, hoof_linvel: np.ndarray, hoof_angvel: np.ndarray, contact_pos: np.ndarray
) -> np.ndarray:
    """Horizontal speed of the hoof's material point at the contact centroid, (..., 4) from (..., 4, 3)."""
    # only the horizontal components of omega x r are needed: written out, not np.cross (which
    # computes all three through a generic, several-times slower path on these (B, T, 4) arrays)
    r = contact_pos - hoof_pos
    w = hoof_angvel
    vx = hoof_linvel[..., 0] + (w[..., 1] * r[..., 2] - w[..., 2] * r[..., 1])
    vy = hoof_linvel[..., 1] + (w[..., 2] * r[..., 0] - w[..., 0] * r[..., 2])
    return np.hypot(vx, vy)


def trunk_yaw(quat: np.ndarray) -> np.ndarray:
    """Heading (rotation about world z) of the trunk from (w, x, y, z), radians."""
    w, x, y, z = (quat[..., i] for i in range(4))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _cycle_bounds(start: np.ndarray, period_samples: np.ndarray, n_cycles: int) -> np.ndarray:
    """(B, n_cycles + 1) sample index of each measured cycle's start (and the last one's end)."""
    c = np.arange(n_cycles + 1)[None, :]
    return start[:, None] + np.rint(c * period_samples[:, None]).astype(np.int64)


def _stance_slip(slid: np.ndarray, contact: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Median slid distance over complete stances inside [start, end), (B, 4); NaN where none."""
    nb, _, nh = contact.shape
    out = np.full((nb, nh), np.nan)
    c8 = contact.astype(np.int8)
    edges = np.diff(c8, axis=1)  # +1 at index t: touchdown at t+1; -1: lift-off at t+1
    cum = np.concatenate([np.zeros((nb, 1, nh)), np.cumsum(slid, axis=1)], axis=1)  # cum[t] = sum < t
    for b in range(nb):  # B x 4 small index lookups; the time axis stays in numpy
        s, e = int(start[b]), int(end[b])
        for h in range(nh):
            on = np.flatnonzero(edges[b, s : e - 1, h] == 1) + s + 1
            off = np.flatnonzero(edges[b, s : e - 1, h] == -1) + s + 1
            if on.size == 0:
                continue
            # each touchdown's next lift-off, both inside the window
            j = np.searchsorted(off, on)
            ok = j < off.size
            if not ok.any():
                continue
            td, lo = on[ok], off[j[ok]]
            out[b, h] = float(np.median(cum[b, lo, h] - cum[b, td, h]))
    return out


def walk_measures(
    *,
    contact: np.ndarray,  # (B, T, 4) bool, debounced loaded
    normal_force: np.ndarray,  # (B, T, 4) N
    slip_speed: np.ndarray,  # (B, T, 4) m/s
    trunk_xy: np.ndarray,  # (B, T, 2)
    trunk_quat: np.ndarray,  # (B, T, 4)
    joint_power: np.ndarray,  # (B, T, nj) tau_j qdot_j, W
    mask: np.ndarray,  # (B, T) float, 1 inside the window
    start: np.ndarray,
    end: np.ndarray,
    period_s: np.ndarray,
    distance_m: np.ndarray,
    dt: float,
    mass_kg: float,
    measured_cycles: int,
    gravity: float,
) -> WalkMeasures:
    nb, nt, _ = contact.shape
    rows = np.arange(nb)
    count = (end - start).astype(np.float64)
    duration = count * dt
    cycles_in_window = duration / period_s

    still = slip_speed < PLANTED_SPEED_MPS
    planted = np.einsum("bt,bth->bh", mask, (contact & still).astype(np.float64)) / count[:, None]

    slid = np.where(contact, slip_speed, 0.0) * dt
    slip = _stance_slip(slid, contact, start, end)

    td = np.zeros_like(contact)
    td[:, 1:] = contact[:, 1:] & ~contact[:, :-1]
    td_count = np.einsum("bt,bth->bh", mask, td.astype(np.float64))
    touchdowns = td_count / cycles_in_window[:, None]

    # per-cycle peaks of the 20 ms smoothed normal force
    n_cycles = max(1, int(measured_cycles))
    bounds = _cycle_bounds(start, period_s / dt, n_cycles)
    width = max(1, int(round(LOAD_SMOOTHING_S / dt)))
    smooth = uniform_filter1d(normal_force, width, axis=1, mode="nearest")
    peaks = np.empty((nb, n_cycles, 4))
    heading_c = np.empty((nb, n_cycles))
    travel_c = np.empty((nb, n_cycles))
    yaw = trunk_yaw(trunk_quat)
    sin_yaw, cos_yaw = np.sin(yaw), np.cos(yaw)
    for c in range(n_cycles):  # a handful of measured cycles
        lo = np.minimum(bounds[:, c], end - 1)
        hi = np.clip(bounds[:, c + 1], lo + 1, end)
        # each row's own slice: a masked max over the whole batch array costs B x T x 4 per cycle
        for b in range(nb):
            peaks[b, c] = smooth[b, lo[b] : hi[b]].max(axis=0)
        n_in = hi - lo  # the samples of each row's cycle
        heading_c[:, c] = np.arctan2(window_sum(sin_yaw, lo, hi) / n_in, window_sum(cos_yaw, lo, hi) / n_in)
        dxy = trunk_xy[rows, hi] - trunk_xy[rows, lo]
        travel_c[:, c] = np.arctan2(dxy[:, 1], dxy[:, 0])
    fore = peaks[:, :, 0:2].mean(axis=(1, 2)) / mass_kg
    hind = peaks[:, :, 2:4].mean(axis=(1, 2)) / mass_kg
    crab = np.rad2deg(np.angle(np.exp(1j * (heading_c - travel_c)))).mean(axis=1)

    drift = (trunk_xy[rows, end, 1] - trunk_xy[rows, start, 1]) * (10.0 / cycles_in_window)
    yaw_unwrapped = np.unwrap(yaw, axis=1)
    heading_change = np.rad2deg(yaw_unwrapped[rows, end] - yaw_unwrapped[rows, start])

    abs_power = np.abs(joint_power).sum(axis=2)
    pos_power = np.maximum(joint_power, 0.0).sum(axis=2)
    energy = window_sum(abs_power, start, end) * dt
    positive = window_sum(pos_power, start, end) * dt
    weight_n = mass_kg * gravity
    with np.errstate(divide="ignore", invalid="ignore"):
        cot = np.where(distance_m > 0, energy / (weight_n * distance_m), np.inf)
        pcot = np.where(distance_m > 0, positive / (weight_n * distance_m), np.inf)
    return WalkMeasures(
        planted_duty_factors=planted,
        slip_per_stance_m=slip,
        touchdowns_per_cycle=touchdowns,
        peak_hoof_load_n_per_kg=np.stack([fore, hind], axis=1),
        lateral_drift_m=drift,
        heading_change_deg=heading_change,
        crab_angle_deg=crab,
        cost_of_transport=cot,
        positive_work_cot=pcot,
        mechanical_power_w_per_kg=energy / (duration * mass_kg),
        energy_j=energy,
    )
