"""The final selection, the same for every optimiser: of the last search's archive, the
`SELECTION_CANDIDATES` best distinct phenotypes (by fitness, from every generation) are simulated
over the validation cycles, nominally and under each harder condition (lower floor friction,
lateral kicks: `OptimiseConfig.selection_conditions`); of those that walk every condition without
falling or diverging, the one with the best gait fitness over the nominal validation run is the
run's answer; if none is robust, the best that walks the nominal run; the search's best if none
does. Open-loop gaits optimised on a few cycles can drift and fall later, or only walk on the exact
floor they were tuned on; a near-best one that stays up is what a user wants to play. Every
validation simulation is counted (`evaluations` of the selection document).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from equigait.fitness import gait_fitness
from equigait.optimise.config import SELECTION_CANDIDATES
from equigait.optimise.evaluate import PhenotypeFitness
from equigait.optimise.rundir import PhaseOutcome
from equigait.optimise.search import Archive


def select_robust(
    outcome: PhaseOutcome,
    archive: Archive,
    validation: PhenotypeFitness,
    validation_cycles: float,
    *,
    harder: Sequence[PhenotypeFitness] = (),
) -> tuple[PhaseOutcome, dict[str, Any]]:
    """(the chosen outcome, the selection document for selection.json)."""
    t0 = time.perf_counter()
    ranked = archive.best(SELECTION_CANDIDATES)
    robust = np.zeros(len(ranked), dtype=bool)
    vfit = np.full(len(ranked), np.inf)
    if not ranked:  # nothing valid was evaluated: the search's best (1e8) stands
        walks = np.zeros(0, dtype=bool)
        chosen, rank = outcome, 0
    else:
        cands = [validation.candidate(p) for p, _ in ranked]
        metrics = validation.simulate(cands).metrics
        walks = ~(np.asarray(metrics.fallen) | np.asarray(metrics.diverged))
        vfit = gait_fitness(metrics, validation.gait_config, cycles=validation.measured_cycles)
        robust = walks.copy()
        for ev in harder:
            mc = ev.simulate(cands).metrics
            robust &= ~(np.asarray(mc.fallen) | np.asarray(mc.diverged))
        pool = robust if robust.any() else walks
        rank = int(np.argmin(np.where(pool, vfit, np.inf))) if pool.any() else 0
        chosen = replace(outcome, best_phenotype=ranked[rank][0], best_fitness=float(ranked[rank][1]))
    doc = {
        "outcome": asdict(chosen),
        "candidates": [
            {"fitness": f, "walks_validation": bool(w), "robust": bool(r), "validation_fitness": float(v)}
            for (_, f), w, r, v in zip(ranked, walks, robust, vfit, strict=True)
        ],
        "chosen_rank": rank,
        "validation_cycles": validation_cycles,
        "conditions": [dict(_conditions(ev, validation)) for ev in harder],
        "archive_size": len(archive),
        "evaluations": len(ranked) * (1 + len(harder)),
        "wall_s": time.perf_counter() - t0,
    }
    return chosen, doc


def _conditions(ev: PhenotypeFitness, nominal: PhenotypeFitness) -> dict[str, Any]:
    """The SimConfig fields in which a harder condition differs from the nominal run."""
    a, b = asdict(ev.sim), asdict(nominal.sim)
    return {k: v for k, v in a.items() if b.get(k) != v}
