"""The default walk of a horse (the shipped base gait moved to it, on its gains times the calibrated
multipliers) replayed at several timesteps: printed figures, not a test.

What every run starts from and what `equigait simulate` plays without a gait. Per timestep: falls,
speed against the Froude target, duty factor, slip per stance and planted duty factor per hoof,
and the gait fitness GE minimises over the measured cycles. `--calibration DIR` replays another
calibration (a folder holding base_gait.toml and sd_base_range.toml, e.g. the one before a
recalibration: `git show 45fc239:src/equigait/data/base_gait.toml`). The last line counts the
timesteps at which the walk stands: `walks_at_every_timestep=<n>/<total>`.

    python bench/default_walk.py [--ages 10000] [--cycles 20] [--timesteps 0.002,0.001,0.0005]
                                 [--calibration DIR]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from equigait.anatomy import build_spec
from equigait.fitness import GaitFitnessConfig, gait_fitness
from equigait.fitness.froude import predict
from equigait.optimise.default_walk import default_walk
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import calibration_cone, calibration_files  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000")
    ap.add_argument("--cycles", type=float, default=20.0)
    ap.add_argument("--timesteps", default="0.002,0.001,0.0005")
    ap.add_argument("--calibration", type=Path, default=None)
    ap.add_argument("--cone", default=None, help="friction cone (default: the calibration's own)")
    a = ap.parse_args()
    files = calibration_files(a.calibration)
    cone = a.cone or calibration_cone(a.calibration)
    print(f"cone={cone}")
    fit = GaitFitnessConfig()
    measured = int(round(a.cycles - SimConfig().warmup_cycles))  # as the searches count them
    walks = total = 0
    print(
        "| age d | timestep ms | falls | speed (target) m/s | duty LF RF LH RH | slip cm | planted | fitness |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for age in (float(x) for x in a.ages.split(",")):
        spec = build_spec(age)
        w = default_walk(spec, **files)
        target = float(predict(spec.hip_height_m, fit.froude).speed_mps)
        for dt in (float(x) for x in a.timesteps.split(",")):
            m = simulate(
                spec, [w.gait], w.kp[None], w.kv[None], SimConfig(cycles=a.cycles, timestep=dt, cone=cone)
            ).metrics
            fell = bool(m.fallen[0] or m.diverged[0])
            walks += not fell
            total += 1
            score = float(gait_fitness(m, fit, cycles=measured)[0])
            print(
                f"| {age:g} | {dt * 1000:g} | {'yes' if fell else 'no'} | {m.speed_mps[0]:.3f} ({target:.3f}) | "
                + " ".join(f"{x:.2f}" for x in m.duty_factors[0])
                + " | "
                + " ".join(f"{x:.1f}" for x in np.asarray(m.slip_per_stance_m[0]) * 100.0)
                + " | "
                + " ".join(f"{x:.2f}" for x in m.planted_duty_factors[0])
                + f" | {score:.3f} |"
            )
    print(f"walks_at_every_timestep={walks}/{total}")


if __name__ == "__main__":
    main()
