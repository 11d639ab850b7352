"""Physics fitness in worker processes and on Ray equals the in-process result, bit for bit."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from equigait.ge import Engine, load_params, parse_grammar
from equigait.ge.executors import ProcessPoolExecutor, RayExecutor
from equigait.optimise.calibration_data import data_path
from equigait.optimise.grammar_writer import gait_grammar
from equigait.optimise.pipeline import OptimiseConfig, Pipeline
from equigait.optimise.space import gait_space


def _setup(tmp_path: Path, nthread: int):  # type: ignore[no-untyped-def]
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=4, elite_size=1)
    cfg = OptimiseConfig(age_days=300.0, params=params, cycles=2.0)
    pipe = Pipeline(cfg, tmp_path / f"run{nthread}", nthread=nthread)
    gait = pipe.base_gait
    fitness = pipe.evaluator("gait", gait, np.full(12, 3000.0), np.full(12, 150.0))
    grammar = parse_grammar(gait_grammar(gait_space(gait)))
    return params, fitness, grammar


def test_process_pool_scores_equal_in_process(tmp_path: Path) -> None:
    params, fitness, grammar = _setup(tmp_path, 0)
    phen = Engine(grammar, params, seed=3).ask()
    _, fitness1, _ = _setup(tmp_path, 1)
    with ProcessPoolExecutor(workers=2) as ex:
        pooled = ex.evaluate(fitness1, phen)
    assert pooled == fitness(phen)


@pytest.mark.timeout(180)
def test_ge_run_on_ray_equals_in_process(tmp_path: Path) -> None:
    pytest.importorskip("ray")  # as in tests/ge/test_executors.py; CI (EQUIGAIT_NO_SKIP=1) fails a skip
    params, fitness, grammar = _setup(tmp_path, 0)
    local = Engine(grammar, params, seed=5).run(fitness)
    _, fitness1, _ = _setup(tmp_path, 1)
    with RayExecutor(num_workers=2) as ex:
        remote = Engine(grammar, params, seed=5).run(fitness1, ex)
    assert remote.best_phenotype == local.best_phenotype
    assert remote.best_fitness == local.best_fitness
    assert [s.best for s in remote.stats] == [s.best for s in local.stats]
    assert [s.mean for s in remote.stats] == [s.mean for s in local.stats]
