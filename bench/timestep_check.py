"""Does a 2 ms timestep rank gaits like a 0.5 ms reference? (printed figures, not a test)

Simulates the same perturbations of the shipped base-model gait at both timesteps, on the horse's
default gains times --k-mult / --b-mult, and compares the gait fitness GE minimises (fallen and
diverged candidates rank last). Prints the Spearman rank correlation of the scores and of the
distances, the top-5 overlap and the fall agreement.

    python bench/timestep_check.py [--age 300] [--candidates 24] [--cycles 4] [--spread 0.15]
                                   [--k-mult 1] [--b-mult 1]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import build_spec  # noqa: E402
from equigait.fitness import GaitFitnessConfig, gait_fitness  # noqa: E402
from equigait.physics.model import default_gains  # noqa: E402
from equigait.physics.rollout import BatchSimulator  # noqa: E402
from equigait.physics.sim_config import SimConfig  # noqa: E402
from simulation import perturbed_seeds  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--age", type=float, default=300.0)
    ap.add_argument("--candidates", type=int, default=24)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument("--spread", type=float, default=0.15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dt", type=float, default=0.002, help="the timestep to check")
    ap.add_argument("--reference-dt", type=float, default=0.0005)
    ap.add_argument("--k-mult", type=float, default=1.0)
    ap.add_argument("--b-mult", type=float, default=1.0)
    args = ap.parse_args()

    spec = build_spec(args.age)
    kp, kv = (np.asarray(a, dtype=np.float64) for a in default_gains(spec))
    kp, kv = kp * args.k_mult, kv * args.b_mult
    gaits = perturbed_seeds(args.candidates, np.random.default_rng(args.seed), spread=args.spread)
    results = {}
    for dt in (args.dt, args.reference_dt):
        start = time.perf_counter()
        with BatchSimulator(spec, SimConfig(cycles=args.cycles, timestep=dt)) as sim:
            results[dt] = sim.run(gaits, kp, kv).metrics
        print(f"dt {dt * 1e3:g} ms: {time.perf_counter() - start:.1f} s")
    coarse, fine = results[args.dt], results[args.reference_dt]

    measured = int(round(args.cycles - SimConfig().warmup_cycles))

    def score(m):  # higher is better: minus the gait fitness (fallen/diverged score worst)
        return -gait_fitness(m, GaitFitnessConfig(), cycles=measured)

    rho_score = spearmanr(score(coarse), score(fine)).statistic
    rho_dist = spearmanr(coarse.distance_m, fine.distance_m).statistic
    rho_cot = spearmanr(
        np.minimum(coarse.cost_of_transport, 1e6), np.minimum(fine.cost_of_transport, 1e6)
    ).statistic
    falls_c, falls_f = coarse.fallen | coarse.diverged, fine.fallen | fine.diverged
    top_c, top_f = set(np.argsort(-score(coarse))[:5]), set(np.argsort(-score(fine))[:5])
    print(" i  dist_dt  dist_ref  duty_dt  duty_ref fall_dt fall_ref")
    for i in range(len(gaits)):
        print(
            f"{i:2d} {coarse.distance_m[i]:8.3f} {fine.distance_m[i]:9.3f} {coarse.duty_factor[i]:8.3f} "
            f"{fine.duty_factor[i]:8.3f} {int(falls_c[i]):5d} {int(falls_f[i]):5d}"
        )
    print(f"mean |duty dt - duty reference| = {np.abs(coarse.duty_factor - fine.duty_factor).mean():.4f}")
    print(
        f"candidates={len(gaits)} spearman_score={rho_score:.3f} spearman_distance={rho_dist:.3f} "
        f"spearman_cot={rho_cot:.3f} top5_overlap={len(top_c & top_f)} "
        f"fall_agreement={int((falls_c == falls_f).sum())}/{len(gaits)} "
        f"falls_dt={int(falls_c.sum())} falls_reference={int(falls_f.sum())}"
    )


if __name__ == "__main__":
    main()
