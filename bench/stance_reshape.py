"""Reshape chosen hooves' commanded sole height over a window of their curve phase, and replay.

The default walk of `--age` is simulated at 1 ms; at each sample of the measured cycles, with the
trunk where the simulation has it and every joint at its target, each chosen hoof's sole is moved
towards `--height` (m; 0 = the floor) over the window `--window A:B` of its curve phase (linear
ramps of `--ramp` either side; B - A + ramp < 0.5). The move is made by the limb's joints below the shoulder / hip
(the proximal joint is kept, so the limb's swing is kept), solved by damped least squares on the
sole's horizontal position, height and pitch (the height moves, the other two stay; pitch
weighted `--pitch-weight` per radian against metres). The corrections are averaged by curve phase
over the cycles and both limbs of the pair, scaled by `--step`, added to the curves and refitted
with harmonics 1-8 (amplitudes >= 0.3 deg).

The reshaped gait is written to `--out` (a gait TOML for `equigait simulate --gait` or
`equigait calibrate --start-gait`) and both gaits are replayed for 20 cycles. Check (can fail):
every reshaped hoof reaches the walk checks' duty band (>= 0.55) with planted duty >= 0.50 and
slip <= 3 cm. Last line: `reshape_passes=yes|no`.

    python bench/stance_reshape.py [--age 10000] [--hooves LF,RF] [--window=-0.03:0.08]
        [--height -0.005] [--ramp 0.04] [--step 0.5] [--out reshaped.toml] [--calibration DIR]

The fore landing of bench/results/stance_sweep_2026-12-20.md is the default.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np

from equigait.anatomy import build_spec, names
from equigait.gait import Gait
from equigait.gait.fourier import fit_curves
from equigait.gait.io import save_gait
from equigait.optimise.default_walk import default_walk
from equigait.physics.model import build_model
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import calibration_files  # noqa: E402
from stance_timing import sole_geoms, with_targets  # noqa: E402

BINS = 200
DAMPING = 1e-3  # rad^2 per m^2 of residual: keeps the corrections small where the limb is straight


def window_weight(u: np.ndarray, a: float, b: float, ramp: float) -> np.ndarray:
    """1 over curve phase [a, b], linear ramps of `ramp` either side, 0 beyond (u and a, b cyclic)."""
    x = np.mod(u - a + 0.5, 1.0) - 0.5  # phase after a, in (-0.5, 0.5]
    return np.clip((x + ramp) / ramp, 0.0, 1.0) * np.clip((b - a + ramp - x) / ramp, 0.0, 1.0)


def corrections(
    model: mujoco.MjModel,
    gait: Gait,
    time: np.ndarray,
    qpos: np.ndarray,
    ctrl: np.ndarray,
    hooves: list[str],
    window: tuple[float, float, float],
    height: float,
    pitch_weight: float,
) -> dict[str, np.ndarray]:
    """Mean joint-target change (degrees) per channel and curve-phase bin."""
    data = mujoco.MjData(model)
    commanded = with_targets(model, qpos, ctrl)
    soles = sole_geoms(model)
    rw = np.array([1.0, 1.0, pitch_weight])
    acc: dict[str, np.ndarray] = {}
    cnt: dict[str, np.ndarray] = {}
    for hoof in hooves:
        side, limb = names.HOOF_OF[hoof]
        joints = [f"{names.limb_prefix(side, limb)}_{j}" for j in names.limb_joints(limb)]
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints]
        dof = np.array([model.jnt_dofadr[j] for j in jid])[1:]  # below the shoulder / hip
        geom = soles[names.HOOVES.index(hoof)]
        body, half = model.geom_bodyid[geom], model.geom_size[geom][2]
        u = np.mod(time / gait.period_s - gait.limb_phases[hoof], 1.0)
        w = window_weight(u, *window)
        dq = np.zeros((len(time), len(joints)))
        jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        for i in np.flatnonzero(w > 0):
            data.qpos[:] = commanded[i]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            sole = data.geom_xpos[geom] + data.geom_xmat[geom].reshape(3, 3) @ np.array([0.0, 0.0, -half])
            mujoco.mj_jac(model, data, jacp, jacr, sole, body)
            jac = np.stack([jacp[0, dof], jacp[2, dof], jacr[1, dof]]) * rw[:, None]
            r = np.array([0.0, w[i] * (height - sole[2]), 0.0]) * rw
            dq[i, 1:] = np.linalg.solve(jac.T @ jac + DAMPING * np.eye(len(dof)), jac.T @ r)
        b = np.minimum((u * BINS).astype(int), BINS - 1)
        for k, j in enumerate(joints):
            ch = names.channel_of_joint(j)
            np.add.at(acc.setdefault(ch, np.zeros(BINS)), b, dq[:, k])
            np.add.at(cnt.setdefault(ch, np.zeros(BINS)), b, 1.0)
    return {ch: np.degrees(acc[ch] / np.maximum(cnt[ch], 1.0)) for ch in acc}


def row(label: str, m, i: int, hooves: list[str]) -> tuple[str, bool]:  # type: ignore[no-untyped-def]
    if bool(m.fallen[i] or m.diverged[i]):
        return f"| {label} | falls | | | | |", False
    idx = [names.HOOVES.index(h) for h in hooves]
    duty, planted = np.asarray(m.duty_factors[i]), np.asarray(m.planted_duty_factors[i])
    slip = np.asarray(m.slip_per_stance_m[i])
    ok = bool(np.all(duty[idx] >= 0.55) and np.all(planted[idx] >= 0.50) and np.all(slip[idx] <= 0.03))
    f = " ".join
    return (
        f"| {label} | {m.speed_mps[i]:.3f} | {f(f'{d:.3f}' for d in duty)} | {f(f'{p:.2f}' for p in planted)} "
        f"| {f(f'{100 * s:.1f}' for s in slip)} | {m.peak_hoof_load_n_per_kg[i][0]:.1f} |",
        ok,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--age", type=float, default=10000.0)
    ap.add_argument("--hooves", default="LF,RF")
    ap.add_argument("--window", default="-0.03:0.08")
    ap.add_argument("--height", type=float, default=-0.005)
    ap.add_argument("--ramp", type=float, default=0.04)
    ap.add_argument("--step", type=float, default=0.5)
    ap.add_argument("--pitch-weight", type=float, default=0.2)
    ap.add_argument("--cycles", type=float, default=10.0)
    ap.add_argument("--out", type=Path, default=Path("reshaped.toml"))
    ap.add_argument(
        "--calibration", type=Path, default=None, help="folder with base_gait.toml, sd_base_range.toml"
    )
    a = ap.parse_args()
    hooves = a.hooves.split(",")
    lo, hi = (float(x) for x in a.window.split(":"))
    spec = build_spec(a.age)
    files = calibration_files(a.calibration)
    w = default_walk(spec, **files)
    config = SimConfig(cycles=a.cycles, timestep=0.001)
    res = simulate(spec, [w.gait], w.kp[None], w.kv[None], config, record_trajectory=True)
    traj = res.trajectory
    assert traj is not None
    s, e = int(traj.start[0]), int(traj.end[0])
    model = build_model(spec, kp=w.kp, kv=w.kv, timestep=config.timestep)
    dq = corrections(
        model, w.gait, traj.time[s:e], traj.qpos[0, s:e], traj.ctrl[0, s:e], hooves,
        (lo, hi, a.ramp), a.height, a.pitch_weight,
    )  # fmt: skip
    x = (np.arange(BINS) + 0.5) / BINS
    curves = {ch: w.gait.curve(ch).evaluate_deg(x) + a.step * d for ch, d in dq.items()}
    fit = fit_curves(x, curves, threshold_deg=0.3, max_harmonic=8, period_s=w.gait.period_s,
                     limb_phases=w.gait.limb_phases)  # fmt: skip
    reshaped = replace(w.gait, curves={**w.gait.curves, **fit.gait.curves})
    save_gait(
        reshaped, a.out, header=f"bench/stance_reshape.py {a.hooves} {a.window} {a.height} step {a.step}"
    )
    for ch, d in dq.items():
        print(f"{ch}: largest change {a.step * np.abs(d).max():.1f} deg")
    m = simulate(
        spec,
        [w.gait, reshaped],
        np.stack([w.kp, w.kp]),
        np.stack([w.kv, w.kv]),
        SimConfig(cycles=20, timestep=0.001),
    ).metrics
    print("| gait | speed m/s | duty LF RF LH RH | planted | slip cm | fore load N/kg |")
    print("|---|---|---|---|---|---|")
    print(row(f"default walk {a.age:g} d", m, 0, hooves)[0])
    line, ok = row("reshaped", m, 1, hooves)
    print(line)
    print(f"written: {a.out}")
    print(f"reshape_passes={'yes' if ok else 'no'}")


if __name__ == "__main__":
    main()
