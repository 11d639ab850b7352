"""Contact and solver alternatives measured on what matters: timestep ranking and walk measures.

For each variant of the horse model (a change applied to the compiled MjModel), simulates the same
perturbations of the horse's start gait (base gait by dynamic similarity, calibrated gains) at 2 ms
and at the 0.5 ms reference and prints the Spearman rank correlation of the gait fitness and of the
distance, the falls at both timesteps, mean speed and planted duty factor at both, and wall time.

    python bench/contact_variants.py [--ages 180,10000] [--candidates 16]
        [--variants base,elliptic,solref01,impratio10,solimp,arm2,arm4,arm8,arm4sr01,noslip]

Variants: elliptic cone; sole contact time constant 10 ms (solref01; default 20 ms); impratio 10;
solimp (0.95, 0.99, 0.001); hinge armature x2 / x4 / x8 (numerical inertia, see physics/model.py);
noslip_iterations 3. The closing note of the walks issue records the figures.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
from scipy.stats import spearmanr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import build_spec, names  # noqa: E402
from equigait.fitness import GaitFitnessConfig, gait_fitness  # noqa: E402
from equigait.optimise.default_walk import default_walk  # noqa: E402
from equigait.physics.model import build_model  # noqa: E402
from equigait.physics.rollout import BatchSimulator  # noqa: E402
from equigait.physics.sim_config import SimConfig  # noqa: E402
from simulation import perturbed_seeds  # noqa: E402

SOLES = [f"{names.hoof_body(h)}_sole" for h in names.HOOVES]


def variant(spec, name: str) -> mujoco.MjModel:  # type: ignore[no-untyped-def]
    m = build_model(spec)
    if name == "elliptic":
        m.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    if name == "impratio10":
        m.opt.impratio = 10.0
    if name == "noslip":
        m.opt.noslip_iterations = 3
    if name == "solimp":
        for s in SOLES:
            m.geom(s).solimp[:3] = (0.95, 0.99, 0.001)
    if "solref01" in name or "sr01" in name:
        for s in SOLES:
            m.geom(s).solref[:] = (0.01, 1.0)
    for k in (2, 4, 8):
        if f"arm{k}" in name:
            m.dof_armature[6:] *= k
    return m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ages", default="180,10000")
    ap.add_argument("--candidates", type=int, default=16)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument(
        "--variants", default="base,elliptic,solref01,impratio10,solimp,arm2,arm4,arm8,arm4sr01,noslip"
    )
    args = ap.parse_args()
    cfg = GaitFitnessConfig()
    measured = int(round(args.cycles - SimConfig().warmup_cycles))
    for age in (float(a) for a in args.ages.split(",")):
        spec = build_spec(age)
        w = default_walk(spec)
        gaits = perturbed_seeds(args.candidates, np.random.default_rng(1), spread=0.15, base=w.gait)
        print(f"\n## {age:g} d")
        for name in args.variants.split(","):
            res = {}
            t0 = time.perf_counter()
            for dt in (0.002, 0.0005):
                sim = BatchSimulator(
                    variant(spec, name),
                    SimConfig(cycles=args.cycles, timestep=dt),
                    mass_kg=spec.mass_kg,
                    hip_height_m=spec.hip_height_m,
                )
                try:
                    res[dt] = sim.run(gaits, w.kp, w.kv).metrics
                finally:
                    sim.close()
            a, b = res[0.002], res[0.0005]
            rho = spearmanr(
                gait_fitness(a, cfg, cycles=measured), gait_fitness(b, cfg, cycles=measured)
            ).statistic
            print(
                f"{name:10s} spearman_score={rho:.3f} "
                f"spearman_distance={spearmanr(a.distance_m, b.distance_m).statistic:.3f} "
                f"falls_2ms={int((a.fallen | a.diverged).sum())} falls_0.5ms={int((b.fallen | b.diverged).sum())} "
                f"speed={a.speed_mps.mean():.2f}/{b.speed_mps.mean():.2f} "
                f"planted={a.planted_duty_factors.mean():.2f}/{b.planted_duty_factors.mean():.2f} "
                f"wall={time.perf_counter() - t0:.1f}s",
                flush=True,
            )


if __name__ == "__main__":
    main()
