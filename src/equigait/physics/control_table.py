"""Joint targets of a whole batch of gaits over a whole run, in one vectorised pass.

`gait.targets` evaluates one gait joint by joint. Here every term is rewritten with the angle
addition rule, sin(w t + c) = sin(w t) cos(c) + cos(w t) sin(c), so the time-dependent part only
depends on (candidate, harmonic) and the per-joint part is a small coefficient matrix:

    target[b, t, j] = offset[b, j] + S[b, t, :] @ Mc[b, :, j] + C[b, t, :] @ Ms[b, :, j]

with S, C the sines and cosines of each candidate's distinct harmonics. The only Python loops walk
the gait terms (data, not time steps).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from equigait.anatomy import names
from equigait.gait.model import Gait, joint_phase


def _coefficients(
    gaits: Sequence[Gait], joints: Sequence[str]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(offset (B, nj) deg, harmonics (B, H), Mc (B, H, nj) deg, Ms (B, H, nj) deg)."""
    per_gait: list[tuple[list[float], dict[tuple[int, int], tuple[float, float]]]] = []
    for gait in gaits:
        harmonics: list[float] = []
        coeff: dict[tuple[int, int], tuple[float, float]] = {}
        for j, joint in enumerate(joints):
            curve = gait.curve(names.channel_of_joint(joint))
            shift = joint_phase(gait, joint)
            for term in curve.terms:
                h = float(term.harmonic)
                if h not in harmonics:
                    harmonics.append(h)
                u = harmonics.index(h)
                # the limb phase shifts the argument: w (t/T - shift) + p; cos is sin shifted by pi/2
                c = -2.0 * np.pi * h * shift + term.phase_rad + (0.5 * np.pi if term.kind == "cos" else 0.0)
                mc, ms = coeff.get((u, j), (0.0, 0.0))
                coeff[(u, j)] = (mc + term.amplitude_deg * np.cos(c), ms + term.amplitude_deg * np.sin(c))
        per_gait.append((harmonics, coeff))
    nb, nj = len(gaits), len(joints)
    nh = max(1, max(len(h) for h, _ in per_gait))
    offset = np.array([[g.curve(names.channel_of_joint(j)).offset_deg for j in joints] for g in gaits])
    harm = np.zeros((nb, nh))
    mc_arr = np.zeros((nb, nh, nj))
    ms_arr = np.zeros((nb, nh, nj))
    for b, (harmonics, coeff) in enumerate(per_gait):
        harm[b, : len(harmonics)] = harmonics
        for (u, j), (mc, ms) in coeff.items():
            mc_arr[b, u, j] = mc
            ms_arr[b, u, j] = ms
    return offset.reshape(nb, nj), harm, mc_arr, ms_arr


def batch_targets(
    gaits: Sequence[Gait],
    joints: Sequence[str],
    times: np.ndarray,
    *,
    ramp_s: np.ndarray | None = None,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Targets in radians, shape (B, len(times), len(joints)).

    ramp_s (B,): blend from standing (q = 0) into the gait with a smoothstep over the first ramp_s[b]
    seconds of each candidate, so no gait starts with a jump in its targets.
    out: optional C-contiguous (B, T, nj) buffer to write into (the rollout's control buffer).
    """
    t = np.asarray(times, dtype=np.float64)
    offset, harm, mc, ms = _coefficients(gaits, joints)
    nb, nh, nj = mc.shape
    periods = np.array([g.period_s for g in gaits], dtype=np.float64)
    # one basis [sin, cos, 1]; degrees -> radians folded into the coefficients
    coef = np.concatenate([mc, ms, offset[:, None, :]], axis=1) * (np.pi / 180.0)
    basis = np.empty((nb, t.shape[0], 2 * nh + 1))
    arg = (2.0 * np.pi) * (harm / periods[:, None])[:, None, :] * t[None, :, None]  # (B, T, H)
    np.sin(arg, out=basis[:, :, :nh])
    np.cos(arg, out=basis[:, :, nh : 2 * nh])
    basis[:, :, 2 * nh] = 1.0
    if out is None:
        out = np.empty((nb, t.shape[0], nj), dtype=np.float64)
    # einsum without `optimize` runs numpy's own C loop, not BLAS: BLAS sums in an order that
    # depends on its thread count, so a candidate's controls (and its whole run) would differ in
    # the last bits between a 1-thread worker (process pool, Ray) and the main process.
    np.einsum("bth,bhj->btj", basis, coef, out=out, optimize=False)
    if ramp_s is not None:
        ramp = np.asarray(ramp_s, dtype=np.float64)
        n_ramp = int(np.searchsorted(t, ramp.max(initial=0.0), side="right"))
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.clip(t[None, :n_ramp] / ramp[:, None], 0.0, 1.0)
        x[ramp <= 0] = 1.0
        out[:, :n_ramp] *= (x * x * (3.0 - 2.0 * x))[:, :, None]
    return out
