"""Fitness of simulated gaits: Froude-number predictions, gait fitness, spring-damper fitness.

Lower is better; every score is a finite float64 per candidate, and a candidate that fell or
diverged scores worse than any that walked. Imports only numpy, anatomy, physics.metrics_types
and errors.
"""

from equigait.fitness.froude import (
    DEFAULT_FROUDE,
    FroudeTargets,
    duty_factor,
    froude_for_period,
    froude_number,
    predict,
)
from equigait.fitness.gait_fitness import GaitFitnessConfig, gait_fitness, gait_fitness_terms
from equigait.fitness.sd_fitness import SDFitnessConfig, sd_fitness, sd_fitness_terms

__all__ = [
    "DEFAULT_FROUDE",
    "FroudeTargets",
    "GaitFitnessConfig",
    "SDFitnessConfig",
    "duty_factor",
    "froude_for_period",
    "froude_number",
    "gait_fitness",
    "gait_fitness_terms",
    "predict",
    "sd_fitness",
    "sd_fitness_terms",
]
