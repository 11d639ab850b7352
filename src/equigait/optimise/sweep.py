"""The rapid s-d range sweep (paper Section 5.2).

Every joint gets the same double (k, b) of multipliers of the horse's OWN mass-scaled default
gains (physics.model.default_gains: kp = c_j m g h, so a multiplier means the same stiffness
relative to body weight at every age); the doubles form an even grid over the base range. Each
double runs the base-model gait once, the grid's doubles in one batch, scored by the gait fitness (with its
credible-walk terms) plus the s-d fitness, as paper Section 6.1 scores s-d values. Tracking alone
always prefers the stiffest double (position playback: it sat on the box's top k edge at most ages);
the gait terms give the sweep an interior optimum. The best double (lowest score, fallen and
diverged ones last) sets the centre of the s-d grammar's ranges; `on_edge` says when it sits on the
box's edge, which a credible calibration must avoid.

An optimum on the edge may be the box's, not the horse's: a young horse's best sat on the shipped
box's top k (x1.83 at 120 d). So a sweep given `extend_steps` grows its grid one step past the edge
the best double sits on (a row of k or a column of b, each new double simulated; the old ones keep
their scores, a candidate's metrics being the same bits in any batch) until the best is interior or
that side has grown `extend_steps` steps. A step is the grid's own (even, or geometric); below the
box, where an even step would reach zero, the multiplier halves. Above, k stops where a joint's
spring would pass `k_limit` (omega*dt <= 1 at the run's timestep: physics.stability). Where it can
grow no more, the best stays on the edge and `on_edge` says so.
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
        """The chosen double is on the k or b edge of the swept grid (the box and any rows it grew)."""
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


def _grown(values: np.ndarray, low: bool, geometric: bool, limit: float) -> float | None:
    """The multiplier one grid step past the low or high end of `values`, None where there is none
    (a one-value axis, or past `limit` above the box)."""
    if len(values) < 2:
        return None
    if low:
        step = values[0] / values[1] * values[0] if geometric else values[0] - (values[1] - values[0])
        return float(step if step > 0 else values[0] / 2.0)
    up = values[-1] / values[-2] * values[-1] if geometric else values[-1] + (values[-1] - values[-2])
    return float(up) if up <= limit else None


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
    extend_steps: int = 0,
    k_limit: float = float("inf"),
) -> SweepResult:
    """`base_kp`/`base_kv`: the horse's own per-joint default gains that the multipliers scale.
    Even increments (the paper's), or geometric ones for the wide calibration sweep. `extend_steps`:
    the most steps the grid grows past each edge the best double sits on (module docstring);
    `k_limit`: the largest k multiplier it may grow to."""
    space = np.geomspace if geometric else np.linspace
    km = space(*base_range.k_multiplier, k_steps)
    bm = space(*base_range.b_multiplier, b_steps)
    k_base, b_base = joint_gains_to_channels(base_kp, base_kv)
    scores: dict[tuple[float, float], float] = {}
    fallen: dict[tuple[float, float], bool] = {}

    def run(doubles: list[tuple[float, float]]) -> None:
        cands = [Candidate(gait, k_base * a, b_base * c) for a, c in doubles]
        metrics = evaluator.simulate(cands).metrics
        s = gait_fitness(metrics, evaluator.gait_config, cycles=evaluator.measured_cycles) + sd_fitness(
            metrics, sd_config or evaluator.sd_config
        )
        down = np.asarray(metrics.fallen) | np.asarray(metrics.diverged)
        for n, d in enumerate(doubles):
            scores[d], fallen[d] = float(s[n]), bool(down[n])

    run([(float(a), float(c)) for a in km for c in bm])
    grown = {(axis, low): 0 for axis in "kb" for low in (True, False)}  # steps grown per side
    while True:
        grid = np.array([[scores[(float(a), float(c))] for c in bm] for a in km])
        i, j = np.unravel_index(int(np.argmin(grid)), grid.shape)
        new: dict[str, np.ndarray] = {}  # an axis's grown values (the best sits on one end at a time)
        for axis, index, values, limit in (("k", i, km, k_limit), ("b", j, bm, float("inf"))):
            for low, at_edge in ((True, index == 0), (False, index == len(values) - 1)):
                if (
                    at_edge
                    and grown[axis, low] < extend_steps
                    and (v := _grown(values, low, geometric, limit)) is not None
                ):
                    grown[axis, low] += 1
                    new[axis] = np.r_[v, values] if low else np.r_[values, v]
        if not new:
            break
        km, bm = new.get("k", km), new.get("b", bm)
        run([(float(a), float(c)) for a in km for c in bm if (float(a), float(c)) not in scores])
    return SweepResult(
        k_multipliers=tuple(float(x) for x in km),
        b_multipliers=tuple(float(x) for x in bm),
        scores=tuple(tuple(scores[(float(a), float(c))] for c in bm) for a in km),
        fallen=tuple(tuple(fallen[(float(a), float(c))] for c in bm) for a in km),
        best=(float(km[i]), float(bm[j])),
        k=tuple(float(x) for x in k_base * km[i]),
        b=tuple(float(x) for x in b_base * bm[j]),
    )
