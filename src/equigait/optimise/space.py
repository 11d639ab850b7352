"""The search space a run explores: value grids around a seed gait and around swept s-d constants.

One `SearchSpace` is the single source of truth for three things: the grammars the GrammarWriter
writes, the bounds a phenotype is checked against, and the continuous box CMA-ES searches. Keeping
them in one place is what makes GE and CMA-ES comparable.

Choices (the paper is silent on them; see also ARCHITECTURE.md):
- Seed terms: amplitude within +-25 % of the seed value (the paper's 25 % range). Phase within
  +-25 % of pi rad (a relative range of a phase near 0 would be empty). Each term's harmonic is
  fixed; the paper's +-25 % on frequency is applied to the gait's stride frequency as a whole, i.e.
  to the period, so every term stays a harmonic of the cycle and the gait stays periodic.
- Offsets (the mean angle of a joint) within +-25 % of the seed curve's peak-to-peak range.
- Added terms: sine or cosine, added or subtracted, harmonics 1-8, amplitude up to 25 % of the
  channel's largest seed amplitude (at least the Fourier threshold), i.e. of the size the Fourier
  analysis leaves out or just keeps.
- s-d constants: per gait channel (left and right limb share a channel's k and b, as they share its
  curve), 50 even increments (51 values) over 0.5-1.25x the swept values (the paper's GrammarWriter
  range).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from equigait.anatomy import names
from equigait.gait import Curve, Gait

# "divided into 50 even increments" (paper Section 5.2): 51 values, so a symmetric range holds its
# centre, the seed's own value.
GRID_STEPS = 51
SEED_REL_RANGE = 0.25
SD_RANGE = (0.5, 1.25)
EXTRA_HARMONICS = tuple(range(1, 9))


@dataclass(frozen=True)
class Grid:
    """`n` even increments from `lo` to `hi` inclusive."""

    lo: float
    hi: float
    n: int = GRID_STEPS

    def values(self) -> np.ndarray:
        if self.n == 1:
            return np.array([self.lo])
        return np.linspace(self.lo, self.hi, self.n)

    def contains(self, x: float) -> bool:
        tol = 1e-5 * max(1.0, abs(self.lo), abs(self.hi))
        return self.lo - tol <= x <= self.hi + tol

    def from_unit(self, u: np.ndarray | float) -> np.ndarray:
        """Map [0, 1] onto [lo, hi] (the continuous relaxation CMA-ES searches)."""
        return self.lo + np.clip(u, 0.0, 1.0) * (self.hi - self.lo)

    def nearest(self, x: float) -> int:
        """Index of the grid value closest to x (the codon that chooses it)."""
        return int(np.argmin(np.abs(self.values() - x)))

    def to_unit(self, x: float) -> float:
        span = self.hi - self.lo
        return 0.5 if span == 0 else float((x - self.lo) / span)


@dataclass(frozen=True)
class SeedTermSpace:
    harmonic: float
    kind: str
    amplitude: Grid
    phase: Grid


@dataclass(frozen=True)
class ChannelSpace:
    channel: str
    offset: Grid
    seed_terms: tuple[SeedTermSpace, ...]
    extra_amplitude: Grid


@dataclass(frozen=True)
class GaitSpace:
    period: Grid
    channels: tuple[ChannelSpace, ...]
    limb_phases: Mapping[str, float]

    def channel(self, name: str) -> ChannelSpace:
        for c in self.channels:
            if c.channel == name:
                return c
        raise KeyError(name)


@dataclass(frozen=True)
class SDSpace:
    """Per gait channel, grids of spring constant k (N m/rad) and damping b (N m s/rad)."""

    channels: tuple[str, ...]
    k: tuple[Grid, ...]
    b: tuple[Grid, ...]

    def index(self, channel: str) -> int:
        return self.channels.index(channel)


def _peak_to_peak(curve: Curve) -> float:
    phase = np.linspace(0.0, 1.0, 256, endpoint=False)
    v = curve.evaluate_deg(phase)
    return float(v.max() - v.min())


def positive_amplitude(amplitude: float, phase: float) -> tuple[float, float]:
    """A*f(x + p) with A < 0 equals |A|*f(x + p + pi) for f = sin and cos: seed terms are written
    with a positive amplitude (the grammar's seed terms are added), the sign moved into the phase,
    which is kept in (-pi, pi]."""
    if amplitude >= 0:
        return float(amplitude), float(phase)
    p = float(np.mod(phase + 2 * np.pi, 2 * np.pi) - np.pi)  # phase + pi, wrapped
    return float(-amplitude), p if p > -np.pi else float(np.pi)


def gait_space(seed: Gait, *, fourier_threshold_deg: float = 1.0, steps: int = GRID_STEPS) -> GaitSpace:
    channels = []
    for ch in names.gait_channels():
        curve = seed.curve(ch)
        ptp = _peak_to_peak(curve)
        off_half = max(1.0, SEED_REL_RANGE * ptp)
        terms = []
        for t in curve.terms:
            a, phase = positive_amplitude(t.amplitude_deg, t.phase_rad)
            terms.append(
                SeedTermSpace(
                    harmonic=t.harmonic,
                    kind=t.kind,
                    amplitude=Grid(a * (1 - SEED_REL_RANGE), a * (1 + SEED_REL_RANGE), steps),
                    phase=Grid(phase - SEED_REL_RANGE * np.pi, phase + SEED_REL_RANGE * np.pi, steps),
                )
            )
        biggest = max((abs(t.amplitude_deg) for t in curve.terms), default=0.0)
        a_max = max(fourier_threshold_deg, SEED_REL_RANGE * biggest)
        channels.append(
            ChannelSpace(
                channel=ch,
                offset=Grid(curve.offset_deg - off_half, curve.offset_deg + off_half, steps),
                seed_terms=tuple(terms),
                extra_amplitude=Grid(a_max / steps, a_max, steps),
            )
        )
    period = Grid(seed.period_s * (1 - SEED_REL_RANGE), seed.period_s * (1 + SEED_REL_RANGE), steps)
    return GaitSpace(period=period, channels=tuple(channels), limb_phases=dict(seed.limb_phases))


def sd_space(k: npt.ArrayLike, b: npt.ArrayLike, *, steps: int = GRID_STEPS) -> SDSpace:
    """k and b per gait channel (in `names.gait_channels()` order) are the swept centre values."""
    chans = names.gait_channels()
    k_a, b_a = np.asarray(k, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if k_a.shape != (len(chans),) or b_a.shape != (len(chans),):
        raise ValueError(f"need one k and b per gait channel ({len(chans)})")
    lo, hi = SD_RANGE
    return SDSpace(
        channels=chans,
        k=tuple(Grid(lo * float(x), hi * float(x), steps) for x in k_a),
        b=tuple(Grid(lo * float(x), hi * float(x), steps) for x in b_a),
    )


def channel_gains_to_joints(k: npt.ArrayLike, b: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel k, b (gait_channels order) -> per-joint kp, kv (joint_names order)."""
    chans = names.gait_channels()
    idx = np.array([chans.index(names.channel_of_joint(j)) for j in names.joint_names()])
    return np.asarray(k, dtype=np.float64)[idx], np.asarray(b, dtype=np.float64)[idx]


def joint_gains_to_channels(kp: npt.ArrayLike, kv: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint kp, kv -> per-channel means (left and right of a channel averaged)."""
    chans = names.gait_channels()
    joints = names.joint_names()
    kp_a, kv_a = np.asarray(kp, dtype=np.float64), np.asarray(kv, dtype=np.float64)
    k = np.zeros(len(chans))
    b = np.zeros(len(chans))
    for c, ch in enumerate(chans):
        sel = [i for i, j in enumerate(joints) if names.channel_of_joint(j) == ch]
        k[c], b[c] = kp_a[sel].mean(), kv_a[sel].mean()
    return k, b
