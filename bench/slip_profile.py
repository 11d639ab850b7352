"""Where in the stance a hoof slides, which way, and whether the figure has converged in the timestep.

For each gait (the default walk of each `--ages` horse, and the best gait of any run directories
given), replays it nominally at each of `--timesteps` and, per hoof, over the complete stances of
the measured window (the metrics' own loaded-and-debounced stances), prints:

- slip: median over stances of the contact point's horizontal path while loaded, the metric
  `slip_per_stance_m` (recomputed here from the recorded states; the bench checks it agrees);
- net: median distance from where the contact point landed to where it lifted off; excursion: the
  furthest it slid from its touchdown spot during the stance. A slip well above both is contact-point
  vibration (back and forth), not a slide;
- by fifths of the stance: the share of the slip in each fifth; drag vx: mean forward velocity of the
  contact point in the last fifth (m/s, + forward: the hoof is dragged forward before it unloads).

    python bench/slip_profile.py [RUN_DIR ...] [--ages 365,10000] [--timesteps 0.002,0.001,0.0005]
        [--cycles 8]

Check (can fail): the slip of every hoof at the run's own timestep (2 ms for a default walk; the
coarsest given if that is not among them) is within 1 cm of its slip at the finest, i.e. the run's
slip figure is the walk's and not its timestep's. Last line:
slip_converged=<passed>/<total>.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.gait import Gait
from equigait.optimise.config import LEGACY_TIMESTEP_S
from equigait.physics.metrics import stance_contact
from equigait.physics.model import build_model
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig
from equigait.physics.walk_metrics import contact_point_speed

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import replay_walks  # noqa: E402

CONVERGED_M = 0.01


def _sensor(model: mujoco.MjModel, name: str) -> slice:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
    a = int(model.sensor_adr[i])
    return slice(a, a + int(model.sensor_dim[i]))


def profile(spec, gait: Gait, kp: np.ndarray, kv: np.ndarray, config: SimConfig) -> dict:  # type: ignore[no-untyped-def]
    """Per hoof: slip (metric), its recomputation, net, excursion, fifths, drag vx."""
    res = simulate(spec, [gait], kp[None], kv[None], config, record_trajectory=True)
    tr = res.trajectory
    assert tr is not None
    model = build_model(spec, kp=kp, kv=kv, timestep=config.timestep, friction=config.friction)
    data = mujoco.MjData(model)
    start, end = int(tr.start[0]), int(tr.end[0])
    n = end + 1
    nh = len(names.HOOVES)
    touch = np.zeros((n, nh))
    vel = np.zeros((n, nh, 2))
    speed = np.zeros((n, nh))
    sl = {
        h: [
            _sensor(model, s)
            for s in (
                names.touch_sensor(h),
                names.hoof_contact_sensor(h),
                names.hoof_pos_sensor(h),
                names.hoof_linvel_sensor(h),
                names.hoof_angvel_sensor(h),
            )
        ]
        for h in names.HOOVES
    }
    for k in range(n):
        data.qpos[:], data.qvel[:] = tr.qpos[0, k], tr.qvel[0, k]
        data.ctrl[:] = tr.ctrl[0, k]
        mujoco.mj_forward(model, data)
        sd = data.sensordata
        for j, h in enumerate(names.HOOVES):
            t_, c_, p_, v_, w_ = sl[h]
            touch[k, j] = sd[t_][0]
            cp, pos, lv, av = sd[c_][3:6], sd[p_], sd[v_], sd[w_]
            speed[k, j] = contact_point_speed(pos, lv, av, cp)
            r = cp - pos
            vel[k, j] = (lv[0] + av[1] * r[2] - av[2] * r[1], lv[1] + av[2] * r[0] - av[0] * r[2])
    dt = config.timestep
    contact = stance_contact(touch[None], config, dt, spec.mass_kg)[0]
    out = {}
    for j, h in enumerate(names.HOOVES):
        edges = np.diff(contact[start:end, j].astype(np.int8))
        on = np.flatnonzero(edges == 1) + start + 1
        off = np.flatnonzero(edges == -1) + start + 1
        rows = []
        for a in on:
            later = off[off > a]
            if not later.size:
                continue
            s = slice(a, int(later[0]))
            v = np.where(contact[s, j, None], vel[s, j], 0.0)
            slid = np.cumsum(v, axis=0) * dt
            path = float(np.where(contact[s, j], speed[s, j], 0.0).sum() * dt)
            fifths = [
                float(np.where(contact[i, j], speed[i, j], 0.0).sum() * dt)
                for i in np.array_split(np.arange(s.start, s.stop), 5)
            ]
            last = np.array_split(np.arange(s.start, s.stop), 5)[-1]
            rows.append(
                [
                    path,
                    float(np.hypot(*slid[-1])),
                    float(np.hypot(slid[:, 0], slid[:, 1]).max()),
                    *fifths,
                    float(vel[last, j, 0].mean()),
                ]
            )
        med = np.median(np.array(rows), axis=0) if rows else np.full(9, np.nan)
        out[h] = {
            "metric": float(res.metrics.slip_per_stance_m[0, j]),
            "slip": med[0],
            "net": med[1],
            "excursion": med[2],
            "fifths": med[3:8] / max(med[3:8].sum(), 1e-12),
            "drag_vx": med[8],
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="*", type=Path)
    ap.add_argument("--ages", default="365,10000")
    ap.add_argument("--timesteps", default="0.002,0.001,0.0005")
    ap.add_argument("--cycles", type=float, default=8.0)
    args = ap.parse_args()
    steps = sorted((float(x) for x in args.timesteps.split(",")), reverse=True)
    passed = total = 0
    print(
        "| gait | run dt ms | dt ms | hoof | slip cm | metric cm | net cm | excursion cm | slip by fifths of stance | drag vx m/s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    ages = [float(a) for a in args.ages.split(",") if a]
    # the shipped calibration, which the default walk is, was made at 2 ms
    for label, spec, gait, kp, kv, run_dt in replay_walks(
        ages, args.runs, default_timestep=LEGACY_TIMESTEP_S
    ):
        by_dt = {}
        for dt in steps:
            p = by_dt[dt] = profile(spec, gait, kp, kv, SimConfig(cycles=args.cycles, timestep=dt))
            for h, r in p.items():
                # the recomputation must be the metric itself, or this table describes something else
                assert np.isnan(r["metric"]) or abs(r["slip"] - r["metric"]) < 1e-6, (label, dt, h, r)
                print(
                    f"| {label} | {run_dt * 1000:g} | {dt * 1000:g} | {h} | {100 * r['slip']:.1f} | "
                    f"{100 * r['metric']:.1f} | {100 * r['net']:.1f} | {100 * r['excursion']:.1f} | "
                    f"{' '.join(f'{x:.2f}' for x in r['fifths'])} | {r['drag_vx']:+.2f} |"
                )
        # the run's own timestep against the finest (a default walk's run timestep: 2 ms)
        coarse, fine = by_dt.get(run_dt, by_dt[steps[0]]), by_dt[steps[-1]]
        for h in names.HOOVES:
            total += 1
            passed += bool(abs(coarse[h]["slip"] - fine[h]["slip"]) <= CONVERGED_M)
    print(f"slip_converged={passed}/{total}")


if __name__ == "__main__":
    sys.exit(main())
