"""The gait representation.

A gait is one cycle of period T. Each channel (a joint of one fore and one hind limb, plus neck and
head; see `anatomy.names.gait_channels`) has a target angle relative to square standing:

    q_target(t) = offset + sum_i A_i * sin(2*pi*f_i*t/T + phi_i)        (f_i = harmonic number)

A term may also be a cosine (`kind="cos"`): the gait grammar adds and subtracts both. Integer
harmonics keep the cycle periodic. The left and right limb play the same curve, each shifted by its
limb phase (fraction of the cycle, walk: LH 0, LF 0.25, RH 0.5, RF 0.75); neck and head use phase 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from equigait.anatomy import names

# A plain dict (read-only by convention) so gaits pickle for process pools and Ray.
WALK_LIMB_PHASES: Mapping[str, float] = {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75}


@dataclass(frozen=True)
class Term:
    amplitude_deg: float
    harmonic: float
    phase_rad: float = 0.0
    kind: str = "sin"  # "sin" or "cos"

    def __post_init__(self) -> None:
        if self.kind not in ("sin", "cos"):
            raise ValueError(f"Term.kind must be 'sin' or 'cos', got {self.kind!r}")


@dataclass(frozen=True)
class Curve:
    offset_deg: float = 0.0
    terms: tuple[Term, ...] = ()

    def evaluate_deg(self, phase: np.ndarray) -> np.ndarray:
        """Angle in degrees at cycle phase (t/T, any real; the curve is periodic for integer harmonics)."""
        out = np.full(np.shape(phase), self.offset_deg, dtype=np.float64)
        for term in self.terms:
            arg = 2.0 * np.pi * term.harmonic * phase + term.phase_rad
            out += term.amplitude_deg * (np.sin(arg) if term.kind == "sin" else np.cos(arg))
        return out


@dataclass(frozen=True)
class Gait:
    period_s: float
    curves: Mapping[str, Curve]
    limb_phases: Mapping[str, float] = field(default_factory=lambda: dict(WALK_LIMB_PHASES))
    name: str = "gait"

    def __post_init__(self) -> None:
        if not self.period_s > 0:
            raise ValueError(f"gait period must be > 0 s, got {self.period_s}")
        # Defensive copies: the caller's dicts may change later; plain dicts keep gaits picklable.
        object.__setattr__(self, "curves", dict(self.curves))
        object.__setattr__(self, "limb_phases", dict(self.limb_phases))

    def curve(self, channel: str) -> Curve:
        """A channel the gait does not define holds its standing angle."""
        return self.curves.get(channel, Curve())


def joint_phase(gait: Gait, joint: str) -> float:
    hoof = names.hoof_of_joint(joint)
    return 0.0 if hoof is None else float(gait.limb_phases[hoof])


def targets(gait: Gait, joints: Sequence[str], times: np.ndarray) -> np.ndarray:
    """Target angles in radians, shape (len(times), len(joints)), for model joints like `left_fore_elbow`."""
    t = np.asarray(times, dtype=np.float64)
    out = np.empty((t.shape[0], len(joints)), dtype=np.float64)
    cycle = t / gait.period_s
    for j, joint in enumerate(joints):
        curve = gait.curve(names.channel_of_joint(joint))
        out[:, j] = curve.evaluate_deg(cycle - joint_phase(gait, joint))
    return np.deg2rad(out, out=out)
