"""Gait fitness (paper §5.1): weighted errors from the dynamic-similarity prediction; lower is better.

    score = w_distance  * |d - d*| / d*              d* = v(Fr, h) * cycles * period
          + w_stride    * |lambda/h - 2.3 Fr^0.3| / (2.3 Fr^0.3)
          + w_duty      * mean over hooves |beta_i - beta*| / beta*
          + w_energy    * COT / reference_cot         always > 0 for a moving horse: no zero score
          + w_footfall  * mean over hooves circular |phase_i - target_i| / 0.5
          + w_support   * (1 - fraction of time on >= 2 hooves)
          + w_planted   * mean over hooves max(0, planted* - planted_i) / planted*
          + w_slip      * mean over hooves slip_i / slip_scale_m
          + w_touchdown * mean over hooves |touchdowns_i - 1|
          + w_load      * max(0, fore peak load - load*) / load*
          + w_hind_load * max(0, hind peak load - hind_load*) / hind_load*
          + w_straight  * (|lateral drift per 10 cycles| / drift_scale_m + |crab| / crab_scale_deg) / 2

Every component is capped at `error_cap`; NaN (nothing measured) counts as the cap. Fallen and
diverged candidates score above every walker (see `failure`).

Defaults, all [ESTIMATE]s (the paper gives no weights):
- w_distance = w_stride = 1: two of the paper's three kinematic components, relative errors (10 %
  off on one costs 0.1).
- w_duty 5, duty_factor 0.62: the third, five times as heavy, towards the warmblood walk's stance
  fraction (data/walk_curves.md, from equine-data.md Gaps item 4, [ESTIMATE]) rather than
  the Froude table's 0.65 (LOW confidence); `duty_factor = "froude"` in a fitness file restores the
  table's value. Weighted 1 (the paper's equal weights, the default until 2026-12-23) every
  optimised walk kept its fore hooves down 0.53-0.54 of the cycle, under the walk checks' 0.55: the
  fore pair's double support (~0.04 cycle) was all the optimiser bought. Weighted 5, the ten
  must-show runs pass 178 of 200 walk checks against 175, and walk 0.004-0.09 m/s slower (8 of 10)
  (bench/results/duty_weight_2026-12-23.md). A run folder made before keeps the weight and the
  target it recorded (config.json holds both).
- w_energy 0.1, reference_cot 0.137: the dimensionless COT (energy / (m g d)) of Heglund et al.
  1982 total mechanical power, 2.15 W/kg at 1.6 m/s (equine-data.md §5.2, [DERIVED]). Simulated
  servos count |tau qdot| and reach ~5x that (walking-notes: COT 0.63 -> 0.46 here), so energy
  steers between gaits of similar kinematic error without swamping it.
- w_footfall 1: the walk's lateral sequence (LH, LF, RH, RF a quarter cycle apart). The open-loop
  gait commands the limb phases, but the touchdowns follow the curves: a calibration run without
  this term evolved an adult gait that touched down LH, RF, RH, LF (a diagonal sequence) while
  scoring well on the three kinematic terms. Weighted like them, a half-cycle error costs 1.
- w_support 0.5: walking-notes found bouncing gaits that pass the duty-factor band; time on fewer
  than 2 hooves costs up to 0.5.
- error_cap 10 (1000 % error): large enough never to bind for a gait that walks at all.

Credible-walk terms (the kinematic terms above are met by gaits whose hooves skate, bounce and
drift; definitions of each measure in physics/walk_metrics.py). Defaults [ESTIMATE]s, chosen so a
gait that misses a credibility check by its own margin costs about as much as a 10-30 % kinematic
error, which the optimiser then trades against them:
- w_planted 3, planted_duty 0.53: a hoof should be loaded and still for more than half the cycle
  (a walking horse's stance is 0.6-0.65 of it and its hoof stays put after touchdown); the target
  sits 0.03 over the walk checks' 0.50 so that a search keeps a margin. Until 2026-12-24 the term
  asked for the check's own 0.50 at weight 1: a walk planted 0.49 cost 0.02, a tenth of what 2 %
  more speed bought back, and searches settled on the limit. A hoof's duty factor is never below
  its planted duty, so the margin lifts the duty factor too: the ten must-show walks pass 182 of
  200 walk checks against 178 (the duty band at 4 of 10 against 2; the pushes at all ten), at
  19-27 % below the Froude speed against 18-25 % (bench/results/stance_margin_2026-12-24.md §4).
- w_slip 1 (0.5 until 2026-12-24), slip_scale_m 0.03: 3 cm of sliding per stance costs 1 (real
  hooves slide a few mm to a few cm at touchdown on firm ground, walking-notes.md).
  A run folder made before keeps the weights and the target it recorded (config.json holds them).
- w_touchdown 0.5: one extra touchdown per cycle on every hoof costs 0.5.
- w_load 0.5, load_n_per_kg 7.1: forelimb peak vertical force at the walk, Bobbert et al. 2007
  (equine-data.md, H confidence); only loads above it cost.
- w_hind_load 0.5, hind_load_n_per_kg 4.7: the hindlimb's peak, same source (H). Default walks
  from the base gait calibrated without it landed the hind at 9.2 N/kg (adult and 700 d, 1 ms; fore
  7.2-7.3), ~2.3x its mean stance load: an impact. The shipped base gait was calibrated with it on
  (data/base_gait.toml); its Table-1 runs land the hind at 5.0-5.25 N/kg and pass 175 of the 200
  walk checks, against 177 of the calibration before, which failed the hind check everywhere
  (bench/results/hind_load_2026-12-23.md). A run folder made before the term reads back with it
  off (optimise/config.py, GAIT_FITNESS_OMITTED_AT_DEFAULT).
- w_straight 0.5, drift_scale_m 0.15 (per 10 cycles), crab_scale_deg 2: half the walk checks'
  limits (0.3 m per 20 cycles, 2 deg) cost 0.25 each.
- energy now counts joint by joint (physics/walk_metrics.py), so reference_cot 0.137 is compared
  with a figure that cannot cancel one joint's work against another's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

from equigait.anatomy.names import HOOVES
from equigait.errors import InputError
from equigait.fitness.config_table import Rule, check_number, from_table
from equigait.fitness.failure import MAX_CAP, MAX_WEIGHT, apply_failures, capped, walking_bound
from equigait.fitness.froude import DEFAULT_FROUDE, predict
from equigait.physics.metrics_types import Metrics

REFERENCE_COT = 0.137  # see module docstring
FROUDE_DUTY = "froude"  # a fitness file's duty_factor for the Froude-table prediction (None here)
WALK_FOOTFALL = (0.25, 0.75, 0.0, 0.5)  # LF, RF, LH, RH touchdown phase relative to LH

_WEIGHT = Rule(high=MAX_WEIGHT)
_PHASE = Rule(high=1.0, high_open=True)
_RULES: Mapping[str, Rule] = {
    "froude": Rule(low_open=True, high=10.0),
    "w_distance": _WEIGHT,
    "w_stride": _WEIGHT,
    "w_duty": _WEIGHT,
    "w_energy": _WEIGHT,
    "w_footfall": _WEIGHT,
    "w_support": _WEIGHT,
    "reference_cot": Rule(low_open=True, high=1e6),
    "duty_factor": Rule(low_open=True, high=1.0, high_open=True, optional=True),
    "error_cap": Rule(low_open=True, high=MAX_CAP),
    "w_planted": _WEIGHT,
    "w_slip": _WEIGHT,
    "w_touchdown": _WEIGHT,
    "w_load": _WEIGHT,
    "w_hind_load": _WEIGHT,
    "w_straight": _WEIGHT,
    "planted_duty": Rule(low_open=True, high=1.0),
    "slip_scale_m": Rule(low_open=True, high=10.0),
    "load_n_per_kg": Rule(low_open=True, high=1e3),
    "hind_load_n_per_kg": Rule(low_open=True, high=1e3),
    "drift_scale_m": Rule(low_open=True, high=1e3),
    "crab_scale_deg": Rule(low_open=True, high=180.0),
}
_WEIGHTS = (
    "w_distance",
    "w_stride",
    "w_duty",
    "w_energy",
    "w_footfall",
    "w_support",
    "w_planted",
    "w_slip",
    "w_touchdown",
    "w_load",
    "w_straight",
    "w_hind_load",
)


@dataclass(frozen=True)
class GaitFitnessConfig:
    froude: float = DEFAULT_FROUDE
    w_distance: float = 1.0
    w_stride: float = 1.0
    w_duty: float = 5.0
    w_energy: float = 0.1
    w_footfall: float = 1.0
    w_support: float = 0.5
    reference_cot: float = REFERENCE_COT
    duty_factor: float | None = 0.62  # None ("froude" in a file): the Froude-table prediction
    error_cap: float = 10.0
    footfall_phases: tuple[float, ...] = field(default=WALK_FOOTFALL)  # order HOOVES
    w_planted: float = 3.0
    w_slip: float = 1.0
    w_touchdown: float = 0.5
    w_load: float = 0.5
    w_straight: float = 0.5
    planted_duty: float = 0.53
    slip_scale_m: float = 0.03
    load_n_per_kg: float = 7.1
    drift_scale_m: float = 0.15
    crab_scale_deg: float = 2.0
    w_hind_load: float = 0.5
    hind_load_n_per_kg: float = 4.7

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "footfall_phases":
                if not (isinstance(value, tuple) and len(value) == len(HOOVES)):
                    raise InputError(
                        f"footfall_phases: expected 4 phases (order {', '.join(HOOVES)}), got {value!r}"
                    )
                for h, v in zip(HOOVES, value, strict=True):
                    check_number(v, _PHASE, f"footfall_phases.{h}", "GaitFitnessConfig")
            elif not (value is None and _RULES[f.name].optional):
                check_number(value, _RULES[f.name], f.name, "GaitFitnessConfig")

    @property
    def walking_bound(self) -> float:
        """No walking candidate scores above this; every fallen one scores above it + 1."""
        return walking_bound(tuple(getattr(self, w) for w in _WEIGHTS), self.error_cap)

    @classmethod
    def from_table(
        cls, table: Mapping[str, Any], *, source: str, prefix: str = "", recorded: bool = False
    ) -> GaitFitnessConfig:
        """From a TOML table, e.g. `[fitness.gait]`; `footfall_phases` is a table {LF = 0.25, ...}.

        `recorded`: a table `to_table` wrote, where a missing duty_factor is None (the Froude table),
        not the default a user's file gets."""
        if recorded and isinstance(table, Mapping) and "duty_factor" not in table:
            table = {**table, "duty_factor": FROUDE_DUTY}
        return from_table(
            cls,
            table,
            _RULES,
            source=source,
            prefix=prefix,
            special={"footfall_phases": _footfall, "duty_factor": _duty_target},
        )

    def to_table(self) -> dict[str, Any]:
        # duty_factor None (the Froude table) is left out, as before 2026-12-23, so that the fitness a
        # herd or an experiment recorded then reads back the same (`from_table(recorded=True)`)
        out = {k: v for k, v in asdict(self).items() if v is not None}
        out["footfall_phases"] = dict(zip(HOOVES, self.footfall_phases, strict=True))
        return out


def _duty_target(value: Any, key: str, source: str) -> float | None:
    if value == FROUDE_DUTY:
        return None
    if isinstance(value, str):
        raise InputError(
            f'{key}: expected {_RULES["duty_factor"].describe()} or "{FROUDE_DUTY}", got {value!r}',
            source=source,
        )
    return check_number(value, _RULES["duty_factor"], key, source)


def _footfall(value: Any, key: str, source: str) -> tuple[float, ...]:
    if not isinstance(value, Mapping) or set(value) != set(HOOVES):
        raise InputError(
            f"{key}: expected a table with keys {', '.join(HOOVES)}, got {value!r}", source=source
        )
    return tuple(check_number(value[h], _PHASE, f"{key}.{h}", source) for h in HOOVES)


def gait_fitness_terms(metrics: Metrics, config: GaitFitnessConfig, *, cycles: int) -> dict[str, np.ndarray]:
    """Each weighted, capped component, shape (B,), before the fallen/diverged rule."""
    if isinstance(cycles, bool) or not isinstance(cycles, int | np.integer) or cycles < 1:
        raise InputError(f"cycles: expected a whole number >= 1, got {cycles!r}")
    cap = config.error_cap
    pred = predict(metrics.hip_height_m, config.froude)
    duty_target = pred.duty_factor if config.duty_factor is None else config.duty_factor

    period = np.asarray(metrics.period_s, dtype=np.float64)
    # inf/NaN from odd inputs are expected here; `capped` turns them into the cap
    with np.errstate(all="ignore"):
        d_target = pred.speed_mps * cycles * period
        # a non-positive or missing period makes the distance target meaningless: full error
        d_err = np.where(d_target > 0, np.abs(metrics.distance_m - d_target) / d_target, np.nan)
        stride_err = (
            np.abs(metrics.relative_stride_length - pred.relative_stride_length) / pred.relative_stride_length
        )
        duty_err = np.mean(capped(np.abs(metrics.duty_factors - duty_target) / duty_target, cap), axis=1)
        energy_err = np.asarray(metrics.cost_of_transport, dtype=np.float64) / config.reference_cot
        target_phase = np.asarray(config.footfall_phases, dtype=np.float64)
        circ = np.abs(np.mod(metrics.footfall_phases - target_phase + 0.5, 1.0) - 0.5) / 0.5
        footfall_err = np.mean(capped(circ, cap), axis=1)
        support_err = 1.0 - np.asarray(metrics.support_fraction, dtype=np.float64)
        planted = np.asarray(metrics.planted_duty_factors, dtype=np.float64)
        planted_err = np.mean(np.maximum(0.0, config.planted_duty - planted) / config.planted_duty, axis=1)
        slip_err = np.mean(capped(np.asarray(metrics.slip_per_stance_m) / config.slip_scale_m, cap), axis=1)
        td_err = np.mean(capped(np.abs(np.asarray(metrics.touchdowns_per_cycle) - 1.0), cap), axis=1)
        fore_load, hind_load = np.asarray(metrics.peak_hoof_load_n_per_kg, dtype=np.float64).T
        load_err = np.maximum(0.0, fore_load - config.load_n_per_kg) / config.load_n_per_kg
        hind_err = np.maximum(0.0, hind_load - config.hind_load_n_per_kg) / config.hind_load_n_per_kg
        straight_err = 0.5 * (
            capped(np.abs(np.asarray(metrics.lateral_drift_m)) / config.drift_scale_m, cap)
            + capped(np.abs(np.asarray(metrics.crab_angle_deg)) / config.crab_scale_deg, cap)
        )

    return {
        "distance": config.w_distance * capped(d_err, cap),
        "stride": config.w_stride * capped(stride_err, cap),
        "duty": config.w_duty * capped(duty_err, cap),
        "energy": config.w_energy * capped(energy_err, cap),
        "footfall": config.w_footfall * capped(footfall_err, cap),
        "support": config.w_support * capped(support_err, cap),
        "planted": config.w_planted * capped(planted_err, cap),
        "slip": config.w_slip * capped(slip_err, cap),
        "touchdown": config.w_touchdown * capped(td_err, cap),
        "load": config.w_load * capped(load_err, cap),
        "straight": config.w_straight * capped(straight_err, cap),
        "hind_load": config.w_hind_load * capped(hind_err, cap),
    }


def gait_fitness(metrics: Metrics, config: GaitFitnessConfig, *, cycles: int) -> np.ndarray:
    """Score of each candidate, float64 (B,), lower is better, never NaN."""
    terms = gait_fitness_terms(metrics, config, cycles=cycles)
    total = np.sum(np.stack(list(terms.values()), axis=0), axis=0)
    return apply_failures(total, metrics, config.walking_bound)
