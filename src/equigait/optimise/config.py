"""What an optimisation run is: `OptimiseConfig`, its JSON form (a run directory's config.json),
and the seeding of its phases.

To add a setting: a field with a default (so older config.json files still describe their run:
`from_json` fills the default), and, if it is not a plain value, its case in `to_json`/`from_json`.
A setting added after runs were made is written only when it differs from its default
(`OMITTED_AT_DEFAULT`), so an older run folder's config.json still equals the config of the same
command (`rundir.RunDir.prepare` compares the JSON) and older readers can read newer runs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

from equigait import limits
from equigait.errors import InputError
from equigait.fitness import GaitFitnessConfig, SDFitnessConfig
from equigait.fitness.walk_checks import LIMITS as WALK_LIMITS
from equigait.ge import GEParams
from equigait.optimise.horse import HorseRef
from equigait.physics.mjx_backend import BACKENDS
from equigait.physics.sim_config import (
    CONES,
    DEFAULT_CONE,
    DEFAULT_FRICTION,
    LEGACY_CONE,
    MAX_FRICTION,
    SimConfig,
    start_overrides,
)

APPROACHES = ("sequential", "parallel", "hybrid")
OPTIMISERS = ("ge", "cmaes")
ADULT_AGE_DAYS = 10_000.0  # past every growth curve's maturity: the base model
TIMESTEP_S = 0.001  # every run's physics timestep (OptimiseConfig.timestep, why there)
LEGACY_TIMESTEP_S = 0.002  # the timestep of every run, herd and experiment made before the setting
# best distinct phenotypes of the last search re-checked over the validation cycles: near-best gaits
# differ in whether they stay up past the search's few cycles (of a 120-day run's 48 best, 4 walk 20
# cycles, at ranks 8, 13, 20 and 47, within 0.03 of the best fitness), so the 8 checked before
# 2026-12-19 could all fall
SELECTION_CANDIDATES = 24
LEGACY_SELECTION_CANDIDATES = 8  # what every run, herd and experiment made before the setting checked
# steps the s-d range sweep may grow its grid past each edge its best double sits on (sweep.py, why
# there): 4 of the shipped box's 8 k steps reach x2.37 above it, omega*dt still about 0.45 at 1 ms
SWEEP_EXTEND_STEPS = 4
# settings left out of config.json at the value every run had before the setting existed (its
# default then; added after run folders existed: see above), and read back as that value when absent
OMITTED_AT_DEFAULT = {
    "backend": "mujoco",
    "selection_candidates": LEGACY_SELECTION_CANDIDATES,
    "sweep_extend_steps": 0,
    "selection_walk_checks": False,
    "selection_push_n": 300.0,
    "selection_timesteps": (0.001, 0.0005),
    "selection_start_ramps": (),
    "selection_start_same_walk": False,
    "score_frictions": (),
    "score_start_ramps": (),
    "timestep": LEGACY_TIMESTEP_S,
    "cone": LEGACY_CONE,
}
# the same for the gait fitness's settings added after run folders existed (config.json's
# `gait_fitness`): the hind-load term came on 2026-12-23, off by default at first (on since the base
# gait was calibrated with it); a run made before it had no such term, and one with it off writes none
GAIT_FITNESS_OMITTED_AT_DEFAULT: Mapping[str, Any] = {"w_hind_load": 0.0, "hind_load_n_per_kg": 4.7}
# the final selection's other starts (OptimiseConfig, why there): the walk checks' start checks' ramps
SELECTION_START_RAMPS = (WALK_LIMITS["quick_start_ramp_cycles"], WALK_LIMITS["slow_start_ramp_cycles"])
SELECTION_KICK_CYCLE = 2.0  # the cycle at whose start the final selection's kicks and pushes act
# default cycles of the final selection's runs and of the recorded walk: the walk checks' 20-cycle
# replay, since an open-loop walk that stands 10 cycles can roll over at 14 (a 120-day run, 1 ms)
VALIDATION_CYCLES = 20.0
LEGACY_VALIDATION_CYCLES = 10.0  # the default before 2026-12-19: what a manifest without the key ran


@dataclass(frozen=True)
class OptimiseConfig:
    age_days: float
    params: GEParams
    approach: str = "sequential"
    optimiser: str = "ge"
    seed: int = 1
    cycles: float = 4.0
    validation_cycles: float = VALIDATION_CYCLES
    conformation: tuple[tuple[str, float], ...] = ()
    breed_file: str | None = None
    sweep_k_steps: int = 8
    sweep_b_steps: int = 4
    # The sweep grows its grid up to this many steps past each edge its best double sits on, so that
    # the best is the horse's optimum, not the box's (optimise/sweep.py); its k never past omega*dt 1
    # (the s-d search then ranges around it: the walk checks check omega*dt at the gains it chose).
    # Runs made before the setting swept the box alone (read back as 0).
    sweep_extend_steps: int = SWEEP_EXTEND_STEPS
    gait_fitness: GaitFitnessConfig = field(default_factory=GaitFitnessConfig)
    sd_fitness: SDFitnessConfig = field(default_factory=SDFitnessConfig)
    base_gait_file: str | None = None
    base_range_file: str | None = None
    # Every search starts from the grammar's centre (the base gait, the swept s-d values): GE puts
    # it in generation 0 as one individual, CMA-ES evaluates it as the first candidate of its first
    # generation, so a search can only improve on where it starts. GEVA has no seeding (PonyGE2 has
    # seed individuals); switch off for GEVA's pure RampedFullGrow start.
    seed_individual: bool = True
    # Final selection: a candidate should also walk the validation cycles at this floor friction,
    # after lateral kicks of +-this velocity and pushes of +-this force (0.2 s) at cycle 2
    # (walking-notes: optimising the worst of a nominal and two kicked rollouts raised push
    # tolerance from 100 N to 500 N), and walk the same walk at each of these finer timesteps (same
    # footfall order, speed within 5 %, duty factors within 0.03: the walk checks' timestep test).
    # These are the walk checks' own conditions, [ESTIMATE]s; 0 (or no timesteps) switches a
    # condition off.
    selection_friction: float = 0.6
    selection_kick_mps: float = 0.1
    selection_push_n: float = 300.0
    selection_timesteps: tuple[float, ...] = (0.001, 0.0005)
    # ... and walk the validation cycles started from standing with its targets ramped in over each of
    # these many cycles instead of the searches' SimConfig.ramp_cycles (0.5): every search scores a
    # walk from one start, and a start 0.1-0.5 cycle quicker or slower fells about a quarter of the
    # walks it selected (bench/results/floor_switch_2026-12-24.md). The walk checks' extra start
    # checks use the same ramps. Runs made before the setting had none (read back as ()).
    selection_start_ramps: tuple[float, ...] = SELECTION_START_RAMPS
    # ... and pass such a start when it walks the same walk as its nominal validation run (footfall
    # order, speed within the walk checks' 10 %: what their start checks ask), not only when it stands:
    # a third of the starts that stand settle into another, slower walk. The starts then rank after
    # the other conditions and the walk checks (selection.py: the walk checks count their start
    # checks apart too). Runs made before the setting asked only that it stand and counted it with
    # the rest (read back as False); written only where it matters (ramps).
    selection_start_same_walk: bool = True
    # How many of the best distinct phenotypes the final selection re-checks (SELECTION_CANDIDATES,
    # why 24 there). Part of the run's identity: a run resumed after the default changed still
    # selects from the candidates it began with.
    selection_candidates: int = SELECTION_CANDIDATES
    # The final selection also counts, per candidate, the walk checks its nominal validation run
    # passes (fitness.walk_checks.nominal_passes: footfall, duty band, Froude speed, touchdowns,
    # planted stance, slip, drift, crab, fore load, cost of transport) with the harder conditions
    # it walks, so it keeps the candidate that passes the most of the walk checks' list; the
    # search's fitness trades these against each other, the checks are pass/fail. Runs made
    # before the setting counted the harder conditions only (read back as False).
    selection_walk_checks: bool = True
    # The physics engine of every simulation of the run: "mujoco" (C MuJoCo) or "mjx" (MuJoCo MJX,
    # for accelerators). Part of the run's identity: the engines agree on fall flags and to a few
    # per cent on speed, not bit for bit, so a run is resumed only on the engine that began it.
    backend: str = "mujoco"
    # Given: the searches score every candidate on a floor of each of these frictions, the worst run
    # counting, in place of the nominal floor (evaluate.PhenotypeFitness.score_frictions), and the
    # final selection checks each as a harder condition: a walk should need neither sliding hooves
    # (it falls on a grippier floor) nor more grip than a field gives. Empty: the nominal floor only.
    score_frictions: tuple[float, ...] = ()
    # Given: the searches score every candidate from each of these starts from standing too (targets
    # ramped in over so many cycles, in place of SimConfig.ramp_cycles' 0.5; list 0.5 to score it),
    # the worst run counting (evaluate.PhenotypeFitness.score_start_ramps), and the final selection
    # checks each as a harder condition. Empty: the searches' one start (every run before the setting).
    score_start_ramps: tuple[float, ...] = ()
    # The physics timestep of every simulation of the run (searches, sweep, final selection, the
    # recorded walk). 1 ms, measured (bench/results/timestep_2026-12-19.md): at 2 ms the gait fitness
    # ranks perturbed gaits unlike a 0.5 ms reference (Spearman 0.66-0.82 for models II, I and the
    # adult; the walks issue asks >= 0.9), at 1 ms 0.90-0.92; and the fore hooves' drag at lift-off
    # shows only at 1 ms and below (bench/slip_profile.py), so 2 ms searches found walks that slide
    # or fall once integrated finely. It costs about twice the physics. The final selection's
    # timestep checks use only its timesteps finer than this one.
    timestep: float = TIMESTEP_S
    # MuJoCo's friction cone of every simulation of the run (physics/sim_config.py: pyramidal, the
    # square inside Coulomb's circle, or elliptic, the circle). A search starts from a calibration,
    # so the calibration must have been made on the same cone (Pipeline checks it).
    cone: str = DEFAULT_CONE

    def __post_init__(self) -> None:
        if self.approach not in APPROACHES:
            raise InputError(f"--approach: expected one of {', '.join(APPROACHES)}, got {self.approach!r}")
        if self.optimiser not in OPTIMISERS:
            raise InputError(f"--optimiser: expected one of {', '.join(OPTIMISERS)}, got {self.optimiser!r}")
        if self.selection_kick_mps > 0 and not self.validation_cycles > SELECTION_KICK_CYCLE:
            raise InputError(
                f"expected more than {SELECTION_KICK_CYCLE:g} cycles (the final selection kicks the horse at "
                f"cycle {SELECTION_KICK_CYCLE:g}), got {self.validation_cycles:g}",
                source="--validation-cycles",
            )
        if self.backend not in BACKENDS:
            raise InputError(f"--backend: expected one of {', '.join(BACKENDS)}, got {self.backend!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"--seed: expected a whole number >= 0, got {self.seed!r}")
        check_score_frictions(self.score_frictions, field="--score-frictions")
        check_start_ramps(self.score_start_ramps, self.cycles, field="--score-start-ramps", within="search")
        limits.check_timestep(self.timestep, field="--timestep")
        if self.cone not in CONES:
            raise InputError(f"--cone: expected one of {', '.join(CONES)}, got {self.cone!r}")
        limits.check_count(
            self.selection_candidates, 1, limits.MAX_SELECTION_CANDIDATES, field="--selection-candidates"
        )
        limits.check_count(self.sweep_extend_steps, 0, limits.MAX_SWEEP_EXTEND_STEPS, field="--sweep-extend")
        if not isinstance(self.selection_start_same_walk, bool):
            raise InputError(
                f"expected true or false, got {self.selection_start_same_walk!r}",
                source="--selection-start-same-walk",
            )
        if not isinstance(self.selection_walk_checks, bool):
            raise InputError(
                f"expected true or false, got {self.selection_walk_checks!r}",
                source="--selection-walk-checks",
            )
        for dt in self.selection_timesteps:
            limits.check_timestep(dt, field="selection_timesteps")
        check_start_ramps(self.selection_start_ramps, self.validation_cycles, field="--selection-start-ramps")

    def finer_timesteps(self) -> tuple[float, ...]:
        """The final selection's timesteps finer than the run's own: the same walk is asked of each."""
        return tuple(dt for dt in self.selection_timesteps if dt < self.timestep)

    def selection_conditions(self) -> list[dict[str, Any]]:
        """The harder conditions a final candidate must also walk (SimConfig overrides)."""
        conds: list[dict[str, Any]] = []
        if self.selection_friction > 0:
            conds.append({"friction": float(self.selection_friction)})
        for mu in self.score_frictions:  # the floors the searches scored on, each checked once
            if mu != DEFAULT_FRICTION and {"friction": mu} not in conds:
                conds.append({"friction": float(mu)})
        if self.selection_kick_mps > 0:
            conds += [
                {"kick_mps": v, "kick_cycle": SELECTION_KICK_CYCLE}
                for v in (float(self.selection_kick_mps), -float(self.selection_kick_mps))
            ]
        if self.selection_push_n > 0:
            conds += [
                {"push_n": v, "push_cycle": SELECTION_KICK_CYCLE}
                for v in (float(self.selection_push_n), -float(self.selection_push_n))
            ]
        # another start from standing, measured as the walk checks' start checks measure it
        conds += [
            start_overrides(ramp) for ramp in other_starts(self.selection_start_ramps, self.score_start_ramps)
        ]
        return conds

    @property
    def horse(self) -> HorseRef:
        return HorseRef(float(self.age_days), self.conformation, self.breed_file)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["params"] = asdict(self.params)
        d["conformation"] = dict(self.conformation)
        d["gait_fitness"] = without_defaults(d["gait_fitness"], GAIT_FITNESS_OMITTED_AT_DEFAULT)
        if not other_starts(self.selection_start_ramps, self.score_start_ramps):
            d.pop("selection_start_same_walk")  # no other start: the rule for one changes nothing
        return without_defaults(d)

    @classmethod
    def from_json(cls, d: Mapping[str, Any], *, source: str = "config.json") -> OptimiseConfig:
        """The inverse of `to_json` (a run directory's config.json)."""
        from equigait.ge import params_from_mapping

        known = {f.name for f in fields(cls)}
        extra = sorted(set(d) - known)
        if extra:
            raise InputError(f"unknown setting {extra[0]!r}", source=source)
        try:
            kw = dict(d)
            kw["params"] = params_from_mapping(dict(d["params"]), f"{source} params")
            kw["conformation"] = tuple(sorted(dict(d["conformation"]).items()))
            gait_kw: dict[str, Any] = {
                k: tuple(v) if isinstance(v, list) else v for k, v in d["gait_fitness"].items()
            }
            for key, value in GAIT_FITNESS_OMITTED_AT_DEFAULT.items():  # left out: the value it had then
                gait_kw.setdefault(key, value)
            kw["gait_fitness"] = GaitFitnessConfig(**gait_kw)
            kw["sd_fitness"] = SDFitnessConfig(**dict(d["sd_fitness"]))
            for key in (
                "selection_timesteps",
                "selection_start_ramps",
                "score_frictions",
                "score_start_ramps",
            ):
                if key in d:
                    kw[key] = tuple(float(x) for x in d[key])
            if not other_starts(kw.get("selection_start_ramps", ()), kw.get("score_start_ramps", ())):
                kw.setdefault("selection_start_same_walk", True)  # left out as it changes nothing
            for key, value in OMITTED_AT_DEFAULT.items():  # left out: the value it had then
                kw.setdefault(key, value)
            return cls(**kw)
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise InputError(
                f"is not a run configuration ({type(exc).__name__}: {exc})", source=source
            ) from None


def other_starts(selection_ramps: Sequence[float], score_ramps: Sequence[float]) -> list[float]:
    """The final selection's other starts: its own ramps, then the searches' scored starts other
    than the searches' own (SimConfig.ramp_cycles), each once."""
    ramps = list(selection_ramps)
    return ramps + [r for r in score_ramps if r != SimConfig.ramp_cycles and r not in ramps]


def check_start_ramps(
    ramps: tuple[float, ...], cycles: float, *, field: str, within: str = "validation"
) -> None:
    """Other starts from standing (OptimiseConfig.selection_start_ramps and score_start_ramps, and a
    herd's or an experiment's for every run): floats from 0 with the measured start (ramp + 0.5)
    inside the `within` run's `cycles`, at most 4 of them."""
    for ramp in ramps:
        if not (isinstance(ramp, float) and ramp >= 0.0 and ramp + 0.5 < cycles):
            raise InputError(
                f"expected ramps of 0 to {cycles - 0.5:g} cycles (the start measured from "
                f"ramp + 0.5 within the {within} cycles), got {ramp!r}",
                source=field,
            )
    if len(ramps) > 4:
        raise InputError(f"expected at most 4 ramps, got {len(ramps)}", source=field)


def check_score_frictions(frictions: tuple[float, ...], *, field: str) -> None:
    """The floors a search scores on (OptimiseConfig.score_frictions, and a herd's for every horse):
    floats in (0, MAX_FRICTION], at most limits.MAX_SCORE_FRICTIONS of them."""
    for mu in frictions:
        if not (isinstance(mu, float) and 0.0 < mu <= MAX_FRICTION):
            raise InputError(
                f"expected friction coefficients in (0, {MAX_FRICTION:g}], got {mu!r}", source=field
            )
    if len(frictions) > limits.MAX_SCORE_FRICTIONS:
        raise InputError(
            f"expected at most {limits.MAX_SCORE_FRICTIONS} frictions, got {len(frictions)}", source=field
        )


def without_defaults(
    doc: Mapping[str, Any], omitted: Mapping[str, Any] = OMITTED_AT_DEFAULT
) -> dict[str, Any]:
    """A config.json document without the `omitted` settings that are at their default (how
    `to_json` writes it; also applied to a file read back, which may spell a default out). Another
    document (an experiment's manifest.json) passes its own late-added settings as `omitted`."""
    return {k: v for k, v in doc.items() if not (k in omitted and v == omitted[k])}


def phase_seed(seed: int, index: int) -> int:
    """Independent seed of phase `index` of a run (numpy SeedSequence([seed, index]), so phases draw
    independent streams); below 2**31 so every optimiser (pycma) takes it."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1, np.uint32)[0]) % (2**31 - 1)


def phase_plan(approach: str, generations: int) -> list[tuple[str, str, int]]:
    """(phase name, mode, generations) in order.

    sequential: s-d search (base gait; gait fitness + s-d component, as Section 6.1), then gait
                search (best s-d, gait fitness)
    parallel:   one search on the combined grammar (gait fitness + s-d fitness)
    hybrid:     s-d, gait, s-d, gait phases of half the generations each, every phase re-centred on
                the best so far (the paper's proposed future work)
    """
    if approach == "sequential":
        return [("sd", "sd", generations), ("gait", "gait", generations)]
    if approach == "parallel":
        return [("combined", "combined", generations)]
    half = max(1, generations // 2)
    return [("sd_1", "sd", half), ("gait_1", "gait", half), ("sd_2", "sd", half), ("gait_2", "gait", half)]
