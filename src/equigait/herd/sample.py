"""Drawing the horses of a herd from its seed: ages stratified in log-age, conformation from a variation.

Log-age: a herd spans foals to adults, and growth is fastest early, so equal steps in log-age give
equal steps of change in the body. Ages are stratified, not drawn independently (three independent
draws over 150-3000 d can well land at 162, 194 and 320 d): horse i sits at the fraction
u_i = frac(vdc(i) + shift) of the log-age range, where vdc is the base-2 van der Corput sequence
(0, 1/2, 1/4, 3/4, 1/8, ...) and shift ~ U(0, 1) is drawn once per herd from the seed. So any
2^k horses of a herd have exactly one age in each 1/2^k of log-age (4 horses: one per quarter),
any other count is spread as evenly as the next power of two allows, and, as the sequence does not
depend on the count, the first three horses of a 12-horse herd are still the 3-horse herd of that
seed. The conformation of horse i comes from its own generator `Generator(PCG64([seed, i]))`.
Ages are rounded to 0.1 d and factors to 1e-4 so they print and compare exactly; a horse that
repeats an earlier one draws its conformation again.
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
_SHIFT_STREAM = 2**32  # the herd's own stream for the age shift: no horse index reaches it


@dataclass(frozen=True)
class HorseDraw:
    index: int  # 0-based position in the herd
    id: str
    age_days: float
    conformation: tuple[tuple[str, float], ...]  # (dimension, factor) for every CONFORMATION_KEYS
    seed: int


def horse_id(index: int, age_days: float) -> str:
    return f"horse{index + 1:02d}_{age_days:.0f}d"


def van_der_corput(i: int) -> float:
    """The i-th term (i >= 0) of the base-2 van der Corput sequence: i's binary digits mirrored."""
    out, scale = 0.0, 0.5
    while i:
        i, bit = divmod(i, 2)
        out += bit * scale
        scale /= 2
    return out


def age_shift(seed: int) -> float:
    """The herd's random rotation of the stratified ages, in [0, 1)."""
    return float(np.random.Generator(np.random.PCG64([seed, _SHIFT_STREAM])).uniform())


def stratified_age(index: int, ages: tuple[float, float], shift: float) -> float:
    """Age (d, rounded to 0.1) of horse `index` at u = frac(vdc(index) + shift) of the log-age range."""
    lo, hi = ages
    if hi <= lo:
        return float(lo)
    u = (van_der_corput(index) + shift) % 1.0
    age = round(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))), 1)
    return min(max(age, lo), hi)  # rounding must not leave the range


def _conformation(rng: np.random.Generator, variation: Mapping[str, Spread]) -> tuple:
    return tuple((k, round(variation[k].draw(rng), 4) if k in variation else 1.0) for k in CONFORMATION_KEYS)


def sample_herd(
    count: int, ages: tuple[float, float], variation: Mapping[str, Spread], seed: int
) -> tuple[HorseDraw, ...]:
    """`count` distinct horses; InputError if the ages and variation leave too little room for them."""
    horses: list[HorseDraw] = []
    seen: set[tuple] = set()
    shift = age_shift(seed)
    for i in range(count):
        rng = np.random.Generator(np.random.PCG64([seed, i]))
        age = stratified_age(i, ages, shift)
        for _ in range(_REDRAWS):
            conf = _conformation(rng, variation)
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
