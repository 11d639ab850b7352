"""The rapid s-d range sweep (paper Section 5.2).

Every joint gets the same double (k, b) of multipliers of the horse's OWN mass-scaled default
gains (physics.model.default_gains: kp = c_j m g h, so a multiplier means the same stiffness
relative to body weight at every age); the doubles form an even grid over the base range. Each
double runs the base-model gait once, all doubles in one batch, scored by the gait fitness (with its
credible-walk terms) plus the s-d fitness, as paper Section 6.1 scores s-d values. Tracking alone
always prefers the stiffest double (position playback: it sat on the box's top k edge at most ages);
the gait terms give the sweep an interior optimum. The best double (lowest score, fallen and
diverged ones last) sets the centre of the s-d grammar's ranges; `on_edge` says when it sits on the
box's edge, which a credible calibration must avoid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from equigait.fitness import SDFitnessConfig, gait_fitness, sd_fitness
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

    @property
    def on_edge(self) -> bool:
        """The chosen double is on the k or b edge of the swept box."""
        km, bm = self.k_multipliers, self.b_multipliers
        return self.best[0] in (km[0], km[-1]) or self.best[1] in (bm[0], bm[-1])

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
    """`base_kp`/`base_kv`: the horse's own per-joint default gains that the multipliers scale.
    Even increments (the paper's), or geometric ones for the wide calibration sweep."""
    space = np.geomspace if geometric else np.linspace
    km = space(*base_range.k_multiplier, k_steps)
    bm = space(*base_range.b_multiplier, b_steps)
    k_base, b_base = joint_gains_to_channels(base_kp, base_kv)
    cands = [Candidate(gait, k_base * a, b_base * c) for a in km for c in bm]
    metrics = evaluator.simulate(cands).metrics
    scores = (
        gait_fitness(metrics, evaluator.gait_config, cycles=evaluator.measured_cycles)
        + sd_fitness(metrics, sd_config or evaluator.sd_config)
    ).reshape(k_steps, b_steps)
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
