"""`--fitness FILE`: the gait and s-d fitness weights as a TOML file a user can edit.

    # every key optional; a missing one keeps its documented default (fitness/gait_fitness.py,
    # fitness/sd_fitness.py)
    [gait]
    w_slip = 1.0
    planted_duty = 0.55
    footfall_phases = { LF = 0.25, RF = 0.75, LH = 0.0, RH = 0.5 }

    [sd]
    w_energy = 0.05

Unknown tables or keys and out-of-range numbers are one-line errors naming the key. The values a run
used are recorded in its config.json (`gait_fitness`, `sd_fitness`), so a run is reproducible from
its folder alone.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.fitness.gait_fitness import GaitFitnessConfig
from equigait.fitness.sd_fitness import SDFitnessConfig

TABLES = ("gait", "sd")


@dataclass(frozen=True)
class FitnessConfigs:
    gait: GaitFitnessConfig = field(default_factory=GaitFitnessConfig)
    sd: SDFitnessConfig = field(default_factory=SDFitnessConfig)

    def to_json(self) -> dict[str, Any]:
        return {"gait": self.gait.to_table(), "sd": self.sd.to_table()}

    @staticmethod
    def from_json(d: dict[str, Any], *, source: str, recorded: bool = True) -> FitnessConfigs:
        """The inverse of `to_json` (`recorded`); a user's file has `recorded=False` (`load_fitness`)."""
        return FitnessConfigs(
            GaitFitnessConfig.from_table(d.get("gait", {}), source=source, prefix="gait.", recorded=recorded),
            SDFitnessConfig.from_table(d.get("sd", {}), source=source, prefix="sd."),
        )


def load_fitness(path: Path | None) -> FitnessConfigs:
    """The file's weights over the defaults; the defaults when path is None."""
    if path is None:
        return FitnessConfigs()
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8-sig"))
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", source=str(path)) from None
    except UnicodeDecodeError:
        raise InputError("is not UTF-8 text", source=str(path)) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=str(path)) from None
    unknown = sorted(set(doc) - set(TABLES))
    if unknown:
        raise InputError(f"{unknown[0]}: unknown table (expected [gait] and/or [sd])", source=str(path))
    return FitnessConfigs.from_json(doc, source=str(path), recorded=False)
