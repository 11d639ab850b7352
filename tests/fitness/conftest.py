"""Build Metrics by hand: they are plain data, so fitness tests need no simulation."""

from __future__ import annotations

from typing import Any

import numpy as np

from equigait.anatomy.names import joint_names
from equigait.fitness import GaitFitnessConfig, predict
from equigait.physics.metrics_types import Metrics

HIP = 1.30
MASS = 538.0
CYCLES = 10


def ideal_metrics(batch: int = 1, **overrides: Any) -> Metrics:
    """Candidates that walk exactly as the default Froude prediction says (duty factor: the default
    fitness's target), with COT 0.5."""
    pred = predict(HIP)
    duty = GaitFitnessConfig().duty_factor or pred.duty_factor
    period = np.full(batch, pred.stride_period_s)
    speed = np.full(batch, pred.speed_mps)
    distance = speed * CYCLES * period
    fields: dict[str, Any] = {
        "distance_m": distance,
        "speed_mps": speed,
        "energy_j": 0.5 * MASS * 9.81 * distance,
        "cost_of_transport": np.full(batch, 0.5),
        "stride_length_m": speed * period,
        "relative_stride_length": speed * period / HIP,
        "duty_factor": np.full(batch, duty),
        "duty_factors": np.full((batch, 4), duty),
        "footfall_phases": np.tile([0.25, 0.75, 0.0, 0.5], (batch, 1)),
        "footfall_order": ("LH,LF,RH,RF",) * batch,
        "support_fraction": np.ones(batch),
        "positive_work_cot": np.full(batch, 0.3),
        "mechanical_power_w_per_kg": np.full(batch, 0.5 * 9.81 * pred.speed_mps),
        "planted_duty_factors": np.full((batch, 4), 0.6),
        "slip_per_stance_m": np.zeros((batch, 4)),
        "touchdowns_per_cycle": np.ones((batch, 4)),
        "peak_hoof_load_n_per_kg": np.tile([7.0, 4.7], (batch, 1)),
        "lateral_drift_m": np.zeros(batch),
        "heading_change_deg": np.zeros(batch),
        "crab_angle_deg": np.zeros(batch),
        "tracking_rms_deg": np.full(batch, 2.0),
        "tracking_rms_per_joint_deg": np.full((batch, len(joint_names())), 2.0),
        "fallen": np.zeros(batch, dtype=bool),
        "upright_fraction": np.ones(batch),
        "diverged": np.zeros(batch, dtype=bool),
        "period_s": period,
        "hip_height_m": HIP,
        "mass_kg": MASS,
    }
    fields.update(overrides)
    return Metrics(**fields)
