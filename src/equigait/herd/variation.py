"""How much the horses of a herd differ in build: a spread of each conformation factor.

A variation file (TOML) gives, per body dimension of `anatomy.CONFORMATION_KEYS`, either a standard
deviation of the factor around 1 or a uniform `[low, high]` range of it::

    # factor = 1 + sd * N(0, 1), clipped to the model's range [0.5, 2]
    mass = 0.06
    height = 0.03
    length = [0.97, 1.03]   # factor uniform in [low, high]

A dimension the file leaves out does not vary (factor 1). Without a file, `DEFAULT_VARIATION` is used.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from equigait.anatomy import CONFORMATION_KEYS
from equigait.anatomy.build import CONFORMATION_RANGE
from equigait.anatomy.toml_fields import read_toml
from equigait.errors import InputError

MAX_SD = 0.25  # 1 - 2 sd stays inside the model's factor range [0.5, 2]


@dataclass(frozen=True)
class Spread:
    """kind "sd": factor = 1 + a * N(0, 1) (clipped to CONFORMATION_RANGE); kind "range": uniform in [a, b]."""

    kind: str
    a: float
    b: float = 0.0

    def draw(self, rng: np.random.Generator) -> float:
        lo, hi = CONFORMATION_RANGE
        if self.kind == "sd":
            return float(np.clip(1.0 + self.a * rng.standard_normal(), lo, hi))
        return float(rng.uniform(self.a, self.b))

    def to_json(self) -> float | list[float]:
        return self.a if self.kind == "sd" else [self.a, self.b]


# ESTIMATE (not fitted to data): within-breed coefficients of variation of adult body measurements
# are of order 2-4 % for heights and lengths and 5-8 % for body mass in breed surveys; girth and
# chest width vary more than height. Chosen as round numbers inside those ranges.
DEFAULT_VARIATION: Mapping[str, Spread] = MappingProxyType(
    {
        "mass": Spread("sd", 0.05),
        "height": Spread("sd", 0.03),
        "length": Spread("sd", 0.03),
        "girth": Spread("sd", 0.04),
        "width": Spread("sd", 0.04),
    }
)


def _number(value: Any, where: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise InputError(f"field '{where}' must be a finite number, got {value!r}", source=source)
    return float(value)


def parse_variation(doc: Mapping[str, Any], source: str) -> dict[str, Spread]:
    """The spreads of a parsed variation file; InputError naming the file and field otherwise."""
    out: dict[str, Spread] = {}
    lo, hi = CONFORMATION_RANGE
    for key, value in doc.items():
        if key not in CONFORMATION_KEYS:
            raise InputError(
                f"unknown dimension '{key}' (expected one of: {', '.join(CONFORMATION_KEYS)})", source=source
            )
        if isinstance(value, list):
            if len(value) != 2:
                raise InputError(f"field '{key}': a range must be [low, high], got {value!r}", source=source)
            a, b = (_number(v, key, source) for v in value)
            if not lo <= a <= b <= hi:
                raise InputError(
                    f"field '{key}': range [{a:g}, {b:g}] must have low <= high, both in [{lo:g}, {hi:g}]",
                    source=source,
                )
            out[key] = Spread("range", a, b)
        else:
            sd = _number(value, key, source)
            if not 0.0 <= sd <= MAX_SD:
                raise InputError(
                    f"field '{key}': standard deviation {sd:g} must be in [0, {MAX_SD:g}] "
                    "(or give a [low, high] range)",
                    source=source,
                )
            out[key] = Spread("sd", sd)
    return out


def load_variation(path: str | Path | None) -> dict[str, Spread]:
    """The variation file's spreads, or DEFAULT_VARIATION when path is None."""
    if path is None:
        return dict(DEFAULT_VARIATION)
    return parse_variation(read_toml(Path(path)), str(path))


def variation_json(variation: Mapping[str, Spread]) -> dict[str, float | list[float]]:
    return {k: variation[k].to_json() for k in CONFORMATION_KEYS if k in variation}
