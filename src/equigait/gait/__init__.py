"""Gait cycles as minimal sums of sinusoids (paper Section 3.3): pure data and numpy."""

from equigait.gait.model import WALK_LIMB_PHASES, Curve, Gait, Term, joint_phase, targets

__all__ = ["WALK_LIMB_PHASES", "Curve", "Gait", "Term", "joint_phase", "targets"]
