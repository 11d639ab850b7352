"""When each hoof lands and lifts in the simulation, and what its joint targets ask of it.

Why the duty factor sits at 0.53-0.56 whatever the fitness asks: for each gait (the default walk
of each age given, and the best gait of each run folder given), simulated at 1 ms for `--cycles`
cycles, prints per hoof, over the measured cycles:
- touchdown and lift-off in the hoof's own curve phase u (the gait's stance is u in [0, 0.62),
  data/walk_curves.md), medians over the cycles; on the ground = the duty factor's own contact
  (ground normal force above 2 % of body weight, gaps and blips under 20 ms removed);
- the *commanded* sole height at u = 0: the sole's lowest point with every joint at its target
  angle and the trunk where the simulation has it at that instant (0 = touching the floor); and
  the first u at which that commanded sole reaches the floor;
- the lag from the touchdown of the opposite hoof of the same pair (LF for RF, ...) to this
  hoof's lift-off, in cycles: the double support of the pair;
- the stance sweep: how far the sole centre moves back in the trunk's frame from touchdown to
  lift-off, as simulated and as the joint targets at those two instants put it (medians), and the
  duty factor times the stride (speed x period), which equals the sweep when the hoof does not
  slide (the trunk moves on by one sweep while the hoof is down).

With the hooves landing at the curve's touchdown and lifting as the opposite hoof takes the load,
the duty factor is 0.5 + that lag; a walking horse with duty 0.62 holds its pair's double
support for about 0.12 of the cycle. Since duty x stride = sweep, a walk at its Froude speed with
duty 0.62 needs a sweep of about 1.15 m (stride 1.85 m, data/walk_seed.toml's header).

Check (can fail): every hoof's double-support lag >= 0.05 cycles, the least that a duty factor of
0.55 (the walk checks' band) needs. Last line: `stance_timing_checks_passed=<n>/<hooves>`.

    python bench/stance_timing.py [--ages 10000,700] [RUN_DIR ...] [--cycles 10] [--calibration DIR]
        [--profile]

`--profile` also prints, for one fore and one hind hoof (LF, LH) of each gait, in bins of 0.05
of the hoof's curve phase over u in [0, 0.7): its ground normal force as a fraction of body
weight, and each joint of its limb minus its target (degrees, means over the measured cycles).
Joint minus target is what the spring-damper pushes against: for shoulder and hip a positive
value (more protracted than commanded) means the spring retracts the limb, which drives the
trunk on while the hoof is planted; a negative one late in stance means the trunk drags the limb
back past its targets.

`--calibration DIR` plays the default walks of another calibration (a folder holding
base_gait.toml and sd_base_range.toml, as `equigait calibrate --out` writes).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.gait import Gait
from equigait.physics.metrics import stance_contact
from equigait.physics.model import build_model
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import replay_walks  # noqa: E402

PARTNER = {"LF": "RF", "RF": "LF", "LH": "RH", "RH": "LH"}
MIN_LAG = 0.05  # duty 0.55 = 0.5 + 0.05
PROFILE_PER_CYCLE = 20  # --profile: curve-phase bins of 0.05
PROFILE_BINS = 14  # --profile: u in [0, 0.7), the stance (u < 0.62) and the start of the swing
PROFILE_HOOVES = ("LF", "LH")


def phase_profile(u: np.ndarray, values: np.ndarray, per_cycle: int, n_bins: int | None = None) -> np.ndarray:
    """Means of `values` (T, ...) in bins [k, k + 1) / per_cycle of the phase u (T,) in [0, 1), the
    first `n_bins` of them (default: the whole cycle); NaN for an empty bin. Returns (n_bins, ...).
    A u that np.mod rounds up to 1.0 counts in the last bin of the cycle."""
    bins = np.minimum((u * per_cycle).astype(int), per_cycle - 1)
    sums = np.zeros((per_cycle, *values.shape[1:]))
    np.add.at(sums, bins, values)
    count = np.bincount(bins, minlength=per_cycle).reshape(-1, *([1] * (values.ndim - 1)))
    with np.errstate(invalid="ignore"):  # an empty bin reads NaN
        return (sums / count)[: per_cycle if n_bins is None else n_bins]


def joint_minus_target_deg(
    model: mujoco.MjModel, qpos: np.ndarray, q_targets: np.ndarray, joints: list[str]
) -> np.ndarray:
    """(T, len(joints)) joint angle minus its target, degrees; q_targets = with_targets(...)."""
    adr = [int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]) for j in joints]
    return np.degrees((qpos - q_targets)[:, adr])


def edges(on: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sample indices of the touchdowns and of the lift-offs in a (T,) contact signal."""
    e = np.diff(on.astype(np.int8))
    return np.flatnonzero(e == 1) + 1, np.flatnonzero(e == -1) + 1


def sole_geoms(model: mujoco.MjModel) -> list[int]:
    """The sole geom of each hoof, order HOOVES."""
    return [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{names.hoof_body(h)}_sole") for h in names.HOOVES
    ]


def commanded_sole_height(model: mujoco.MjModel, qpos: np.ndarray, ctrl: np.ndarray) -> np.ndarray:
    """(T, 4) lowest sole corner height with the joints at their targets, the trunk as simulated."""
    data = mujoco.MjData(model)
    gids = sole_geoms(model)
    corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], dtype=np.float64)
    out = np.empty((len(qpos), len(gids)))
    for i, q in enumerate(with_targets(model, qpos, ctrl)):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for h, g in enumerate(gids):
            pts = data.geom_xpos[g] + (corners * model.geom_size[g]) @ data.geom_xmat[g].reshape(3, 3).T
            out[i, h] = pts[:, 2].min()
    return out


def trunk_frame_x(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """(T, 4) forward position of each sole's centre in the trunk's frame (x forward)."""
    data = mujoco.MjData(model)
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    gids = sole_geoms(model)
    out = np.empty((len(qpos), len(gids)))
    for i in range(len(qpos)):
        data.qpos[:] = qpos[i]
        mujoco.mj_kinematics(model, data)
        rot = data.xmat[trunk].reshape(3, 3)
        out[i] = ((data.geom_xpos[gids] - data.xpos[trunk]) @ rot)[:, 0]
    return out


def with_targets(model: mujoco.MjModel, qpos: np.ndarray, ctrl: np.ndarray) -> np.ndarray:
    """qpos rows with every actuated joint at its target (the free joint as simulated)."""
    jq = np.array([model.jnt_qposadr[model.actuator_trnid[a, 0]] for a in range(model.nu)])
    q = qpos.copy()
    q[:, jq] = ctrl
    return q


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="*", type=Path)
    ap.add_argument("--ages", default="10000,700")
    ap.add_argument("--cycles", type=float, default=10.0)
    ap.add_argument(
        "--calibration", type=Path, default=None, help="folder with base_gait.toml, sd_base_range.toml"
    )
    ap.add_argument(
        "--profile", action="store_true", help="also print load and joint minus target by curve phase"
    )
    a = ap.parse_args()
    profiles: list[str] = []
    ages = [float(x) for x in a.ages.split(",") if x]
    passed = total = 0
    print(
        "| gait | hoof | duty | touchdown u | lift-off u | commanded sole at u=0 cm | commanded landing u "
        "| pair double support (cycles) | sweep m, simulated / targets | duty x stride m |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    config = SimConfig(cycles=a.cycles, timestep=0.001)
    for label, spec, gait, kp, kv, _ in replay_walks(
        ages, a.runs, default_timestep=0.001, calibration=a.calibration
    ):
        res = simulate(spec, [gait], kp[None], kv[None], config, record_trajectory=True)
        traj = res.trajectory
        assert traj is not None
        if bool(res.metrics.fallen[0] or res.metrics.diverged[0]):
            print(f"| {label} | falls | | | | | | | | |")
            continue
        s, e = int(traj.start[0]), int(traj.end[0])
        t = traj.time[s:e]
        on = stance_contact(traj.hoof_force[:, :, :, 2], config, config.timestep, spec.mass_kg)[0, s:e]
        model = build_model(spec, kp=kp, kv=kv, timestep=config.timestep)
        qpos, ctrl = traj.qpos[0, s:e], traj.ctrl[0, s:e]
        zc = commanded_sole_height(model, qpos, ctrl)
        q_targets = with_targets(model, qpos, ctrl)
        x_sim, x_cmd = trunk_frame_x(model, qpos), trunk_frame_x(model, q_targets)
        stride = float(res.metrics.speed_mps[0]) * gait.period_s
        td_lo = [edges(on[:, h]) for h in range(len(names.HOOVES))]
        for h, hoof in enumerate(names.HOOVES):
            u = np.mod(t / gait.period_s - gait.limb_phases[hoof], 1.0)
            i_td, i_lo = td_lo[h]
            # each stance: a touchdown and its next lift-off
            stances = [(i, i_lo[i_lo > i][0]) for i in i_td if np.any(i_lo > i)]
            # the partner's touchdowns; lag = this hoof's next lift-off after each
            t_on, t_off = t[td_lo[names.HOOVES.index(PARTNER[hoof])][0]], t[i_lo]
            lags = [float(t_off[t_off > x][0] - x) / gait.period_s for x in t_on if np.any(t_off > x)]
            lag = float(np.median(lags)) if lags else float("nan")
            prof = phase_profile(u, zc[:, h], per_cycle=200)
            land = np.flatnonzero(prof[:100] <= 0.0)
            sweeps = [
                float(np.median([xs[i] - xs[j] for i, j in stances])) if stances else float("nan")
                for xs in (x_sim[:, h], x_cmd[:, h])
            ]
            ok = bool(np.isfinite(lag) and lag >= MIN_LAG)
            passed += ok
            total += 1
            print(
                f"| {label} | {hoof} | {on[:, h].mean():.3f} | {np.median(u[i_td]):.3f} | {np.median(u[i_lo]):.3f} "
                f"| {100 * prof[0]:.1f} | {(land[0] + 0.5) / 200 if land.size else float('nan'):.3f} "
                f"| {lag:.3f}{'' if ok else ' (< 0.05)'} | {sweeps[0]:.3f} / {sweeps[1]:.3f} "
                f"| {on[:, h].mean() * stride:.3f} |"
            )
        if a.profile:
            profiles += profile_lines(
                label,
                model,
                gait,
                t,
                qpos,
                q_targets,
                traj.hoof_force[0, s:e, :, 2] / (spec.mass_kg * -model.opt.gravity[2]),
            )
    print("\n".join(profiles))
    print(f"stance_timing_checks_passed={passed}/{total}")


def profile_lines(
    label: str,
    model: mujoco.MjModel,
    gait: Gait,
    t: np.ndarray,
    qpos: np.ndarray,
    q_targets: np.ndarray,
    load_bw: np.ndarray,
) -> list[str]:
    lines = []
    for hoof in PROFILE_HOOVES:
        side, limb = names.HOOF_OF[hoof]
        joints = [f"{names.limb_prefix(side, limb)}_{j}" for j in names.limb_joints(limb)]
        u = np.mod(t / gait.period_s - gait.limb_phases[hoof], 1.0)
        load = phase_profile(u, load_bw[:, names.HOOVES.index(hoof)], PROFILE_PER_CYCLE, PROFILE_BINS)
        dev = phase_profile(
            u, joint_minus_target_deg(model, qpos, q_targets, joints), PROFILE_PER_CYCLE, PROFILE_BINS
        )
        head = " | ".join(names.limb_joints(limb))
        lines += [
            "",
            f"{label} {hoof}: load and joint minus target by curve phase",
            f"| u | load (body weight) | {head} |",
        ]
        lines.append("|---|---|" + "---|" * len(joints))
        for i in range(len(load)):
            cells = " | ".join(f"{d:+.1f}" for d in dev[i])
            lines.append(f"| {i / PROFILE_PER_CYCLE:.2f} | {load[i]:.2f} | {cells} |")
    return lines


if __name__ == "__main__":
    main()
