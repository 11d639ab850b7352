"""The final selection, the same for every optimiser: of the last search's archive, the
`SELECTION_CANDIDATES` best distinct phenotypes (by fitness, from every generation) are simulated
over the validation cycles, nominally, under each harder condition (lower floor friction, lateral
kicks and pushes, other starts from standing: `OptimiseConfig.selection_conditions`) and at finer
timesteps. A candidate passes a harder condition when it walks it without falling or diverging,
another start (with `start_same_walk`, the default) when it walks the same walk from it (same
footfall order, speed within 10 % of its nominal run, as the walk checks' start checks ask), and a
finer timestep when it walks the same walk there (same footfall order, speed within 5 %, every duty
factor within 0.03 of its nominal run: `walk_checks.LIMITS`). With `start_same_walk` the starts rank
after the rest, as the walk checks count their start checks apart from the issue's list: of two
candidates, the one passing more of the rest wins, and the starts decide only between equals (a
start passed at the cost of a walk check is no gain: of the 365-day must-show run's 24 best, 1 walks
the same walk from both starts, bench/results/start_scoring_2026-12-25.md). With `walk_checks` (the
default), each of the walk checks its nominal validation run passes (`walk_checks.nominal_passes`:
footfall, duty band, Froude speed, touchdowns, planted stance, slip, drift, crab, fore load, cost of
transport) counts as one more condition passed, so the count is the walk checks' own. Of the
candidates that walk the nominal run, those passing the most conditions are kept, and of them the
one with the best gait fitness over the nominal validation run is the run's answer; the search's
best if none walks. Only the `FINE_CHECKED` leaders after the harder conditions are run at the finer
timesteps (each costs 2-4x a nominal run). Open-loop gaits optimised on a few cycles can drift and
fall later, only walk on the exact floor they were tuned on, or walk only at the timestep they were
tuned at; a near-best one that stays up everywhere is what a user wants to play. Every validation
simulation is counted (`evaluations` of the selection document).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from equigait.fitness import gait_fitness, predict
from equigait.fitness.walk_checks import LIMITS, nominal_passes
from equigait.optimise.config import SELECTION_CANDIDATES
from equigait.optimise.evaluate import PhenotypeFitness
from equigait.optimise.rundir import PhaseOutcome
from equigait.optimise.search import Archive

FINE_CHECKED = 3  # leaders re-run at the finer timesteps (see select_robust)


def select_robust(
    outcome: PhaseOutcome,
    archive: Archive,
    validation: PhenotypeFitness,
    validation_cycles: float,
    *,
    harder: Sequence[PhenotypeFitness] = (),
    finer: Sequence[PhenotypeFitness] = (),
    candidates: int = SELECTION_CANDIDATES,
    walk_checks: bool = True,
    start_same_walk: bool = True,
) -> tuple[PhaseOutcome, dict[str, Any]]:
    """(the chosen outcome, the selection document for selection.json); `candidates`: how many of
    the archive's best distinct phenotypes are re-checked (OptimiseConfig.selection_candidates);
    `walk_checks`: also count the walk checks each nominal validation run passes
    (OptimiseConfig.selection_walk_checks); `start_same_walk`: a harder condition that starts the
    walk otherwise (another `ramp_cycles`) asks the same walk, not only a stand
    (OptimiseConfig.selection_start_same_walk)."""
    starts = [start_same_walk and ev.sim.ramp_cycles != validation.sim.ramp_cycles for ev in harder]
    t0 = time.perf_counter()
    ranked = archive.best(candidates)
    n_cond = len(harder) + len(finer)
    passed = np.zeros((len(ranked), n_cond), dtype=bool)
    checked = np.zeros((len(ranked), n_cond), dtype=bool)
    vfit = np.full(len(ranked), np.inf)
    nominal_ok = np.zeros((len(ranked), 0), dtype=bool)
    check_names: list[str] = []
    if not ranked:  # nothing valid was evaluated: the search's best (1e8) stands
        walks = np.zeros(0, dtype=bool)
        chosen, rank = outcome, 0
    else:
        cands = [validation.candidate(p) for p, _ in ranked]
        metrics = validation.simulate(cands).metrics
        walks = _walks(metrics)
        vfit = gait_fitness(metrics, validation.gait_config, cycles=validation.measured_cycles)
        if walk_checks:
            target = predict(float(metrics.hip_height_m), validation.gait_config.froude).speed_mps
            ok = nominal_passes(metrics, target_speed_mps=target, measured_cycles=validation.measured_cycles)
            check_names = list(ok)
            nominal_ok = np.stack([ok[k] for k in check_names], axis=1) & walks[:, None]
        for c, ev in enumerate(harder):
            m = ev.simulate(cands).metrics
            passed[:, c] = (_same_start_walk(metrics, m) if starts[c] else _walks(m)) & walks
            checked[:, c] = True
        # The finer timesteps cost 2-4x a nominal run each: only the FINE_CHECKED leaders so far (most
        # harder conditions passed, the starts counted after the rest, then best validation fitness) are
        # run there. Every unchecked candidate ranks behind them (it passes no more harder conditions,
        # and ties lose on fitness), so the choice is the one checking every candidate would make.
        extra = np.array(starts + [False] * len(finer), dtype=bool)  # ranked after the rest

        def order() -> np.ndarray:
            first = passed[:, ~extra].sum(axis=1) + nominal_ok.sum(axis=1)
            return _order(first, passed[:, extra].sum(axis=1), vfit, walks)

        lead = order()[:FINE_CHECKED]
        if finer and lead.size:
            sub = [cands[i] for i in lead]
            for c, ev in enumerate(finer, start=len(harder)):
                passed[lead, c] = _same_walk(metrics, ev.simulate(sub).metrics, rows=lead)
                checked[lead, c] = True
        ranking = order()
        rank = int(ranking[0]) if ranking.size else 0
        chosen = replace(outcome, best_phenotype=ranked[rank][0], best_fitness=float(ranked[rank][1]))
    conditions = [
        {**_conditions(ev, validation), **({"same_walk": True} if start else {})}
        for ev, start in zip(harder, starts, strict=True)
    ]
    conditions += [{**_conditions(ev, validation), "same_walk": True} for ev in finer]
    doc = {
        "outcome": asdict(chosen),
        "candidates": [
            {
                "fitness": f,
                "walks_validation": bool(w),
                "robust": bool(w and p.all()),
                # None: not run there (only the leaders are run at the finer timesteps)
                "conditions_passed": [bool(x) if k else None for x, k in zip(p, q, strict=True)],
                "validation_fitness": float(v),
                # the walk checks of the nominal validation run it fails (with walk_checks)
                **(
                    {"walk_checks_failed": [c for c, x in zip(check_names, n, strict=True) if not x]}
                    if check_names
                    else {}
                ),
            }
            for (_, f), w, p, q, v, n in zip(ranked, walks, passed, checked, vfit, nominal_ok, strict=True)
        ],
        "chosen_rank": rank,
        "validation_cycles": validation_cycles,
        "conditions": conditions,
        "walk_checks": check_names,  # counted per candidate (empty: not counted)
        "archive_size": len(archive),
        "evaluations": len(ranked) * (1 + len(harder))
        + (int(checked[:, -1].sum()) * len(finer) if finer else 0),
        "wall_s": time.perf_counter() - t0,
    }
    return chosen, doc


def _order(first: np.ndarray, then: np.ndarray, vfit: np.ndarray, walks: np.ndarray) -> np.ndarray:
    """Indices of the walkers: most of the `first` conditions passed first, then most of the `then`
    ones, then best validation fitness, then rank."""
    idx = np.flatnonzero(walks)
    return idx[np.lexsort((idx, vfit[idx], -then[idx], -first[idx]))]


def _walks(m: Any) -> np.ndarray:
    return ~(np.asarray(m.fallen) | np.asarray(m.diverged))


def _same_walk(nominal: Any, fine: Any, rows: np.ndarray | None = None) -> np.ndarray:
    """Per candidate of `fine`: its finer-timestep run walks the same walk as its nominal run, row
    `rows[i]` of `nominal` (default: row i), by the walk checks' limits. Metrics are per candidate
    (never batch-dependent), so the nominal batch's rows serve without simulating them again."""
    r = np.arange(len(fine.footfall_order)) if rows is None else np.asarray(rows)
    v0, v1 = np.asarray(nominal.speed_mps)[r], np.asarray(fine.speed_mps)
    orders0 = [nominal.footfall_order[i] for i in r]
    same_order = np.array([a == b for a, b in zip(orders0, fine.footfall_order, strict=True)])
    duty = np.all(
        np.abs(np.asarray(fine.duty_factors) - np.asarray(nominal.duty_factors)[r]) <= LIMITS["dt_duty"],
        axis=1,
    )
    with np.errstate(invalid="ignore"):
        speed = np.abs(v1 - v0) <= LIMITS["dt_speed_rel"] * np.abs(v0)
    return _walks(fine) & same_order & duty & speed


def _same_start_walk(nominal: Any, started: Any) -> np.ndarray:
    """Per candidate: its run started otherwise walks the same walk as its nominal run, as the walk
    checks' start checks ask (`walk_checks.check_walk`): no fall, the same footfall order, speed
    within LIMITS["start_speed_rel"] (at least 2 cm/s)."""
    v0, v1 = np.asarray(nominal.speed_mps), np.asarray(started.speed_mps)
    same_order = np.array(
        [a == b for a, b in zip(nominal.footfall_order, started.footfall_order, strict=True)]
    )
    with np.errstate(invalid="ignore"):
        speed = np.abs(v1 - v0) <= np.maximum(LIMITS["start_speed_rel"] * np.abs(v0), 0.02)
    return _walks(started) & same_order & speed


def _conditions(ev: PhenotypeFitness, nominal: PhenotypeFitness) -> dict[str, Any]:
    """The SimConfig fields in which a harder condition differs from the nominal run."""
    a, b = asdict(ev.sim), asdict(nominal.sim)
    return {k: v for k, v in a.items() if b.get(k) != v}
