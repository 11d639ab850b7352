"""`equigait.optimise(horse, out=..., ...)`: the Fig. 2 pipeline as one library call, and its `Run`.

The `equigait.optimise` package is itself callable (`eg.optimise(horse, ...)` calls `optimise`
here), so the public name and the package name are the same thing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from equigait.gait import Gait
from equigait.gait.io import load_gait
from equigait.optimise.horse import HorseRef
from equigait.physics.sd_io import load_sd

SpringDampers = tuple[np.ndarray, np.ndarray]  # per-joint k (N m/rad) and b (N m s/rad), joint_names() order


class HasRef(Protocol):
    """A horse (`equigait.Horse`): anything that names its HorseRef."""

    @property
    def ref(self) -> HorseRef: ...


@dataclass(frozen=True)
class Run:
    """A finished optimisation run (its folder holds everything; see `optimise.rundir`)."""

    out: Path
    result: Mapping[str, Any]

    @property
    def best_gait(self) -> Gait:
        return load_gait(self.out / "best_gait.toml")

    @property
    def best_sd(self) -> SpringDampers:
        return load_sd(self.out / "best_sd.toml")

    @property
    def best_fitness(self) -> float:
        return float(self.result["best_fitness"])


def optimise(
    horse: HasRef,
    *,
    out: str | Path,
    approach: str = "sequential",
    optimiser: str = "ge",
    generations: int | None = None,
    population: int | None = None,
    seed: int = 1,
    cycles: float = 4.0,
    validation_cycles: float = 20.0,  # OptimiseConfig's VALIDATION_CYCLES, as `equigait optimise`
    selection_candidates: int = 24,  # OptimiseConfig's SELECTION_CANDIDATES, likewise
    selection_walk_checks: bool = True,  # OptimiseConfig's default, likewise
    params: str | Path | None = None,
    executor: str = "inprocess",
    workers: int | None = None,
    backend: str = "mujoco",
    sweep_extend_steps: int = 4,  # OptimiseConfig's SWEEP_EXTEND_STEPS; 0: the box alone
) -> Run:
    """The Fig. 2 pipeline on `horse` into the folder `out` (rerun to resume). GE parameters from
    `params` (TOML, GEVA key names; default Table 1), `generations`/`population` override them;
    `backend` "mjx" simulates in MuJoCo MJX (the [mjx] extra) instead of C MuJoCo."""
    from dataclasses import replace

    from equigait.ge import load_params
    from equigait.io import data_path
    from equigait.optimise.config import OptimiseConfig
    from equigait.optimise.pipeline import Pipeline
    from equigait.optimise.search import open_executor

    p = load_params(Path(params) if params is not None else data_path("table1.toml"))
    if generations is not None:
        p = replace(p, generations=generations)
    if population is not None:
        p = replace(p, population_size=population, elite_size=min(p.elite_size, population - 1))
    ref = horse.ref
    cfg = OptimiseConfig(
        age_days=ref.age_days,
        params=p,
        approach=approach,
        optimiser=optimiser,
        seed=seed,
        cycles=cycles,
        validation_cycles=validation_cycles,
        selection_candidates=selection_candidates,
        selection_walk_checks=selection_walk_checks,
        conformation=ref.conformation,
        breed_file=ref.breed_file,
        backend=backend,
        sweep_extend_steps=sweep_extend_steps,
    )
    ex, nthread = open_executor(executor, workers=workers)
    try:
        result = Pipeline(cfg, out, executor=ex, nthread=nthread).run()
    finally:
        if ex is not None:
            ex.close()
    return Run(Path(out), result)
