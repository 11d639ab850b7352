"""A picklable reference to a generated horse, rebuilt (once per process) wherever it is evaluated."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from equigait.anatomy import HorseSpec, build_spec, load_growth


@dataclass(frozen=True)
class HorseRef:
    age_days: float
    conformation: tuple[tuple[str, float], ...] = ()
    breed_file: str | None = None

    def spec(self) -> HorseSpec:
        return _spec(self)

    def label(self) -> str:
        return f"{self.age_days:g} d"


@functools.lru_cache(maxsize=16)
def _spec(ref: HorseRef) -> HorseSpec:
    growth = load_growth(Path(ref.breed_file)) if ref.breed_file else None
    return build_spec(ref.age_days, growth=growth, conformation=dict(ref.conformation) or None)
