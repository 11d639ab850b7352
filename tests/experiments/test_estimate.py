"""The design estimate's arithmetic (experiments/estimate.run_seconds), on times with a known answer, the
probe runs' settings, and the design's calibration and cone reaching every run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from equigait.errors import InputError
from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs, table1_params
from equigait.experiments.estimate import PROBE_GENERATIONS, GenerationTimes, probe_config, run_seconds
from equigait.experiments.models import MODELS
from equigait.optimise.config import OptimiseConfig

# later generations: s-d 2 s, gait 3 s, combined 4 s; generation 0: 5, 6 and 7 s; 10 s per run besides
T = GenerationTimes("I", 2.0, 3.0, 4.0, 10.0, sd_first_s=5.0, gait_first_s=6.0, combined_first_s=7.0)


@pytest.mark.parametrize(
    ("approach", "seconds"),
    [
        ("sequential", (5 + 50 * 2) + (6 + 50 * 3) + 10),  # generation 0 then 50 later ones, per phase
        ("cmaes", (5 + 50 * 2) + (6 + 50 * 3) + 10),
        ("parallel", (7 + 50 * 4) + 10),
        ("parallel_equal_time", (7 + 100 * 4) + 10),  # twice the generations
        ("hybrid", 2 * ((5 + 25 * 2) + (6 + 25 * 3)) + 10),  # s-d, gait, s-d, gait of G/2 each
    ],
)
def test_run_seconds_counts_generation_zero_apart(approach: str, seconds: float) -> None:
    assert run_seconds(T, approach, 50) == pytest.approx(seconds)


def test_a_cheaper_later_generation_lowers_the_estimate() -> None:
    # the fitness cache answers repeats after generation 0: timing every generation like the first
    # (the earlier rule) overstates a run
    same = GenerationTimes("I", 5.0, 6.0, 7.0, 10.0, sd_first_s=5.0, gait_first_s=6.0, combined_first_s=7.0)
    assert run_seconds(same, "sequential", 50) == pytest.approx(51 * (5 + 6) + 10)
    assert run_seconds(T, "sequential", 50) < run_seconds(same, "sequential", 50)


def test_the_probes_run_the_designs_own_settings(tmp_path: Path) -> None:
    # before 2026-12-24 the probes ran OptimiseConfig's defaults: `estimate --timestep 0.002` timed 1 ms runs
    cal = (str(tmp_path / "sd_base_range.toml"), str(tmp_path / "base_gait.toml"))
    design = ExperimentConfig(timestep=0.002, cone="elliptic", calibration=cal, population=20, cycles=3.0)
    for model, age in MODELS.items():
        for approach in ("sequential", "parallel"):
            cfg = probe_config(design, model, approach)
            assert (cfg.age_days, cfg.approach, cfg.seed) == (age, approach, 1)
            assert (cfg.timestep, cfg.cone, cfg.base_range_file, cfg.base_gait_file) == (
                0.002,
                "elliptic",
                *cal,
            )
            assert (cfg.params.generations, cfg.params.population_size, cfg.cycles) == (
                PROBE_GENERATIONS,
                20,
                3.0,
            )
    # at the defaults, what the probes always ran
    plain = probe_config(ExperimentConfig(population=75, cycles=4.0), "I", "sequential")
    assert plain == OptimiseConfig(
        age_days=MODELS["I"],
        params=table1_params(PROBE_GENERATIONS, 75),
        approach="sequential",
        seed=1,
        cycles=4.0,
    )


def test_a_calibration_and_cone_reach_every_run_and_the_manifest(tmp_path: Path) -> None:
    cal = (str(tmp_path / "sd_base_range.toml"), str(tmp_path / "base_gait.toml"))
    design = ExperimentConfig(cone="elliptic", calibration=cal)
    assert design.to_json()["calibration"] == list(cal) and design.to_json()["cone"] == "elliptic"
    for spec in run_specs(design):
        cfg = spec.optimise_config()
        assert (cfg.cone, cfg.base_range_file, cfg.base_gait_file) == ("elliptic", *cal)
        assert RunSpec.from_json(json.loads(json.dumps(spec.to_json()))) == spec
    # an experiment made before the options writes neither and reads back the pyramidal cone, no calibration
    plain = ExperimentConfig()
    assert "calibration" not in plain.to_json() and "cone" not in plain.to_json()
    spec = run_specs(plain)[0]
    assert "calibration" not in spec.to_json() and "cone" not in spec.to_json()
    back = RunSpec.from_json(spec.to_json())
    assert back == spec and (back.cone, back.calibration) == ("pyramidal", None)
    with pytest.raises(InputError, match="ExperimentConfig.cone"):
        ExperimentConfig(cone="square")
