"""Spring-damper fitness: tracking error of the commanded gait; failures ranked last."""

from __future__ import annotations

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.fitness import SDFitnessConfig, sd_fitness, sd_fitness_terms

from .conftest import ideal_metrics


def test_better_tracking_scores_lower() -> None:
    rms = np.array([0.5, 2.0, 8.0, 30.0])
    per_joint = np.repeat(rms[:, None], 22, axis=1)
    m = ideal_metrics(4, tracking_rms_deg=rms, tracking_rms_per_joint_deg=per_joint)
    s = sd_fitness(m, SDFitnessConfig())
    assert s.dtype == np.float64
    assert np.all(np.diff(s) > 0)
    assert s[0] == pytest.approx(0.5 / 5.0 * 1.5)


def test_one_bad_joint_costs_more_than_the_same_rms_spread() -> None:
    even = np.full((1, 22), 3.0)
    one_bad = np.full((1, 22), 1.0)
    one_bad[0, 5] = 12.0
    cfg = SDFitnessConfig()
    a = sd_fitness(ideal_metrics(tracking_rms_deg=np.array([3.0]), tracking_rms_per_joint_deg=even), cfg)
    b = sd_fitness(ideal_metrics(tracking_rms_deg=np.array([3.0]), tracking_rms_per_joint_deg=one_bad), cfg)
    assert b[0] > a[0]


def test_nan_joints_and_energy_term() -> None:
    per_joint = np.full((2, 22), 2.0)
    per_joint[0, :] = np.nan
    per_joint[1, 3] = np.nan
    m = ideal_metrics(2, tracking_rms_per_joint_deg=per_joint)
    terms = sd_fitness_terms(m, SDFitnessConfig())
    assert terms["worst_joint"][0] == pytest.approx(0.5 * 10.0)  # nothing measured: the cap
    assert terms["worst_joint"][1] == pytest.approx(0.5 * 2.0 / 5.0)
    cheap = sd_fitness(ideal_metrics(cost_of_transport=np.array([0.2])), SDFitnessConfig(w_energy=0.1))
    dear = sd_fitness(ideal_metrics(cost_of_transport=np.array([0.9])), SDFitnessConfig(w_energy=0.1))
    assert cheap[0] < dear[0]


def test_config_table() -> None:
    cfg = SDFitnessConfig.from_table({"tracking_scale_deg": 3, "w_energy": 0.05}, source="run.toml")
    assert cfg.tracking_scale_deg == 3.0 and SDFitnessConfig.from_table(cfg.to_table(), source="x") == cfg
    with pytest.raises(InputError, match=r"^run\.toml: fitness\.sd\.tracking_scale_deg:"):
        SDFitnessConfig.from_table({"tracking_scale_deg": 0}, source="run.toml", prefix="fitness.sd.")
    with pytest.raises(InputError, match="unknown key"):
        SDFitnessConfig.from_table({"scale": 1}, source="run.toml")
