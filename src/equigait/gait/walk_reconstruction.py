"""RECONSTRUCTED walk joint-angle curves: the stand-in for the digitised plots of the paper's ref. [8].

No tabulated walk curves or Fourier coefficients were found (equine-data.md §4.1, "Not found"), so
each channel is rebuilt from published peak values and timings as a small set of keyframes
(phase, degrees), joined by a periodic monotone cubic (Fritsch-Butland PCHIP), which passes through
every keyframe, never overshoots, and makes every local extremum a keyframe. This module writes
`data/walk_curves.csv`; `equigait gait fit` / `seed.fit_seed` turn that into the walk seed gait.

Conventions (ARCHITECTURE.md): degrees relative to square standing, q > 0 = flexion (protraction
for shoulder and hip, lowering for neck and head). Each limb channel is over ITS OWN stride with
phase 0 = that limb's hoof contact; the Gait's limb phases shift it per hoof. Neck and head use the
gait's phase 0 (LH contact).

Timing (equine-data.md "Gaps" items 4-5, all [ESTIMATE]): duty factor 0.62, so stance is
[0, 0.62) and swing [0.62, 1); mid-swing 0.81; distal joints (carpus, fetlocks, stifle, tarsus,
coffins) peak in flexion at mid-swing 0.81; elbow and hip "late in swing" (TWH), 0.87 and 0.90;
shoulder protraction peaks just before contact, 0.92; fetlock peak extension at mid-stance 0.31,
the fore fetlock with the double extension peak (222 and 221 deg, TWH) placed at 25 % and 75 % of
stance (0.155, 0.465) where the two walk vertical-force peaks fall; stifle, tarsus and coffin flex
slightly in early stance (Back et al. 1995, trot). In stance the limb retracts (shoulder and hip
negative) and the fetlocks extend (negative).

Ranges of motion (max - min of each curve): carpus 54, fore fetlock 45, hind fetlock 60, tarsus 40,
elbow 45, hip 23 (Nicodemus & Holt 2006, TWH yearlings, sourced); shoulder 25 and stifle 35
("Gaps" item 5, assumed); coffins 25 fore / 22 hind and the neck/head nod (+-3 / +-2 deg, twice
per stride, lowest at each forelimb's mid-stance, gait phases 0.06 and 0.56) are [ESTIMATE]s with
no source. Where each range sits relative to standing uses the standing-angle estimates of "Gaps"
item 3 against the TWH peak values (e.g. elbow standing ~145 deg vs stance peak 154 -> -9).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from equigait.anatomy import names

DUTY_FACTOR = 0.62
N_SAMPLES = 100
DECIMALS = 2  # digitising precision of the CSV, degrees

# channel -> ((phase, degrees), ...), phases in [0, 1) ascending.
KEYFRAMES: Mapping[str, tuple[tuple[float, float], ...]] = MappingProxyType(
    {
        "neck": ((0.06, 3.0), (0.31, -3.0), (0.56, 3.0), (0.81, -3.0)),
        "head": ((0.06, 2.0), (0.31, -2.0), (0.56, 2.0), (0.81, -2.0)),
        # protracted at contact, retracts through stance, most retracted at lift-off
        "fore_shoulder": ((0.60, -12.0), (0.92, 13.0)),
        # standing ~145 deg; stance peak extension 154 (-9), swing peak flexion 109 (+36)
        "fore_elbow": ((0.0, 0.0), (0.45, -9.0), (0.87, 36.0)),
        # standing 180; stance 185 (-5), locked through stance, 54 deg flexion range
        "fore_carpus": ((0.30, -5.0), (0.60, -2.0), (0.81, 49.0), (0.97, -1.0)),
        # double extension peak in stance, dip at mid-stance, 45 deg range
        "fore_fetlock": (
            (0.0, 3.0),
            (0.155, -12.0),
            (0.31, -9.0),
            (0.465, -11.5),
            (0.62, 2.0),
            (0.81, 33.0),
            (0.95, 5.0),
        ),
        "fore_coffin": ((0.10, 4.0), (0.50, -6.0), (0.78, 19.0), (0.97, -1.0)),
        # standing ~105 deg; stance 111 (-8 incl. pelvis), swing 88 (+15), 23 deg range
        "hind_hip": ((0.60, -8.0), (0.90, 15.0)),
        # early-stance flexion, extension to late stance, synchronous swing flexion with the hock
        "hind_stifle": ((0.12, 4.0), (0.50, -7.0), (0.81, 28.0), (0.98, -1.0)),
        "hind_hock": ((0.12, 5.0), (0.52, -10.0), (0.81, 30.0), (0.98, -1.0)),
        # single extension peak at mid-stance, 60 deg range
        "hind_fetlock": ((0.0, 3.0), (0.31, -12.0), (0.62, 5.0), (0.81, 48.0), (0.95, 6.0)),
        "hind_coffin": ((0.10, 4.0), (0.50, -5.0), (0.78, 17.0), (0.97, -1.0)),
    }
)


def periodic_pchip(knots_x: np.ndarray, knots_y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Monotone piecewise cubic through (knots_x, knots_y), periodic with period 1."""
    kx = np.asarray(knots_x, dtype=np.float64)
    ky = np.asarray(knots_y, dtype=np.float64)
    # one wrapped knot each side makes the end slopes see their periodic neighbours
    px = np.concatenate([[kx[-1] - 1.0], kx, [kx[0] + 1.0]])
    py = np.concatenate([[ky[-1]], ky, [ky[0]]])
    h = np.diff(px)
    d = np.diff(py) / h
    h0, h1, d0, d1 = h[:-1], h[1:], d[:-1], d[1:]
    w0, w1 = 2.0 * h1 + h0, h1 + 2.0 * h0
    same_sign = d0 * d1 > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        m = np.where(same_sign, (w0 + w1) / (w0 / d0 + w1 / d1), 0.0)
    slopes = np.concatenate([m, m[:1]])  # knots kx[0..n-1] then kx[0] + 1

    xs = np.asarray(x, dtype=np.float64)
    u = np.mod(xs - kx[0], 1.0) + kx[0]  # into [kx[0], kx[0] + 1)
    ex = np.concatenate([kx, [kx[0] + 1.0]])
    ey = np.concatenate([ky, ky[:1]])
    i = np.clip(np.searchsorted(ex, u, side="right") - 1, 0, kx.shape[0] - 1)
    hi = ex[i + 1] - ex[i]
    t = (u - ex[i]) / hi
    t2, t3 = t * t, t * t * t
    return (
        (2 * t3 - 3 * t2 + 1) * ey[i]
        + (t3 - 2 * t2 + t) * hi * slopes[i]
        + (-2 * t3 + 3 * t2) * ey[i + 1]
        + (t3 - t2) * hi * slopes[i + 1]
    )


def reconstruct(n_samples: int = N_SAMPLES) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(phase, channel -> degrees) on the uniform grid i / n_samples, channels in names order."""
    phase = np.arange(n_samples, dtype=np.float64) / n_samples
    curves = {}
    for ch in names.gait_channels():
        kx, ky = np.array(KEYFRAMES[ch]).T
        curves[ch] = periodic_pchip(kx, ky, phase)
    return phase, curves


CSV_HEADER = """\
# RECONSTRUCTION, NOT MEASURED DATA. Walk joint-angle curves of a ~538 kg warmblood over one stride,
# rebuilt by equigait.gait.walk_reconstruction from published ranges of motion and peak timings
# (Nicodemus & Holt 2006 TWH yearlings; Back et al. 1995; equine-data.md section 4.1 and
# "Gaps" items 3-5: duty factor 0.62, peak flexion at mid-swing 0.81, elbow/hip late swing,
# fetlock extension at mid-stance 0.31). Shoulder/stifle ranges are assumed; coffin and neck/head
# curves are pure [ESTIMATE]s. See walk_curves.md.
# Degrees relative to square standing; q > 0 = flexion (protraction for shoulder/hip, lowering for
# neck/head). Limb channels: phase 0 = that limb's own hoof contact. Neck/head: phase 0 = LH contact.
"""


def curves_csv_text(n_samples: int = N_SAMPLES) -> str:
    """The text of the shipped `data/walk_curves.csv`."""
    phase, curves = reconstruct(n_samples)
    channels = list(curves)
    lines = [CSV_HEADER.rstrip("\n"), ",".join(["phase", *channels])]
    for i, ph in enumerate(phase):
        # + 0.0 turns a rounded -0.0 into 0.0
        cells = [f"{ph:.4f}"] + [
            f"{round(float(curves[ch][i]), DECIMALS) + 0.0:.{DECIMALS}f}" for ch in channels
        ]
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"
