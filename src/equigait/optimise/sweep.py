"""The rapid s-d range sweep (paper Section 5.2).

Every joint gets the same double (k, b) of multipliers of the adult base model's default gains;
the doubles form an even grid over the base range. Each double runs the base-model gait once, all
doubles in one batch, scored by the s-d fitness; the most stable double (lowest score, fallen and
diverged ones last) sets the centre of the s-d grammar's ranges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from equigait.fitness import SDFitnessConfig, sd_fitness
from equigait.gait import Gait
from equigait.optimise.calibration_data import BaseRange
from equigait.optimise.evaluate import Candidate, PhenotypeFitness
from equigait.optimise.space import joint_gains_to_channels


@dataclass(frozen=True)
class SweepResult:
    k_multipliers: tuple[float, ...]
    b_multipliers: tuple[float, ...]
    scores: tuple[tuple[float, ...], ...]  # [i_k][i_b]
    fallen: tuple[tuple[bool, ...], ...]
    best: tuple[float, float]  # (k multiplier, b multiplier)
    k: tuple[float, ...]  # chosen per-channel k (N m/rad)
    b: tuple[float, ...]

    def to_json(self) -> dict[str, object]:
        return {
            "k_multipliers": list(self.k_multipliers),
            "b_multipliers": list(self.b_multipliers),
            "scores": [list(r) for r in self.scores],
            "fallen": [list(r) for r in self.fallen],
            "best": list(self.best),
            "k": list(self.k),
            "b": list(self.b),
        }

    @classmethod
    def from_json(cls, d: dict[str, object]) -> SweepResult:
        def tup(x: object) -> tuple:  # type: ignore[type-arg]
            return tuple(tuple(r) if isinstance(r, list) else r for r in x)  # type: ignore[attr-defined]

        return cls(
            tup(d["k_multipliers"]),
            tup(d["b_multipliers"]),
            tup(d["scores"]),
            tup(d["fallen"]),
            tup(d["best"]),  # type: ignore[arg-type]
            tup(d["k"]),
            tup(d["b"]),
        )


def sweep(
    evaluator: PhenotypeFitness,
    gait: Gait,
    base_kp: np.ndarray,
    base_kv: np.ndarray,
    base_range: BaseRange,
    *,
    k_steps: int = 8,
    b_steps: int = 4,
    geometric: bool = False,
    sd_config: SDFitnessConfig | None = None,
) -> SweepResult:
    """`base_kp`/`base_kv`: the adult's per-joint default gains that the multipliers scale.
    Even increments (the paper's), or geometric ones for the wide calibration sweep."""
    space = np.geomspace if geometric else np.linspace
    km = space(*base_range.k_multiplier, k_steps)
    bm = space(*base_range.b_multiplier, b_steps)
    k_base, b_base = joint_gains_to_channels(base_kp, base_kv)
    cands = [Candidate(gait, k_base * a, b_base * c) for a in km for c in bm]
    metrics = evaluator.simulate(cands).metrics
    scores = sd_fitness(metrics, sd_config or evaluator.sd_config).reshape(k_steps, b_steps)
    fallen = (np.asarray(metrics.fallen) | np.asarray(metrics.diverged)).reshape(k_steps, b_steps)
    i, j = np.unravel_index(int(np.argmin(scores)), scores.shape)
    return SweepResult(
        k_multipliers=tuple(float(x) for x in km),
        b_multipliers=tuple(float(x) for x in bm),
        scores=tuple(tuple(float(v) for v in row) for row in scores),
        fallen=tuple(tuple(bool(v) for v in row) for row in fallen),
        best=(float(km[i]), float(bm[j])),
        k=tuple(float(x) for x in k_base * km[i]),
        b=tuple(float(x) for x in b_base * bm[j]),
    )
