"""Models I and II of the paper (Fig. 1), chosen by age on the shipped Thoroughbred growth curves.

The paper gives the two models only as bars in Fig. 1 (fractions of the base model); the text
says model II is the younger one and so differs more from the base model. We take
model I = 540 d (about a yearling and a half, near the end of Thompson's 14-588 d measurements)
and model II = 180 d (a weanling). `model_info` reports their mass and hip-height fractions of the
adult base model (`build_spec(ADULT_AGE_DAYS)`) for the report.
"""

from __future__ import annotations

from dataclasses import dataclass

from equigait.anatomy import build_spec
from equigait.errors import InputError
from equigait.optimise.config import ADULT_AGE_DAYS

MODELS: dict[str, float] = {"I": 540.0, "II": 180.0}


@dataclass(frozen=True)
class ModelInfo:
    name: str
    age_days: float
    mass_kg: float
    hip_height_m: float
    mass_fraction: float  # of the adult base model
    hip_height_fraction: float


def model_info(name: str) -> ModelInfo:
    age = MODELS[name]
    spec, base = build_spec(age), build_spec(ADULT_AGE_DAYS)
    return ModelInfo(
        name=name,
        age_days=age,
        mass_kg=float(spec.mass_kg),
        hip_height_m=float(spec.hip_height_m),
        mass_fraction=float(spec.mass_kg / base.mass_kg),
        hip_height_fraction=float(spec.hip_height_m / base.hip_height_m),
    )


def parse_models(text: str) -> tuple[str, ...]:
    names = tuple(s.strip() for s in text.split(",") if s.strip())
    bad = [n for n in names if n not in MODELS]
    if not names or bad:
        raise InputError(
            f"expected a comma-separated list of {', '.join(MODELS)}, got {text!r}",
            source="ExperimentConfig.models",
        )
    if len(set(names)) != len(names):
        raise InputError(f"a model is listed twice in {text!r}", source="ExperimentConfig.models")
    return names
