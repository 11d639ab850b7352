"""Gait cycles as minimal sums of sinusoids (paper Section 3.3): pure data and numpy."""

from equigait.gait.fourier import CurveSamples, FitResult, fit_curves, fit_samples, load_curves_csv
from equigait.gait.io import gait_from_toml, gait_to_toml, load_gait, save_gait
from equigait.gait.model import WALK_LIMB_PHASES, Curve, Gait, Term, joint_phase, targets
from equigait.gait.seed import curves_path, seed_gait

__all__ = [
    "WALK_LIMB_PHASES",
    "Curve",
    "CurveSamples",
    "FitResult",
    "Gait",
    "Term",
    "curves_path",
    "fit_curves",
    "fit_samples",
    "gait_from_toml",
    "gait_to_toml",
    "joint_phase",
    "load_curves_csv",
    "load_gait",
    "save_gait",
    "seed_gait",
    "targets",
]
