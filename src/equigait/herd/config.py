"""A herd's configuration: everything its horses depend on, checked before any simulation.

The configuration is stored as `herd_config.json` in the herd folder; a rerun with the same
configuration continues the herd, another configuration on the same folder is an InputError.
How the herd is run (executor, workers, cluster address) is not part of it: results do not depend
on it. The physics engine (`backend`) is: C MuJoCo and MJX agree on a walk, not bit for bit.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from equigait import limits
from equigait.anatomy import load_growth
from equigait.errors import InputError
from equigait.export.bundle import DEFAULT_FORMATS, parse_formats
from equigait.fitness.config_file import FitnessConfigs
from equigait.herd.budget import budget_params
from equigait.herd.sample import HorseDraw, sample_herd
from equigait.herd.variation import Spread, variation_json
from equigait.io import read_json_object, write_json
from equigait.optimise.config import (
    ADULT_AGE_DAYS,
    LEGACY_SELECTION_CANDIDATES,
    LEGACY_TIMESTEP_S,
    SELECTION_CANDIDATES,
    SELECTION_START_RAMPS,
    SWEEP_EXTEND_STEPS,
    TIMESTEP_S,
    VALIDATION_CYCLES,
    OptimiseConfig,
    check_score_frictions,
    check_start_ramps,
    other_starts,
)
from equigait.physics.mjx_backend import BACKENDS
from equigait.physics.sim_config import CONES, DEFAULT_CONE, LEGACY_CONE

CONFIG_FILE = "herd_config.json"
DEFAULT_AGES = (120.0, 2000.0)
MAX_AGE_DAYS = ADULT_AGE_DAYS  # past every growth curve's maturity: older horses are all the base model


@dataclass(frozen=True)
class HerdConfig:
    count: int
    ages: tuple[float, float]
    variation: Mapping[str, Spread] = field(default_factory=dict)
    seed: int = 7
    budget: str = "quick"
    cycles: float = 4.0
    validation_cycles: float = VALIDATION_CYCLES
    selection_candidates: int = SELECTION_CANDIDATES  # every horse's final selection (OptimiseConfig)
    selection_walk_checks: bool = True  # likewise
    selection_start_ramps: tuple[float, ...] = SELECTION_START_RAMPS  # likewise
    selection_start_same_walk: bool = True  # likewise
    sweep: tuple[int, int] = (8, 4)
    sweep_extend_steps: int = SWEEP_EXTEND_STEPS  # every horse's sweep (OptimiseConfig)
    formats: tuple[str, ...] = DEFAULT_FORMATS
    breed_file: str | None = None  # growth-curve TOML (absolute path), None: the shipped curves
    # (s-d base range file, base gait file) of a user calibration (absolute paths), None: the shipped one
    calibration: tuple[str, str] | None = None
    fitness: FitnessConfigs | None = None  # `--fitness FILE`; None: the documented defaults
    backend: str = "mujoco"  # every horse's physics engine (OptimiseConfig.backend)
    timestep: float = TIMESTEP_S  # every horse's physics timestep (OptimiseConfig.timestep)
    score_frictions: tuple[float, ...] = ()  # floors every horse's search scores on (OptimiseConfig)
    score_start_ramps: tuple[float, ...] = ()  # starts every horse's search scores (OptimiseConfig)
    cone: str = DEFAULT_CONE  # every horse's friction cone (OptimiseConfig.cone)

    def __post_init__(self) -> None:
        check_herd(self)

    def horses(self) -> tuple[HorseDraw, ...]:
        return sample_herd(self.count, self.ages, self.variation, self.seed)

    def optimise_config(self, horse: HorseDraw) -> OptimiseConfig:
        return OptimiseConfig(
            age_days=horse.age_days,
            params=budget_params(self.budget),
            approach="sequential",
            seed=horse.seed,
            cycles=self.cycles,
            validation_cycles=self.validation_cycles,
            selection_candidates=self.selection_candidates,
            selection_walk_checks=self.selection_walk_checks,
            selection_start_ramps=self.selection_start_ramps,
            selection_start_same_walk=self.selection_start_same_walk,
            conformation=horse.conformation,
            breed_file=self.breed_file,
            sweep_k_steps=self.sweep[0],
            sweep_b_steps=self.sweep[1],
            sweep_extend_steps=self.sweep_extend_steps,
            base_range_file=self.calibration[0] if self.calibration else None,
            base_gait_file=self.calibration[1] if self.calibration else None,
            gait_fitness=(self.fitness or FitnessConfigs()).gait,
            sd_fitness=(self.fitness or FitnessConfigs()).sd,
            backend=self.backend,
            timestep=self.timestep,
            score_frictions=self.score_frictions,
            score_start_ramps=self.score_start_ramps,
            cone=self.cone,
        )

    def to_json(self) -> dict[str, Any]:
        breed_digest = None
        if self.breed_file is not None:
            breed_digest = hashlib.sha256(Path(self.breed_file).read_bytes()).hexdigest()
        return {
            "count": self.count,
            "ages_days": list(self.ages),
            "variation": variation_json(self.variation),
            "seed": self.seed,
            "budget": self.budget,
            "cycles": self.cycles,
            "validation_cycles": self.validation_cycles,
            "sweep": list(self.sweep),
            # herds made before the option swept the box alone
            **({"sweep_extend_steps": self.sweep_extend_steps} if self.sweep_extend_steps else {}),
            "formats": list(self.formats),
            "breed_file": self.breed_file,
            "breed_file_sha256": breed_digest,
            # only when set: herds made before the option resume with the same herd_config.json
            **({"calibration": list(self.calibration)} if self.calibration else {}),
            **({"fitness": self.fitness.to_json()} if self.fitness is not None else {}),
            **({"backend": self.backend} if self.backend != "mujoco" else {}),
            # herds made before the option ran at 2 ms
            **({"timestep": self.timestep} if self.timestep != LEGACY_TIMESTEP_S else {}),
            # herds made before the option checked 8
            **(
                {"selection_candidates": self.selection_candidates}
                if self.selection_candidates != LEGACY_SELECTION_CANDIDATES
                else {}
            ),
            # herds made before the option did not count the walk checks
            **({"selection_walk_checks": True} if self.selection_walk_checks else {}),
            # herds made before the option started every walk one way only
            **(
                {"selection_start_ramps": list(self.selection_start_ramps)}
                if self.selection_start_ramps
                else {}
            ),
            # herds made before the option passed a start that stood (only with ramps does it matter)
            **(
                {"selection_start_same_walk": True}
                if self.selection_start_same_walk
                and other_starts(self.selection_start_ramps, self.score_start_ramps)
                else {}
            ),
            # only when set, as for the calibration
            **({"score_frictions": list(self.score_frictions)} if self.score_frictions else {}),
            **({"score_start_ramps": list(self.score_start_ramps)} if self.score_start_ramps else {}),
            # herds made before the option simulated the pyramidal cone
            **({"cone": self.cone} if self.cone != LEGACY_CONE else {}),
        }


def parse_ages(text: str | None, youngest: float) -> tuple[float, float]:
    """`LO:HI` or one age; None: DEFAULT_AGES with its lower end raised to the youngest supported age."""
    if text is None:
        return max(DEFAULT_AGES[0], youngest), max(DEFAULT_AGES[1], youngest)
    lo_text, sep, hi_text = text.partition(":")
    try:
        lo = float(lo_text)
        hi = float(hi_text) if sep else lo
    except ValueError:
        raise InputError(
            f"expected LOW:HIGH ages in days (e.g. 120:2000), got {text!r}", source="HerdConfig.ages"
        ) from None
    return lo, hi


def check_herd(cfg: HerdConfig) -> None:
    if (
        isinstance(cfg.count, bool)
        or not isinstance(cfg.count, int)
        or not 1 <= cfg.count <= limits.MAX_HORSES
    ):
        raise InputError(
            f"expected a whole number of horses in [1, {limits.MAX_HORSES}], got {cfg.count!r}",
            source="HerdConfig.count",
        )
    if isinstance(cfg.seed, bool) or not isinstance(cfg.seed, int) or cfg.seed < 0:
        raise InputError(f"expected a whole number >= 0, got {cfg.seed!r}", source="HerdConfig.seed")
    growth = load_growth(Path(cfg.breed_file) if cfg.breed_file else None)
    lo, hi = cfg.ages
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"ages must be finite numbers of days, got {lo:g}:{hi:g}", source="HerdConfig.ages")
    if lo > hi:
        raise InputError(
            f"the range {lo:g}:{hi:g} is inverted: expected LOW:HIGH with LOW <= HIGH",
            source="HerdConfig.ages",
        )
    if lo < growth.youngest_age_days or hi > MAX_AGE_DAYS:
        raise InputError(
            f"{lo:g}:{hi:g} d is outside the supported ages {growth.youngest_age_days:g}:{MAX_AGE_DAYS:g} d "
            f"(youngest from 'youngest_age_days' of {growth.source})",
            source="HerdConfig.ages",
        )
    top = limits.MAX_CYCLES
    if not (math.isfinite(cfg.cycles) and 2.0 <= cfg.cycles <= top):
        raise InputError(
            f"expected 2 to {top:g} gait cycles per evaluation, got {cfg.cycles:g}",
            source="HerdConfig.cycles",
        )
    if not (math.isfinite(cfg.validation_cycles) and 2.0 <= cfg.validation_cycles <= top):
        raise InputError(
            f"expected 2 to {top:g} validation cycles, got {cfg.validation_cycles:g}",
            source="HerdConfig.validation_cycles",
        )
    parse_formats(",".join(cfg.formats))
    budget_params(cfg.budget)
    if cfg.backend not in BACKENDS:
        raise InputError(
            f"expected one of {', '.join(BACKENDS)}, got {cfg.backend!r}", source="HerdConfig.backend"
        )
    limits.check_timestep(cfg.timestep, field="HerdConfig.timestep")
    limits.check_count(
        cfg.selection_candidates, 1, limits.MAX_SELECTION_CANDIDATES, field="HerdConfig.selection_candidates"
    )
    limits.check_count(
        cfg.sweep_extend_steps, 0, limits.MAX_SWEEP_EXTEND_STEPS, field="HerdConfig.sweep_extend_steps"
    )
    check_score_frictions(cfg.score_frictions, field="HerdConfig.score_frictions")
    check_start_ramps(
        cfg.selection_start_ramps, cfg.validation_cycles, field="HerdConfig.selection_start_ramps"
    )
    check_start_ramps(
        cfg.score_start_ramps, cfg.cycles, field="HerdConfig.score_start_ramps", within="search"
    )
    if cfg.cone not in CONES:
        raise InputError(f"expected one of {', '.join(CONES)}, got {cfg.cone!r}", source="HerdConfig.cone")


def check_out_dir(out: Path, cfg: HerdConfig) -> None:
    """Create the herd folder (or check the existing one holds this herd) and that it is writable."""
    path = out / CONFIG_FILE
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InputError(f"output directory is not writable: {exc.strerror}", source=str(out)) from None
    mine = cfg.to_json()
    if path.exists():
        old = read_json_object(path)
        if old != mine:
            changed = sorted(k for k in set(old) | set(mine) if old.get(k) != mine.get(k))
            raise InputError(
                f"holds a herd with another configuration (changed: {', '.join(changed)}); rerun it with the "
                "same options or use another --out",
                source=str(out),
            )
    else:
        write_json(path, mine)
