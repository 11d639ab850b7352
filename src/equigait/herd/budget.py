"""`--budget`: how much search each horse gets, as GE parameters.

- `quick`: 8 generations of 20 (a few hundred simulations a horse: minutes on a laptop);
- `table1`: the paper's Table 1 (50 generations of 75);
- `GENxPOP`, e.g. `10x20`: Table 1 with that many generations and that population.
"""

from __future__ import annotations

import re
from dataclasses import replace

from equigait import limits
from equigait.errors import InputError
from equigait.ge import GEParams, load_params
from equigait.optimise.calibration_data import data_path

QUICK = (8, 20)
_GEN_X_POP = re.compile(r"^\s*(\d+)\s*x\s*(\d+)\s*$", re.IGNORECASE)


def budget_params(budget: str) -> GEParams:
    """GE parameters of a budget name; InputError naming HerdConfig.budget for anything else."""
    table1 = load_params(data_path("table1.toml"))
    name = budget.strip().lower()
    if name == "table1":
        return table1
    if name == "quick":
        generations, population = QUICK
    else:
        m = _GEN_X_POP.match(name)
        if m is None:
            raise InputError(
                f"expected quick, table1 or GENERATIONSxPOPULATION (e.g. 10x20), got {budget!r}",
                source="HerdConfig.budget",
            )
        generations, population = int(m.group(1)), int(m.group(2))
    if not (1 <= generations <= limits.MAX_GENERATIONS and 2 <= population <= limits.MAX_POPULATION):
        raise InputError(
            f"needs 1 to {limits.MAX_GENERATIONS} generations and a population of 2 to {limits.MAX_POPULATION}, "
            f"got {generations}x{population}",
            source="HerdConfig.budget",
        )
    return replace(
        table1,
        generations=generations,
        population_size=population,
        elite_size=min(table1.elite_size, population - 1),
    )


def parse_steps(text: str, source: str) -> tuple[int, int]:
    """`8x4` -> (8, 4): the s-d sweep's k steps and b steps (each >= 2)."""
    m = _GEN_X_POP.match(text)
    top = limits.MAX_SWEEP_STEPS
    if m is None or not (2 <= int(m.group(1)) <= top and 2 <= int(m.group(2)) <= top):
        raise InputError(f"expected KxB with both in [2, {top}] (e.g. 8x4), got {text!r}", source=source)
    return int(m.group(1)), int(m.group(2))
