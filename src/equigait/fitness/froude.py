"""Dynamic-similarity predictions of a walk from hip height and Froude number (Alexander & Jayes 1983).

    Fr = v^2 / (g h)                 h = hip-joint height in standing
    lambda / h = 2.3 Fr^0.3          relative stride length (Alexander 1976)
    T = lambda / v                   stride period
    duty factor = DUTY(sqrt Fr)      interpolated table, LOW confidence (below)

Default Fr 0.20 [ESTIMATE]: a warmblood walking at the standard treadmill walk speed 1.6 m/s with
hip height 1.30 m (equine-data.md "Gaps" item 4); it predicts lambda 1.85 m and T 1.15 s, the
seed gait's period. Horses change to trot near Fr 0.35 (Griffin et al. 2004).

Duty factor: the A&J equation was not found. `DUTY_TABLE` is a secondary hand digitisation of
their quadruped data, (sqrt Fr, duty factor), equine-data.md §5.1, confidence L: a rough prior
only. It gives 0.65 at Fr 0.20, against the 0.60-0.65 estimated for a warmblood walk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from equigait.errors import InputError

G = 9.81  # m/s^2, the value the reference derivations use
DEFAULT_FROUDE = 0.20
STRIDE_COEFF = 2.3  # lambda / h = STRIDE_COEFF * Fr ** STRIDE_EXP
STRIDE_EXP = 0.3
# (sqrt Fr, duty factor); LOW confidence, see module docstring
DUTY_TABLE: tuple[tuple[float, float], ...] = (
    (0.0, 0.75),
    (0.45, 0.65),
    (0.7, 0.55),
    (1.0, 0.45),
    (1.6, 0.35),
    (2.5, 0.27),
    (4.0, 0.22),
)


@dataclass(frozen=True)
class FroudeTargets:
    """What a dynamically similar horse does at this Froude number."""

    froude: float
    hip_height_m: float
    speed_mps: float
    relative_stride_length: float  # lambda / h
    stride_length_m: float
    stride_period_s: float  # lambda / v
    duty_factor: float  # LOW confidence (DUTY_TABLE)
    period_s: float  # cycle period the distance is predicted for: the gait's, else stride_period_s

    def distance_m(self, cycles: float) -> float:
        """Forward distance over `cycles` cycles of `period_s` at the predicted speed."""
        return self.speed_mps * cycles * self.period_s


def froude_number(speed_mps: float, hip_height_m: float) -> float:
    return speed_mps**2 / (G * hip_height_m)


def duty_factor(froude: float) -> float:
    """Duty factor interpolated in sqrt(Fr) from DUTY_TABLE (held constant past its ends)."""
    xs, ys = zip(*DUTY_TABLE, strict=True)
    return float(np.interp(math.sqrt(froude), xs, ys))


def froude_for_period(hip_height_m: float, period_s: float) -> float:
    """The Froude number whose predicted stride period lambda / v equals `period_s`.

    lambda / v = 2.3 Fr^0.3 h / sqrt(Fr g h) = 2.3 sqrt(h / g) Fr^-0.2, solved for Fr. Use it when
    the gait's period is fixed and the targets should be consistent with it.
    """
    _positive(hip_height_m, "hip height")
    _positive(period_s, "period")
    return (STRIDE_COEFF * math.sqrt(hip_height_m / G) / period_s) ** (1.0 / (0.5 - STRIDE_EXP))


def predict(
    hip_height_m: float, froude: float = DEFAULT_FROUDE, *, period_s: float | None = None
) -> FroudeTargets:
    """Walk targets for a horse of hip height `hip_height_m` moving at Froude number `froude`.

    `period_s`, the period of the gait being scored, only sets the cycle length of the expected
    distance (speed x cycles x period); it defaults to the predicted stride period. Speed and
    relative stride length stay those of `froude`: with a period far from `stride_period_s` both
    cannot be met at once (see `froude_for_period`).
    """
    _positive(hip_height_m, "hip height")
    _positive(froude, "Froude number")
    if period_s is not None:
        _positive(period_s, "period")
    speed = math.sqrt(froude * G * hip_height_m)
    rel_stride = STRIDE_COEFF * froude**STRIDE_EXP
    stride = rel_stride * hip_height_m
    stride_period = stride / speed
    return FroudeTargets(
        froude=float(froude),
        hip_height_m=float(hip_height_m),
        speed_mps=speed,
        relative_stride_length=rel_stride,
        stride_length_m=stride,
        stride_period_s=stride_period,
        duty_factor=duty_factor(froude),
        period_s=stride_period if period_s is None else float(period_s),
    )


def _positive(value: float, what: str) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise InputError(f"{what}: expected a finite number > 0, got {value!r}")
