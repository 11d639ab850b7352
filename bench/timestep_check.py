"""Does the runs' timestep rank gaits like a 0.5 ms reference? (printed figures, not a test)

--dt is the timestep checked: the runs' own (OptimiseConfig.timestep, 1 ms) by default; 2 ms was
the runs' timestep before 2026-12-19. Simulates the same perturbations of each horse's start gait
(the base gait, shipped or --calibration's, moved to it by dynamic similarity) at both timesteps, on the gains the pipeline actually uses: the horse's own
mass-scaled defaults times the calibrated multipliers (or --k-mult / --b-mult), or a run's best
gait and gains (--run DIR, ages taken from it). Compares the gait fitness GE minimises (with its
credible-walk terms; fallen and diverged candidates rank last). Prints, per horse, the Spearman
rank correlation of the scores and of the distances, the top-5 overlap and the fall agreement; the
last line is the smallest correlation over the horses (models II 180 d, I 540 d and the adult by
default). Also the correlation among the candidates that walk at both timesteps, which leaves out
the candidates whose fall flag the timestep changes.

    python bench/timestep_check.py [--ages 180,540,10000] [--candidates 24] [--cycles 4]
                                   [--spread 0.15] [--k-mult K --b-mult B] [--run DIR ...]
                                   [--fitness FILE] [--calibration DIR]

--fitness scores with a fitness file's weights (`equigait optimise --fitness`) instead of the
defaults, e.g. to see which term's sensitivity to the timestep moves the ranking. --calibration
starts from another calibration's base gait and gains (a folder `equigait calibrate --out` wrote).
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
from equigait.fitness import gait_fitness  # noqa: E402
from equigait.fitness.config_file import load_fitness  # noqa: E402
from equigait.optimise.config import TIMESTEP_S  # noqa: E402
from equigait.optimise.default_walk import default_walk  # noqa: E402
from equigait.physics.model import default_gains  # noqa: E402
from equigait.physics.rollout import BatchSimulator  # noqa: E402
from equigait.physics.sim_config import SimConfig  # noqa: E402
from run_walk import best_walk, calibration_cone, calibration_files  # noqa: E402
from simulation import perturbed_seeds  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ages", type=str, default="180,540,10000")
    ap.add_argument("--run", type=Path, action="append", default=[], help="use a run's best gait and gains")
    ap.add_argument("--candidates", type=int, default=24)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument("--spread", type=float, default=0.15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dt", type=float, default=TIMESTEP_S, help="the timestep to check")
    ap.add_argument("--reference-dt", type=float, default=0.0005)
    ap.add_argument("--k-mult", type=float, default=None)
    ap.add_argument("--b-mult", type=float, default=None)
    ap.add_argument("--fitness", type=Path, default=None, help="score with this fitness file's weights")
    ap.add_argument(
        "--calibration", type=Path, default=None, help="a calibration folder's base gait and range"
    )
    ap.add_argument("--cone", default=None, help="friction cone (default: the calibration's or run's own)")
    args = ap.parse_args()
    args.gait_fitness = load_fitness(args.fitness).gait

    horses = []
    if args.run:
        for run in args.run:
            cfg, gait, kp, kv = best_walk(run)  # the run's own horse (its conformation too) and cone
            horses.append((cfg.horse.spec(), gait, kp, kv, args.cone or cfg.cone))
    else:
        for age in (float(a) for a in args.ages.split(",")):
            spec = build_spec(age)
            walk = default_walk(spec, **calibration_files(args.calibration))
            kp, kv = walk.kp, walk.kv
            if args.k_mult is not None or args.b_mult is not None:
                k0, b0 = (np.asarray(a, dtype=np.float64) for a in default_gains(spec))
                kp = k0 * (args.k_mult if args.k_mult is not None else walk.multipliers[0])
                kv = b0 * (args.b_mult if args.b_mult is not None else walk.multipliers[1])
            horses.append((spec, walk.gait, kp, kv, args.cone or calibration_cone(args.calibration)))
    rhos = []
    for spec, gait, kp, kv, cone in horses:
        rhos.append(check(spec, gait, kp, kv, cone, args))
    print(f"horses={len(rhos)} min_spearman_score={min(rhos):.3f}")


def check(spec, gait, kp, kv, cone, args) -> float:  # type: ignore[no-untyped-def]
    gaits = perturbed_seeds(args.candidates, np.random.default_rng(args.seed), spread=args.spread, base=gait)
    results = {}
    print(f"\n## {spec.age_days:g} d ({spec.mass_kg:.0f} kg), cone {cone}")
    for dt in (args.dt, args.reference_dt):
        start = time.perf_counter()
        with BatchSimulator(spec, SimConfig(cycles=args.cycles, timestep=dt, cone=cone)) as sim:
            results[dt] = sim.run(gaits, kp, kv).metrics
        print(f"dt {dt * 1e3:g} ms: {time.perf_counter() - start:.1f} s")
    coarse, fine = results[args.dt], results[args.reference_dt]

    measured = int(round(args.cycles - SimConfig().warmup_cycles))

    def score(m):  # type: ignore[no-untyped-def]  # higher is better: minus the gait fitness
        return -gait_fitness(m, args.gait_fitness, cycles=measured)

    score_c, score_f = score(coarse), score(fine)
    rho_score = spearmanr(score_c, score_f).statistic
    rho_dist = spearmanr(coarse.distance_m, fine.distance_m).statistic
    falls_c, falls_f = coarse.fallen | coarse.diverged, fine.fallen | fine.diverged
    top_c, top_f = set(np.argsort(-score_c)[:5]), set(np.argsort(-score_f)[:5])
    # the ranking among the candidates that walk at both timesteps: apart from the fall boundary
    both = ~falls_c & ~falls_f
    rho_walk = spearmanr(score_c[both], score_f[both]).statistic if both.sum() > 2 else float("nan")
    print(f"mean |duty dt - duty reference| = {np.abs(coarse.duty_factor - fine.duty_factor).mean():.4f}")
    print(
        f"age={spec.age_days:g} candidates={len(gaits)} spearman_score={rho_score:.3f} "
        f"spearman_distance={rho_dist:.3f} top5_overlap={len(top_c & top_f)} "
        f"fall_agreement={int((falls_c == falls_f).sum())}/{len(gaits)} "
        f"falls_dt={int(falls_c.sum())} falls_reference={int(falls_f.sum())} "
        f"spearman_score_walking_at_both={rho_walk:.3f} ({int(both.sum())} candidates)"
    )
    return float(rho_score)


if __name__ == "__main__":
    main()
