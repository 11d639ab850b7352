"""Fourier analysis of sampled joint-angle curves into minimal sums of sinusoids (paper Section 3.3).

Each channel's samples over one cycle are decomposed with a discrete Fourier transform:

    q(x) = c0 + sum_k A_k sin(2 pi k x + phi_k),   x = phase in [0, 1)

Components with A_k below the amplitude threshold are dropped and the rest make the gait's curve.

Samples must be uniformly spaced for the DFT. Non-uniform phases (a digitised plot rarely is
uniform) are first resampled, with the same number of points, onto the uniform grid i/N by a
periodic cubic spline through the samples (`scipy.interpolate.CubicSpline`, bc_type="periodic",
closing the loop with the first sample at phase + 1). The spline is exact for cubic pieces and
does not lose the smoothness that a linear interpolant would turn into spurious high harmonics.
Reconstruction errors are always measured at the caller's original phases.

The Nyquist harmonic (N/2 for even N) is never used: N samples cannot tell its sine part from zero.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from equigait.anatomy import names
from equigait.errors import InputError
from equigait.gait.model import WALK_LIMB_PHASES, Curve, Gait, Term

MIN_SAMPLES = 3  # the fewest that resolve a first harmonic
_UNIFORM_TOL = 1e-9
_ROUNDOFF_DEG = 1e-12  # |phase_i - i/N| below this counts as already uniform


@dataclass(frozen=True)
class CurveSamples:
    """Joint angles (degrees) sampled over one cycle, as read from a curves CSV."""

    phase: np.ndarray  # (N,) strictly increasing in [0, 1)
    angles_deg: Mapping[str, np.ndarray]  # channel -> (N,)
    source: str = "<samples>"


@dataclass(frozen=True)
class FitResult:
    gait: Gait
    rms_error_deg: Mapping[str, float]  # reconstruction vs the input samples, per channel
    max_error_deg: Mapping[str, float]
    kept_terms: Mapping[str, int]
    dropped_terms: Mapping[str, int]  # harmonics below the threshold
    threshold_deg: float
    max_harmonic: int
    resampled: bool  # True when the input phases were not uniform


def fit_curves(
    phase: np.ndarray,
    angles_deg: Mapping[str, np.ndarray],
    *,
    threshold_deg: float,
    max_harmonic: int | None = None,
    period_s: float,
    limb_phases: Mapping[str, float] = WALK_LIMB_PHASES,
    name: str = "gait",
) -> FitResult:
    """Decompose each curve and keep the components with amplitude >= `threshold_deg`.

    `max_harmonic` defaults to the highest the samples resolve, (N - 1) // 2.
    """
    x = np.asarray(phase, dtype=np.float64)
    _check_phase(x)
    if not (np.isfinite(threshold_deg) and threshold_deg >= 0):
        raise InputError(f"threshold: expected an amplitude >= 0 degrees, got {threshold_deg!r}")
    if not (np.isfinite(period_s) and period_s > 0):
        raise InputError(f"period: expected a period > 0 s, got {period_s!r}")
    if not angles_deg:
        raise InputError("no joint-angle curves to fit")
    channels = tuple(angles_deg)
    for ch in channels:
        if ch not in names.gait_channels():
            raise InputError(f"{ch}: unknown channel (expected one of {', '.join(names.gait_channels())})")
    y = np.stack([np.asarray(angles_deg[ch], dtype=np.float64) for ch in channels], axis=1)  # (N, C)
    if y.shape[0] != x.shape[0]:
        raise InputError(f"curves have {y.shape[0]} samples but phase has {x.shape[0]}")
    if not np.all(np.isfinite(y)):
        raise InputError("joint angles must be finite numbers")

    n = x.shape[0]
    k_resolved = (n - 1) // 2
    k_max = k_resolved if max_harmonic is None else int(max_harmonic)
    if not 1 <= k_max <= k_resolved:
        raise InputError(f"max harmonic: expected 1..{k_resolved} for {n} samples, got {max_harmonic!r}")

    grid = np.arange(n, dtype=np.float64) / n
    resampled = not np.allclose(x, grid, rtol=0.0, atol=_UNIFORM_TOL)
    y_uniform = _periodic_resample(x, y, grid) if resampled else y

    spectrum = np.fft.rfft(y_uniform, axis=0) / n  # (n//2 + 1, C)
    offsets = spectrum[0].real
    # a zero-mean curve comes back as +-1e-18 of round-off; write it as the 0 it is
    offsets = np.where(np.abs(offsets) < _ROUNDOFF_DEG, 0.0, offsets)
    coeffs = spectrum[1 : k_max + 1]  # harmonics 1..k_max
    amplitudes = 2.0 * np.abs(coeffs)
    # A cos(2 pi k x + arg c) written as a sine: phase + pi/2, wrapped to (-pi, pi]
    phases = np.angle(coeffs) + np.pi / 2.0
    phases = np.where(phases > np.pi, phases - 2.0 * np.pi, phases)
    keep = amplitudes >= threshold_deg

    curves: dict[str, Curve] = {}
    for c, ch in enumerate(channels):
        ks = np.flatnonzero(keep[:, c])
        terms = tuple(
            Term(amplitude_deg=float(amplitudes[k, c]), harmonic=float(k + 1), phase_rad=float(phases[k, c]))
            for k in ks
        )
        curves[ch] = Curve(offset_deg=float(offsets[c]), terms=terms)
    gait = Gait(period_s=float(period_s), curves=curves, limb_phases=dict(limb_phases), name=name)

    err = np.stack([curves[ch].evaluate_deg(x) for ch in channels], axis=1) - y
    rms = np.sqrt(np.mean(err**2, axis=0))
    worst = np.max(np.abs(err), axis=0)
    kept = keep.sum(axis=0)
    return FitResult(
        gait=gait,
        rms_error_deg={ch: float(rms[c]) for c, ch in enumerate(channels)},
        max_error_deg={ch: float(worst[c]) for c, ch in enumerate(channels)},
        kept_terms={ch: int(kept[c]) for c, ch in enumerate(channels)},
        dropped_terms={ch: int(k_max - kept[c]) for c, ch in enumerate(channels)},
        threshold_deg=float(threshold_deg),
        max_harmonic=k_max,
        resampled=bool(resampled),
    )


def fit_samples(
    samples: CurveSamples,
    *,
    threshold_deg: float,
    max_harmonic: int | None = None,
    period_s: float,
    name: str = "gait",
) -> FitResult:
    try:
        return fit_curves(
            samples.phase,
            samples.angles_deg,
            threshold_deg=threshold_deg,
            max_harmonic=max_harmonic,
            period_s=period_s,
            name=name,
        )
    except InputError as exc:
        if exc.source is None:
            raise InputError(str(exc), source=samples.source) from exc
        raise


def _check_phase(x: np.ndarray) -> None:
    if x.ndim != 1 or x.shape[0] < MIN_SAMPLES:
        raise InputError(
            f"phase: expected at least {MIN_SAMPLES} samples in a 1-D array, got shape {x.shape}"
        )
    if not np.all(np.isfinite(x)) or x[0] < 0.0 or x[-1] >= 1.0:
        raise InputError("phase: expected values in [0, 1)")
    if np.any(np.diff(x) <= 0.0):
        raise InputError("phase: expected strictly increasing values")


def _periodic_resample(x: np.ndarray, y: np.ndarray, grid: np.ndarray) -> np.ndarray:
    from scipy.interpolate import CubicSpline  # only needed for non-uniform input

    xs = np.concatenate([x, [x[0] + 1.0]])
    ys = np.concatenate([y, y[:1]], axis=0)
    spline = CubicSpline(xs, ys, axis=0, bc_type="periodic")
    # grid points before x[0] are reached through periodicity
    return np.asarray(spline(np.where(grid < x[0], grid + 1.0, grid)), dtype=np.float64)


def load_curves_csv(path: str | Path) -> CurveSamples:
    """Read `phase,<channel>,...` (degrees). Lines starting with `#` and blank lines are skipped."""
    p = Path(path)
    src = str(p)
    try:
        # utf-8-sig: spreadsheets start a CSV with a byte-order mark, which is not part of `phase`
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"cannot read curves file: {exc.strerror}", source=src) from exc
    except UnicodeDecodeError as exc:
        raise InputError("curves file is not UTF-8 text", source=src) from exc
    return parse_curves_csv(text, src)


def parse_curves_csv(text: str, source: str) -> CurveSamples:
    lines = [
        (i, line)
        for i, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise InputError("empty curves file: expected a header `phase,<channel>,...`", source=source)

    header_no, header_line = lines[0]
    header = [cell.strip() for cell in next(csv.reader([header_line]))]
    if not header or header[0] != "phase":
        raise InputError(f"line {header_no}: first column must be `phase`, got {header[0]!r}", source=source)
    channels = header[1:]
    if not channels:
        raise InputError(f"line {header_no}: no channel columns after `phase`", source=source)
    seen: set[str] = set()
    for ch in channels:
        if ch not in names.gait_channels():
            raise InputError(
                f"line {header_no}: unknown channel column {ch!r} (expected {', '.join(names.gait_channels())})",
                source=source,
            )
        if ch in seen:
            raise InputError(f"line {header_no}: duplicate column {ch!r}", source=source)
        seen.add(ch)

    rows = lines[1:]
    values = np.empty((len(rows), len(header)), dtype=np.float64)
    for r, (line_no, line) in enumerate(rows):
        cells = [cell.strip() for cell in next(csv.reader([line]))]
        if len(cells) != len(header):
            raise InputError(
                f"line {line_no}: expected {len(header)} columns ({', '.join(header)}), got {len(cells)}",
                source=source,
            )
        for c, cell in enumerate(cells):
            try:
                v = float(cell)
            except ValueError:
                raise InputError(
                    f"line {line_no}: column {header[c]}: expected a number, got {cell!r}", source=source
                ) from None
            if not np.isfinite(v):
                raise InputError(
                    f"line {line_no}: column {header[c]}: expected a finite number, got {cell!r}",
                    source=source,
                )
            values[r, c] = v
        ph = values[r, 0]
        if not 0.0 <= ph < 1.0:
            raise InputError(f"line {line_no}: phase must be in [0, 1), got {ph!r}", source=source)
        if r > 0 and ph <= values[r - 1, 0]:
            raise InputError(
                f"line {line_no}: phase must increase strictly, got {ph!r} after {values[r - 1, 0]!r}",
                source=source,
            )
    if len(rows) < MIN_SAMPLES:
        last = rows[-1][0] if rows else header_no
        raise InputError(
            f"line {last}: too few rows: need at least {MIN_SAMPLES} samples, got {len(rows)}", source=source
        )
    return CurveSamples(
        phase=values[:, 0].copy(),
        angles_deg={ch: values[:, c + 1].copy() for c, ch in enumerate(channels)},
        source=source,
    )
