"""The final selection, the same for every optimiser: of the last search's archive, the
`SELECTION_CANDIDATES` best distinct phenotypes (by fitness, from every generation) are simulated
over the validation cycles, and the best one that walks them without falling (or diverging) is the
run's answer; the search's best if none does. Open-loop gaits optimised on a few cycles can drift
and fall later, and a near-best one that stays up is what a user wants to play. The validation
simulations are counted as evaluations (`evaluations` of the selection document).
"""

from __future__ import annotations

import time
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from equigait.optimise.config import SELECTION_CANDIDATES
from equigait.optimise.evaluate import PhenotypeFitness
from equigait.optimise.rundir import PhaseOutcome
from equigait.optimise.search import Archive


def select_robust(
    outcome: PhaseOutcome, archive: Archive, validation: PhenotypeFitness, validation_cycles: float
) -> tuple[PhaseOutcome, dict[str, Any]]:
    """(the chosen outcome, the selection document for selection.json)."""
    t0 = time.perf_counter()
    ranked = archive.best(SELECTION_CANDIDATES)
    if not ranked:  # nothing valid was evaluated: the search's best (1e8) stands
        walks = np.zeros(0, dtype=bool)
        chosen, rank = outcome, 0
    else:
        metrics = validation.simulate([validation.candidate(p) for p, _ in ranked]).metrics
        walks = ~(np.asarray(metrics.fallen) | np.asarray(metrics.diverged))
        rank = int(np.argmax(walks)) if walks.any() else 0
        chosen = replace(outcome, best_phenotype=ranked[rank][0], best_fitness=float(ranked[rank][1]))
    doc = {
        "outcome": asdict(chosen),
        "candidates": [
            {"fitness": f, "walks_validation": bool(w)} for (_, f), w in zip(ranked, walks, strict=True)
        ],
        "chosen_rank": rank,
        "validation_cycles": validation_cycles,
        "archive_size": len(archive),
        "evaluations": len(ranked),
        "wall_s": time.perf_counter() - t0,
    }
    return chosen, doc
