"""The per-candidate outcome of a batch of simulations: a struct of arrays, batch dimension first.

Fitness functions, the CLI and exports read these fields by name; the JSON keys of
`equigait simulate --json` are the field names.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from equigait.anatomy.names import HOOVES

PER_HOOF = (
    "duty_factors",
    "footfall_phases",
    "planted_duty_factors",
    "slip_per_stance_m",
    "touchdowns_per_cycle",
)


@dataclass(frozen=True)
class Metrics:
    distance_m: np.ndarray  # (B,) forward (+x) displacement of the trunk over the measured window
    # (fallen: up to its first fall, 0 if before the window; a fallen or diverged candidate's other
    # window measures are placeholders: its run ends at its fall, see metrics.compute_metrics)
    speed_mps: np.ndarray  # (B,) distance_m / measured duration
    energy_j: np.ndarray  # (B,) integral of sum_j |tau_j qdot_j| dt over the window (joint by joint)
    cost_of_transport: np.ndarray  # (B,) energy_j / (m g distance); inf where distance <= 0
    positive_work_cot: np.ndarray  # (B,) integral of sum_j max(tau_j qdot_j, 0) dt / (m g distance)
    mechanical_power_w_per_kg: np.ndarray  # (B,) energy_j / (duration m)
    stride_length_m: np.ndarray  # (B,) speed * gait period
    relative_stride_length: np.ndarray  # (B,) stride_length_m / hip height
    duty_factor: np.ndarray  # (B,) mean of duty_factors
    duty_factors: (
        np.ndarray
    )  # (B, 4) fraction of the cycle each hoof is loaded, order HOOVES (LF, RF, LH, RH)
    footfall_phases: np.ndarray  # (B, 4) touchdown phase of each hoof relative to LH, in [0, 1), order HOOVES
    footfall_order: tuple[str, ...]  # (B,) e.g. "LH,LF,RH,RF": hooves in order of touchdown phase from LH
    support_fraction: np.ndarray  # (B,) fraction of time with at least 2 hooves loaded
    # credible-walk measures (definitions: physics/walk_metrics.py)
    planted_duty_factors: np.ndarray  # (B, 4) fraction of the cycle loaded AND contact point still
    slip_per_stance_m: np.ndarray  # (B, 4) median distance the contact point slides per stance
    touchdowns_per_cycle: np.ndarray  # (B, 4)
    peak_hoof_load_n_per_kg: np.ndarray  # (B, 2) fore, hind: mean per-cycle peak of 20 ms smoothed load
    lateral_drift_m: np.ndarray  # (B,) sideways trunk displacement per 10 cycles (+ = left)
    heading_change_deg: np.ndarray  # (B,) trunk yaw change over the window
    crab_angle_deg: np.ndarray  # (B,) trunk heading minus direction of travel, mean over cycles
    tracking_rms_deg: np.ndarray  # (B,) RMS of q - q_target over all driven joints
    tracking_rms_per_joint_deg: np.ndarray  # (B, n_joints), joints in anatomy.names.joint_names() order
    fallen: np.ndarray  # (B,) bool: trunk too low or tipped at any time
    upright_fraction: (
        np.ndarray
    )  # (B,) share of the run (up to the window's end) before the first fall; 1 if none
    diverged: np.ndarray  # (B,) bool: NaN, MuJoCo warning, or exploding velocities (before any fall)
    period_s: np.ndarray  # (B,) gait period used
    hip_height_m: float
    mass_kg: float

    @property
    def batch_size(self) -> int:
        return int(self.distance_m.shape[0])

    def candidate(self, i: int) -> dict[str, Any]:
        """JSON-ready dict of candidate i (the `equigait simulate --json` payload)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in PER_HOOF:
                out[f.name] = {h: float(v) for h, v in zip(HOOVES, value[i], strict=True)}
            elif f.name == "peak_hoof_load_n_per_kg":
                out[f.name] = {"fore": float(value[i][0]), "hind": float(value[i][1])}
            elif f.name == "tracking_rms_per_joint_deg":
                from equigait.anatomy.names import joint_names

                out[f.name] = {j: float(v) for j, v in zip(joint_names(), value[i], strict=True)}
            elif f.name == "footfall_order":
                out[f.name] = value[i].split(",") if value[i] else []
            elif isinstance(value, float):
                out[f.name] = value
            elif value.dtype == bool:
                out[f.name] = bool(value[i])
            else:
                out[f.name] = float(value[i])
        return out


def concat_metrics(parts: Sequence[Metrics]) -> Metrics:
    """The metrics of consecutive sub-batches of one horse as one batch."""
    if len(parts) == 1:
        return parts[0]
    out: dict[str, Any] = {}
    for f in fields(Metrics):
        values = [getattr(p, f.name) for p in parts]
        if f.name in ("hip_height_m", "mass_kg"):  # one horse: the same in every part
            out[f.name] = values[0]
        elif isinstance(values[0], tuple):
            out[f.name] = tuple(x for v in values for x in v)
        else:
            out[f.name] = np.concatenate([np.asarray(v) for v in values], axis=0)
    return Metrics(**out)


def slice_metrics(m: Metrics, start: int, stop: int) -> Metrics:
    """Candidates start..stop-1 of a batch as a batch of their own (the inverse of `concat_metrics`)."""
    out: dict[str, Any] = {}
    for f in fields(Metrics):
        value = getattr(m, f.name)
        out[f.name] = value if f.name in ("hip_height_m", "mass_kg") else value[start:stop]
    return Metrics(**out)
