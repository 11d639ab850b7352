"""Growth curves: fraction of the mature value as a power law of age, read from a TOML data file."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from equigait.anatomy.toml_fields import Num, load_data_file
from equigait.errors import InputError

DEFAULT_GROWTH_FILE = "growth_thoroughbred.toml"

# Traits a growth file must give, and what each drives in the model (see anatomy/build.py).
TRAITS = ("body_mass", "hip_height", "body_length", "chest_girth", "chest_width")

_LAW = {"a": Num(1e-6, 2.0), "b": Num(0.0, 2.0)}
_SCHEMA: dict[str, Any] = {
    "format_version": int,
    "breed": str,
    "youngest_age_days": Num(1e-3, 3650.0),
    **{t: _LAW for t in TRAITS},
    "distal_limb": {**_LAW, "plateau_age_days": Num(1.0, 3650.0)},
}


@dataclass(frozen=True)
class PowerLaw:
    """fraction(age) = min(1, a * age**b); 1 from `mature_at_days` on (an optional plateau)."""

    a: float
    b: float
    plateau_age_days: float | None = None

    def fraction(self, age_days: float) -> float:
        if self.plateau_age_days is not None and age_days >= self.plateau_age_days:
            return 1.0
        return min(1.0, self.a * age_days**self.b)

    @property
    def mature_at_days(self) -> float:
        """First age at which the fraction is 1."""
        reach = (
            math.inf
            if self.b == 0.0 and self.a < 1.0
            else (1.0 / self.a) ** (1.0 / self.b)
            if self.b
            else 0.0
        )
        return min(reach, self.plateau_age_days) if self.plateau_age_days is not None else reach


@dataclass(frozen=True)
class GrowthCurves:
    breed: str
    youngest_age_days: float
    laws: Mapping[str, PowerLaw]  # TRAITS plus "distal_limb"
    source: str

    @property
    def mature_age_days(self) -> float:
        """Age from which every fraction is 1 (the base model)."""
        return max(law.mature_at_days for law in self.laws.values())

    def fractions(self, age_days: float) -> dict[str, float]:
        return {name: law.fraction(age_days) for name, law in self.laws.items()}


def youngest_age_days(growth: GrowthCurves) -> float:
    return growth.youngest_age_days


def mature_age_days(growth: GrowthCurves) -> float:
    return growth.mature_age_days


def load_growth(path: Path | None = None) -> GrowthCurves:
    """Read and validate a growth TOML file (default: the shipped Thoroughbred curves)."""
    source, data = load_data_file(path, DEFAULT_GROWTH_FILE, _SCHEMA)
    laws = {t: PowerLaw(data[t]["a"], data[t]["b"]) for t in TRAITS}
    d = data["distal_limb"]
    laws["distal_limb"] = PowerLaw(d["a"], d["b"], d["plateau_age_days"])
    curves = GrowthCurves(data["breed"], data["youngest_age_days"], MappingProxyType(laws), source)
    for name, law in laws.items():
        if not math.isfinite(law.mature_at_days):
            raise InputError(
                f"field '{name}': the curve never reaches the mature value (a < 1 with b = 0)", source=source
            )
        young = law.fraction(curves.youngest_age_days)
        if young < 0.05:
            raise InputError(
                f"field '{name}': fraction {young:.3g} at youngest_age_days is below 0.05 (check a and b)",
                source=source,
            )
    return curves
