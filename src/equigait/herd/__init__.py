"""Herds: many distinct horses optimised, delivered as animation files, listed in herd.json.

Public API:
- `prepare_run(run_dir, *, horse_id=None) -> Path`: model.xml + motion.npz for a finished optimise run;
- `HerdConfig`, `run_herd(cfg, out, *, executor, workers, address, on_horse, progress) -> manifest`;
- `sample_herd`, `HorseDraw`: the seeded draw of ages and conformations;
- `load_variation`, `DEFAULT_VARIATION`, `Spread`: conformation variation files;
- `budget_params`: `quick` / `table1` / `GENxPOP` -> GE parameters.
"""

from equigait.herd.budget import budget_params
from equigait.herd.config import CONFIG_FILE, HerdConfig, parse_ages
from equigait.herd.deliver import prepare_run
from equigait.herd.run import run_herd
from equigait.herd.sample import HorseDraw, sample_herd
from equigait.herd.variation import DEFAULT_VARIATION, Spread, load_variation

__all__ = [
    "CONFIG_FILE",
    "DEFAULT_VARIATION",
    "HerdConfig",
    "HorseDraw",
    "Spread",
    "budget_params",
    "load_variation",
    "parse_ages",
    "prepare_run",
    "run_herd",
    "sample_herd",
]
