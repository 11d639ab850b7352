"""Gait fitness: errors from the Froude prediction, energy always positive, failures ranked last."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.fitness import GaitFitnessConfig, gait_fitness, gait_fitness_terms, predict
from equigait.fitness.gait_fitness import REFERENCE_COT

from .conftest import CYCLES, HIP, ideal_metrics


def test_ideal_walk_scores_only_energy() -> None:
    cfg = GaitFitnessConfig()
    m = ideal_metrics(3)
    score = gait_fitness(m, cfg, cycles=CYCLES)
    assert score.dtype == np.float64 and score.shape == (3,)
    np.testing.assert_allclose(score, cfg.w_energy * 0.5 / REFERENCE_COT)
    assert np.all(score > 0)  # the paper: a zero score is impossible


def test_each_error_raises_the_score() -> None:
    cfg = GaitFitnessConfig(w_footfall=0.3, w_support=0.5)
    base = float(gait_fitness(ideal_metrics(), cfg, cycles=CYCLES)[0])
    pred = predict(HIP)
    worse = {
        "distance_m": ideal_metrics().distance_m * 0.8,
        "relative_stride_length": np.array([pred.relative_stride_length * 1.3]),
        "duty_factors": np.array([[0.5, 0.8, 0.6, 0.65]]),
        "cost_of_transport": np.array([0.9]),
        "footfall_phases": np.array([[0.5, 0.75, 0.0, 0.5]]),
        "support_fraction": np.array([0.8]),
        "planted_duty_factors": np.array([[0.3, 0.6, 0.6, 0.6]]),
        "slip_per_stance_m": np.array([[0.0, 0.05, 0.0, 0.0]]),
        "touchdowns_per_cycle": np.array([[1.0, 1.0, 2.0, 1.0]]),
        "peak_hoof_load_n_per_kg": np.array([[12.0, 4.7]]),
        "lateral_drift_m": np.array([0.4]),
        "crab_angle_deg": np.array([-3.0]),
    }
    for key, value in worse.items():
        s = float(gait_fitness(ideal_metrics(**{key: value}), cfg, cycles=CYCLES)[0])
        assert s > base, key


def test_relative_errors_are_exact() -> None:
    cfg = GaitFitnessConfig(w_energy=0.0)
    m = ideal_metrics(
        distance_m=ideal_metrics().distance_m * 0.9, duty_factors=np.array([[0.0, 0.0, 0.0, 0.0]])
    )
    terms = gait_fitness_terms(m, cfg, cycles=CYCLES)
    assert terms["distance"][0] == pytest.approx(0.1)
    assert terms["duty"][0] == pytest.approx(cfg.w_duty * 1.0)  # 100 % off, weighted
    assert terms["stride"][0] == pytest.approx(0.0, abs=1e-12)


def test_duty_factor_target_defaults_to_the_warmblood_walk_and_froude_restores_the_table() -> None:
    m = ideal_metrics(duty_factors=np.full((1, 4), 0.62))
    assert GaitFitnessConfig().duty_factor == 0.62 and GaitFitnessConfig().w_duty == 5.0
    on = gait_fitness_terms(m, GaitFitnessConfig(), cycles=CYCLES)["duty"][0]
    table = predict(HIP).duty_factor
    froude = gait_fitness_terms(m, GaitFitnessConfig(duty_factor=None), cycles=CYCLES)["duty"][0]
    assert on == 0.0 < froude == pytest.approx(5.0 * abs(0.62 - table) / table)


def test_footfall_error_is_circular() -> None:
    cfg = GaitFitnessConfig(w_footfall=1.0)
    # LF touching down at 0.99 instead of 0.25 is 0.26 of a cycle off, not 0.74
    m = ideal_metrics(footfall_phases=np.array([[0.99, 0.75, 0.0, 0.5]]))
    assert gait_fitness_terms(m, cfg, cycles=CYCLES)["footfall"][0] == pytest.approx(0.26 / 0.5 / 4)


def test_unmeasurable_values_are_capped_not_nan() -> None:
    cfg = GaitFitnessConfig()
    m = ideal_metrics(
        2,
        distance_m=np.array([np.nan, -1.0]),
        cost_of_transport=np.array([np.inf, np.nan]),
        duty_factors=np.array([[np.nan] * 4, [0.6] * 4]),
        period_s=np.array([0.0, np.nan]),
    )
    score = gait_fitness(m, cfg, cycles=CYCLES)
    assert np.all(np.isfinite(score)) and np.all(score <= cfg.walking_bound)


def test_cycles_must_be_positive_whole() -> None:
    for bad in (0, -1, 2.5, True):
        with pytest.raises(InputError, match="cycles"):
            gait_fitness(ideal_metrics(), GaitFitnessConfig(), cycles=bad)  # type: ignore[arg-type]


def test_config_from_table_round_trip_and_errors() -> None:
    cfg = GaitFitnessConfig.from_table(
        {
            "w_energy": 0.2,
            "froude": 0.25,
            "duty_factor": 0.62,
            "footfall_phases": {"LF": 0.3, "RF": 0.8, "LH": 0, "RH": 0.5},
        },
        source="run.toml",
        prefix="fitness.gait.",
    )
    assert (cfg.w_energy, cfg.froude, cfg.duty_factor) == (0.2, 0.25, 0.62)
    assert cfg.footfall_phases == (0.3, 0.8, 0.0, 0.5)
    assert GaitFitnessConfig.from_table(cfg.to_table(), source="x") == cfg
    assert GaitFitnessConfig.from_table({}, source="x") == GaitFitnessConfig()
    bad = [
        ({"w_enrgy": 1.0}, "fitness.gait.w_enrgy"),
        ({"w_energy": -1.0}, "fitness.gait.w_energy"),
        ({"w_energy": "1"}, "fitness.gait.w_energy"),
        ({"froude": 0}, "fitness.gait.froude"),
        ({"duty_factor": 1.0}, "fitness.gait.duty_factor"),
        ({"error_cap": True}, "fitness.gait.error_cap"),
        ({"footfall_phases": {"LF": 0.3}}, "fitness.gait.footfall_phases"),
        ({"footfall_phases": {"LF": 1.3, "RF": 0.8, "LH": 0, "RH": 0.5}}, "fitness.gait.footfall_phases.LF"),
    ]
    for table, key in bad:
        with pytest.raises(InputError) as err:
            GaitFitnessConfig.from_table(table, source="run.toml", prefix="fitness.gait.")
        assert str(err.value).startswith(f"run.toml: {key}:"), table


def test_direct_construction_is_validated() -> None:
    with pytest.raises(InputError, match="w_duty"):
        GaitFitnessConfig(w_duty=-0.1)
    with pytest.raises(InputError, match="footfall_phases"):
        GaitFitnessConfig(footfall_phases=(0.1, 0.2))


def test_fallen_ranked_by_distance() -> None:
    cfg = GaitFitnessConfig()
    m = ideal_metrics(3, fallen=np.array([True, True, False]), distance_m=np.array([1.0, 5.0, 0.0]))
    s = gait_fitness(m, cfg, cycles=CYCLES)
    assert s[2] < s[1] < s[0]
    m2 = dataclasses.replace(m, diverged=np.array([False, True, False]))
    s2 = gait_fitness(m2, cfg, cycles=CYCLES)
    assert s2[2] < s2[0] < s2[1]


def test_credible_walk_terms_known_answers() -> None:
    cfg = GaitFitnessConfig()
    m = ideal_metrics(
        planted_duty_factors=np.array([[0.25, 0.5, 0.6, 0.0]]),
        slip_per_stance_m=np.array([[0.03, 0.06, 0.0, np.nan]]),
        touchdowns_per_cycle=np.array([[1.0, 2.0, 1.0, 1.0]]),
        peak_hoof_load_n_per_kg=np.array([[14.2, 9.0]]),
        lateral_drift_m=np.array([-0.15]),
        crab_angle_deg=np.array([4.0]),
    )
    t = gait_fitness_terms(m, cfg, cycles=CYCLES)
    # planted: weight 3, shortfalls below 0.53, relative: (0.28 + 0.03 + 0 + 0.53) / 0.53 / 4
    assert (cfg.w_planted, cfg.planted_duty) == (3.0, 0.53)
    assert t["planted"][0] == pytest.approx(3.0 * (0.28 + 0.03 + 0.0 + 0.53) / 0.53 / 4)
    # slip: weight 1; 1, 2, 0 and the cap (10) for an unmeasurable stance, in units of 3 cm
    assert t["slip"][0] == pytest.approx(1.0 * (1.0 + 2.0 + 0.0 + 10.0) / 4)
    assert t["touchdown"][0] == pytest.approx(0.5 * 1.0 / 4)
    assert t["load"][0] == pytest.approx(0.5 * (14.2 - 7.1) / 7.1)  # the fore peak only
    assert t["hind_load"][0] == pytest.approx(0.5 * (9.0 - 4.7) / 4.7)  # on by default, the hind peak only
    on = cfg
    off = dataclasses.replace(cfg, w_hind_load=0.0)
    assert gait_fitness_terms(m, off, cycles=CYCLES)["hind_load"][0] == 0.0
    below = gait_fitness_terms(
        ideal_metrics(peak_hoof_load_n_per_kg=np.array([[7.0, 4.6]])), on, cycles=CYCLES
    )
    assert below["load"][0] == 0.0 and below["hind_load"][0] == 0.0  # only loads above the references cost
    assert on.walking_bound > off.walking_bound  # a fallen candidate still scores above every walker
    assert t["straight"][0] == pytest.approx(0.5 * 0.5 * (1.0 + 2.0))
    ideal = gait_fitness_terms(ideal_metrics(), cfg, cycles=CYCLES)
    for k in ("planted", "slip", "touchdown", "load", "straight", "hind_load"):
        assert ideal[k][0] == 0.0, k
