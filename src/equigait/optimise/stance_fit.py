"""Fit a gait's limb curves to the model's own limbs so the stance hooves can stay put.

The walk seed's curves are a reconstruction from published peak angles and timings (data/
walk_curves.md); played on this model's segments, its trunk-fixed hoof paths (physics/hoof_path.py)
do not describe a steady walk: the fore sole sweeps 0.70 m back during the stance and the hind only
0.59 m, and the fore sole rises and falls 10 cm while it should be on the ground. In a walk every
loaded hoof stays put while the trunk moves on, so such a gait makes the limbs of one stance fight
through the ground; the optimiser then finds gaits that walk by sliding their hooves.

`fit_stance` changes each limb channel's curve (offset and harmonics 1..H, the same curve family
the gait uses) by weighted least squares, trunk held at its standing pose:
- during the stance (curve phase u in [0, duty), walk_curves.md's convention) the sole moves
  straight back at `speed` relative to the trunk (its sweep is speed x duty x period), at one
  height (the trunk may sit `dz` lower or higher than in square standing, one dz for all limbs so
  the trunk stays level), flat over the first 80 % of the stance (the heel lifts at breakover);
- in mid swing the sole clears its stance level by at least `clearance_m`;
- every joint stays inside its range (less a 2 degree margin), and each curve stays close to the
  one it starts from: the angle error is weighted 1 / `sigma_angle_deg`, so the published peaks
  move only as far as the stance needs.
Residual scales (`sigma_*`) say how much of one is worth how much of another; defaults [ESTIMATE]:
1 cm of sweep error, 0.5 cm of height error, 3 degrees of sole tilt and `sigma_angle_deg` (6) of
curve change cost the same.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np
from scipy.optimize import least_squares

from equigait.anatomy import names
from equigait.gait.model import Curve, Gait, Term
from equigait.physics.hoof_path import (
    LimbPath,
    StanceSummary,
    limb_joint_names,
    limb_paths,
    stance_summary,
    stand_data,
)

FIT_HOOVES = ("LF", "LH")  # right limbs share the left limbs' channel curves, half a cycle apart


@dataclass(frozen=True)
class StanceFitConfig:
    duty_factor: float = 0.62  # walk_curves.md: stance is u in [0, 0.62)
    harmonics: int = 5
    samples: int = 100
    sigma_angle_deg: float = 6.0
    sigma_x_m: float = 0.01
    sigma_z_m: float = 0.005
    sigma_pitch_deg: float = 3.0
    sigma_clearance_m: float = 0.005
    clearance_m: float = 0.06
    min_term_deg: float = 1.0  # harmonics smaller than this are dropped (the seed's Fourier threshold)
    max_evaluations: int = 400


@dataclass(frozen=True)
class StanceFit:
    gait: Gait
    before: dict[str, StanceSummary]  # per fitted hoof
    after: dict[str, StanceSummary]
    trunk_drop_m: float  # dz: stance sole level relative to square standing (> 0: legs more flexed)
    target_sweep_m: float
    cost: float


def _basis(phase: np.ndarray, harmonics: int) -> np.ndarray:
    h = np.arange(1, harmonics + 1)
    arg = 2.0 * np.pi * np.outer(phase, h)
    return np.concatenate([np.ones((phase.size, 1)), np.sin(arg), np.cos(arg)], axis=1)


def _curve_of(coeffs: np.ndarray, harmonics: int, min_term_deg: float) -> Curve:
    terms = []
    for h in range(1, harmonics + 1):
        a, b = float(coeffs[h]), float(coeffs[harmonics + h])
        amp = float(np.hypot(a, b))
        if amp >= min_term_deg:
            # a sin x + b cos x = A sin(x + p), A cos p = a, A sin p = b
            terms.append(
                Term(amplitude_deg=amp, harmonic=float(h), phase_rad=float(np.arctan2(b, a)), kind="sin")
            )
    return Curve(offset_deg=float(coeffs[0]), terms=tuple(terms))


def fit_stance(
    model: mujoco.MjModel,
    gait: Gait,
    *,
    speed_mps: float,
    config: StanceFitConfig | None = None,
    hooves: tuple[str, ...] = FIT_HOOVES,
) -> StanceFit:
    """The gait with its limb curves fitted for a steady stance at `speed_mps` (see module doc).
    `hooves`: the limbs whose curves are fitted, of FIT_HOOVES (e.g. ("LH",): the hind limb to
    a sweep of the fore limb's, the fore curves kept)."""
    if not hooves or any(h not in FIT_HOOVES for h in hooves):
        raise ValueError(f"hooves: expected some of {FIT_HOOVES}, got {hooves!r}")
    cfg = config or StanceFitConfig()
    n, nh = cfg.samples, cfg.harmonics
    phase = np.arange(n) / n
    basis = _basis(phase, nh)
    joints = {h: limb_joint_names(h) for h in hooves}
    channels = [names.channel_of_joint(j) for h in hooves for j in joints[h]]
    start = np.stack([gait.curve(c).evaluate_deg(phase) for c in channels])  # (C, N)
    coeffs0 = np.linalg.lstsq(basis, start.T, rcond=None)[0].T  # (C, 2H+1)
    lo = np.empty(len(channels))
    hi = np.empty(len(channels))
    for i, j in enumerate(j for h in hooves for j in joints[h]):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        lo[i], hi[i] = np.degrees(model.jnt_range[jid]) + np.array([2.0, -2.0])

    sweep = speed_mps * cfg.duty_factor * gait.period_s
    stance = phase < cfg.duty_factor
    inner = (phase > 0.03) & (phase < cfg.duty_factor - 0.03)
    flat = (phase > 0.03) & (phase < 0.8 * cfg.duty_factor)
    swing_mid = (phase > cfg.duty_factor + 0.1) & (phase < 0.9)
    back = sweep * (0.5 - phase / cfg.duty_factor)  # straight back at constant speed, centred

    data = stand_data(model)  # one MjData for every evaluation of the fit

    def paths(coeffs: np.ndarray) -> dict[str, LimbPath]:
        angles = coeffs @ basis.T  # (C, N)
        out: dict[str, LimbPath] = {}
        for h in hooves:
            rows = [channels.index(names.channel_of_joint(j)) for j in joints[h]]
            out[h] = limb_paths(model, dict(zip(joints[h], angles[rows], strict=True)), phase, h, data)
        return out

    nc = coeffs0.size

    def residuals(x: np.ndarray) -> np.ndarray:
        coeffs = x[:nc].reshape(coeffs0.shape)
        dz = x[nc]
        mid = x[nc + 1 :]
        angles = coeffs @ basis.T
        parts = []
        for k, path in enumerate(paths(coeffs).values()):
            level = path.standing_z_m + dz
            parts += [
                ((path.x_m - (mid[k] + back)) / cfg.sigma_x_m)[inner],
                ((path.z_m - level) / cfg.sigma_z_m)[inner],
                (path.pitch_deg / cfg.sigma_pitch_deg)[flat],
                (np.minimum(0.0, path.z_m - level - cfg.clearance_m) / cfg.sigma_clearance_m)[swing_mid],
            ]
        parts.append(((angles - start) / cfg.sigma_angle_deg).ravel())
        parts.append((np.maximum(0.0, angles - hi[:, None]) + np.maximum(0.0, lo[:, None] - angles)).ravel())
        return np.concatenate(parts)

    before = paths(coeffs0)
    x_mid0 = [float(np.mean(p.x_m[stance])) for p in before.values()]
    x0 = np.concatenate([coeffs0.ravel(), [0.0], x_mid0])
    sol = least_squares(residuals, x0, method="trf", x_scale="jac", max_nfev=cfg.max_evaluations)
    coeffs = sol.x[:nc].reshape(coeffs0.shape)
    curves = dict(gait.curves)
    for c, co in zip(channels, coeffs, strict=True):
        curves[c] = _curve_of(co, nh, cfg.min_term_deg)
    fitted = replace(gait, curves=curves, name=f"{gait.name}_stance_fit")
    after = paths(
        np.stack(
            [np.linalg.lstsq(basis, fitted.curve(c).evaluate_deg(phase), rcond=None)[0] for c in channels]
        )
    )
    return StanceFit(
        gait=fitted,
        before={h: stance_summary(p, cfg.duty_factor) for h, p in before.items()},
        after={h: stance_summary(p, cfg.duty_factor) for h, p in after.items()},
        trunk_drop_m=float(sol.x[nc]),
        target_sweep_m=float(sweep),
        cost=float(sol.cost),
    )
