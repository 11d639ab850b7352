"""Drawing the horses of a herd from its seed: ages uniform in log-age, conformation from a variation.

Horse i draws from its own generator `Generator(PCG64([seed, i]))`, so a horse does not depend on
how many horses the herd has: the first three of a 12-horse herd are the 3-horse herd of that seed.
Log-age: a herd spans foals to adults, and growth is fastest early, so equal steps in log-age give
equal steps of change in the body. Ages are rounded to 0.1 d and factors to 1e-4 so they print and
compare exactly; a draw that repeats an earlier horse is drawn again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from equigait.anatomy import CONFORMATION_KEYS
from equigait.errors import InputError
from equigait.herd.variation import Spread

SEED_LIMIT = 1_000_000  # per-horse seeds in [1, SEED_LIMIT): short enough to read and type
_REDRAWS = 100


@dataclass(frozen=True)
class HorseDraw:
    index: int  # 0-based position in the herd
    id: str
    age_days: float
    conformation: tuple[tuple[str, float], ...]  # (dimension, factor) for every CONFORMATION_KEYS
    seed: int


def horse_id(index: int, age_days: float) -> str:
    return f"horse{index + 1:02d}_{age_days:.0f}d"


def _draw(rng: np.random.Generator, ages: tuple[float, float], variation: Mapping[str, Spread]) -> tuple:
    lo, hi = ages
    age = round(math.exp(rng.uniform(math.log(lo), math.log(hi))), 1) if hi > lo else float(lo)
    age = min(max(age, lo), hi)  # rounding must not leave the range
    conf = tuple((k, round(variation[k].draw(rng), 4) if k in variation else 1.0) for k in CONFORMATION_KEYS)
    return age, conf


def sample_herd(
    count: int, ages: tuple[float, float], variation: Mapping[str, Spread], seed: int
) -> tuple[HorseDraw, ...]:
    """`count` distinct horses; InputError if the ages and variation leave too little room for them."""
    horses: list[HorseDraw] = []
    seen: set[tuple] = set()
    for i in range(count):
        rng = np.random.Generator(np.random.PCG64([seed, i]))
        for _ in range(_REDRAWS):
            age, conf = _draw(rng, ages, variation)
            if (age, conf) not in seen:
                break
        else:
            raise InputError(
                f"cannot draw {count} distinct horses from ages {ages[0]:g}-{ages[1]:g} d with this "
                "variation: widen the ages or the variation",
                source="HerdConfig.count",
            )
        seen.add((age, conf))
        horses.append(HorseDraw(i, horse_id(i, age), age, conf, int(rng.integers(1, SEED_LIMIT))))
    return tuple(horses)
