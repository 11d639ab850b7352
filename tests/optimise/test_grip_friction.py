"""Scoring on a grippier floor (OptimiseConfig.grip_friction): a walk must not need its hooves to slide."""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.ge import Engine, load_params, parse_grammar
from equigait.optimise.calibration_data import data_path
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.default_walk import default_walk
from equigait.optimise.grammar_writer import gait_grammar
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.space import gait_space, joint_gains_to_channels


def _params():  # type: ignore[no-untyped-def]
    return replace(load_params(data_path("table1.toml")), generations=1, population_size=8, elite_size=1)


def test_grip_friction_is_configuration_that_old_run_folders_do_not_see() -> None:
    off = OptimiseConfig(age_days=365.0, params=_params())
    on = replace(off, grip_friction=1.2)
    assert "grip_friction" not in off.to_json()  # older config.json files still match
    assert on.to_json()["grip_friction"] == 1.2
    assert OptimiseConfig.from_json(on.to_json()) == on
    assert {"friction": 1.2} in on.selection_conditions()
    assert {"friction": 1.2} not in off.selection_conditions()
    with pytest.raises(InputError, match="--grip-friction"):
        replace(off, grip_friction=-1.0)


def test_a_candidate_scores_the_worse_of_its_nominal_and_grippier_runs() -> None:
    cfg = OptimiseConfig(age_days=365.0, params=_params(), cycles=4.0, grip_friction=1.2)
    pipe = Pipeline(cfg, Path(tempfile.mkdtemp()) / "run")
    gait = pipe.base_gait
    walk = default_walk(pipe.spec)  # the calibrated gains the default walk walks with
    k, b = joint_gains_to_channels(walk.kp, walk.kv)
    fitness = pipe.evaluator("gait", gait, k, b)
    phenotypes = Engine(parse_grammar(gait_grammar(gait_space(gait))), cfg.params, seed=3).ask()[:4]
    scores = np.array(fitness(phenotypes))
    cands = [fitness.candidate(p) for p in phenotypes]
    nominal = fitness.score(fitness.simulate(cands).metrics)
    grip = fitness.score(fitness.simulate(cands, sim_config=replace(fitness.sim, friction=1.2)).metrics)
    np.testing.assert_array_equal(scores, np.maximum(nominal, grip))
    assert np.any(grip > nominal)  # the grippier floor is a different, here harder, test
    plain = replace(fitness, grip_friction=0.0)
    np.testing.assert_array_equal(np.array(plain(phenotypes)), nominal)
