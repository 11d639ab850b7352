"""Small fixed-seed pipeline runs (GE sequential/parallel/hybrid, CMA-ES) written to OUT/<name>, about
10 s in all: `python scripts/small_runs.py OUT`, then `python scripts/compare_runs.py REF OUT` checks
that a change of structure left every fitness value as it was."""

import sys
from dataclasses import replace
from pathlib import Path

from equigait.ge import load_params
from equigait.io import data_path
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.pipeline import Pipeline

out = Path(sys.argv[1])
params = replace(load_params(data_path("table1.toml")), generations=2, population_size=6, elite_size=1)
for name, approach, optimiser in [
    ("seq_ge", "sequential", "ge"),
    ("par_ge", "parallel", "ge"),
    ("hyb_ge", "hybrid", "ge"),
    ("seq_cmaes", "sequential", "cmaes"),
]:
    cfg = OptimiseConfig(
        age_days=365.0,
        params=params,
        approach=approach,
        optimiser=optimiser,
        seed=3,
        cycles=2.0,
        validation_cycles=3.0,
        sweep_k_steps=2,
        sweep_b_steps=2,
    )
    Pipeline(cfg, out / name).run()
    print(name, "done", flush=True)
