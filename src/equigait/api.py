"""The library interface: a horse that walks, the Fig. 2 pipeline on it, in a few lines.

    import equigait as eg
    horse = eg.Horse(age_days=365)      # spec + MuJoCo model + calibrated gains + transferred base gait
    m = horse.simulate(cycles=10)       # metrics of its default walk
    run = eg.optimise(horse, approach="sequential", out="runs/y")
    m2 = horse.simulate(gait=run.best_gait, sd=run.best_sd, cycles=10)

A horse's default walk is what every optimisation starts from: the shipped base gait (the seed
walk pre-optimised for the adult base model by `equigait calibrate`) transferred by dynamic
similarity (`optimise.transfer`), played with the calibration's most stable s-d double (uniform
multipliers of the horse's own mass-scaled default gains, `data/sd_base_range.toml`;
`optimise.default_walk`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from equigait.anatomy import HorseSpec
from equigait.errors import InputError
from equigait.gait import Gait
from equigait.gait.io import load_gait
from equigait.optimise.default_walk import default_walk
from equigait.optimise.horse import HorseRef
from equigait.optimise.library import Run, SpringDampers, optimise
from equigait.physics.model import build_model
from equigait.physics.rollout import simulate
from equigait.physics.sd_io import load_sd
from equigait.physics.sim_config import SimConfig

__all__ = ["Horse", "Run", "SpringDampers", "optimise"]


@dataclass(frozen=True)
class Horse:
    """A generated horse of `age_days`; `breed` is a growth-curve TOML of another breed,
    `conformation` scale factors such as {"height": 1.05, "mass": 0.95}. Built (and checked) at once."""

    age_days: float
    breed: str | Path | None = None
    conformation: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.age_days, int | float) or not math.isfinite(self.age_days):
            raise InputError(f"age_days: expected a number of days, got {self.age_days!r}")
        self.spec  # noqa: B018 - builds the body now: a bad age, breed file or factor fails here

    @property
    def ref(self) -> HorseRef:
        conf = tuple(sorted((str(k), float(v)) for k, v in dict(self.conformation).items()))
        return HorseRef(float(self.age_days), conf, str(self.breed) if self.breed is not None else None)

    @functools.cached_property
    def spec(self) -> HorseSpec:
        return self.ref.spec()

    @functools.cached_property
    def model(self) -> mujoco.MjModel:
        """The MuJoCo model, with the calibrated gains."""
        return build_model(self.spec, kp=self.gains[0], kv=self.gains[1])

    @functools.cached_property
    def gait(self) -> Gait:
        """The default walk: the calibrated base gait, transferred to this horse's size."""
        return default_walk(self.spec).gait

    @functools.cached_property
    def gains(self) -> SpringDampers:
        """Calibrated per-joint k and b: this horse's own mass-scaled default gains times the
        calibration's most stable multipliers (what the base gait was optimised with)."""
        w = default_walk(self.spec)
        return w.kp, w.kv

    def simulate(
        self,
        gait: Gait | str | Path | None = None,
        sd: SpringDampers | str | Path | None = None,
        *,
        cycles: float = 10.0,
        timestep: float = 0.002,
    ) -> dict[str, Any]:
        """Walk `gait` (default: the horse's default walk; a Gait or a gait TOML) with `sd` (default:
        the calibrated gains; a (k, b) pair or a best_sd.toml) for `cycles` gait cycles; the
        metrics (speed, duty factor, footfall, fallen, ...), the first cycle not measured."""
        g = self.gait if gait is None else gait if isinstance(gait, Gait) else load_gait(Path(gait))
        if sd is None:
            k, b = self.gains
        elif isinstance(sd, str | Path):
            k, b = load_sd(sd)
        else:
            k, b = (np.asarray(a, dtype=np.float64) for a in sd)
        try:
            config = SimConfig(cycles=cycles, timestep=timestep)
        except ValueError as exc:
            raise InputError(f"cycles/timestep: {exc}") from None
        return dict(simulate(self.spec, [g], k[None, :], b[None, :], config).metrics.candidate(0))
