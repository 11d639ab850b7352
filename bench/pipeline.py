"""Benchmark and acceptance run of the Fig. 2 pipeline (printed figures, not a test).

One full run (Table 1 by default: 50 generations x 75, per phase) of the chosen approach for a
horse, in-process on all cores. Prints wall time, evaluations per second and what the fitness
cache saved, then checks the issue's acceptance criteria on the best gait over the validation
cycles (10, more than it was optimised on): no fall, mean duty factor 0.55-0.70, lateral-sequence
footfall LH, LF, RH, RF, speed within 20 % of the Froude target, and the final search phase's best
fitness at least 10 % below that phase's own start point.

"Start point": the best of the final phase's generation 0 (its `stats.csv` row 0), on the same
fitness. Generation 0 holds the phase's centre individual (the base gait, data/base_gait.toml
scaled to the horse, i.e. `Pipeline.base_gait`, on the s-d the phase starts from) and elitism
keeps the best, so the final best can never be worse: the check asks whether evolution found
something better than where it started, and fails with `--generations 0`. The start point is at
most the centre individual's fitness, so this is stricter than comparing with the base gait. The
reconstructed walk seed (`result.json`'s `walk_seed_fitness`, `seed_gait_fitness` in older runs;
data/walk_seed.toml) is not where the
search starts and falls over on most horses; it and the base gait on the swept s-d
(`base_gait_fitness`) are printed for reference only.

    python bench/pipeline.py [--age 365] [--approach sequential] [--generations 50] [--population 75]
                             [--out runs/bench_365] [--seed 1]

Resumable: rerun with the same --out to continue a killed run. Last line:
wall_s=<s> evaluations_per_s=<x> cache_saved=<n> walks=<bool>
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

from equigait.ge import load_params
from equigait.ge.stats import read_stats_csv
from equigait.optimise.calibration_data import data_path
from equigait.optimise.pipeline import OptimiseConfig, Pipeline
from equigait.optimise.reporting import result_field

# "Well below": the best must beat the start point by at least 10 %, a margin well past the
# fitness differences of re-simulating the same gait; a search that found nothing fails.
IMPROVEMENT = 0.9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--age", type=float, default=365.0)
    ap.add_argument("--approach", default="sequential")
    ap.add_argument("--optimiser", default="ge")
    ap.add_argument("--generations", type=int, default=None)
    ap.add_argument("--population", type=int, default=None)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--validation-cycles", type=float, default=None, help="default: OptimiseConfig's")
    args = ap.parse_args()
    params = load_params(data_path("table1.toml"))
    if args.generations is not None:  # 0 is meaningful: generation 0 only, no search
        params = replace(params, generations=args.generations)
    if args.population is not None:
        params = replace(
            params, population_size=args.population, elite_size=min(params.elite_size, args.population - 1)
        )
    cfg = OptimiseConfig(
        age_days=args.age, params=params, approach=args.approach, optimiser=args.optimiser, seed=args.seed
    )
    if args.validation_cycles is not None:
        cfg = replace(cfg, validation_cycles=args.validation_cycles)
    out = args.out or Path(f"runs/bench_{args.approach}_{args.optimiser}_{args.age:g}")
    t0 = time.perf_counter()
    r = Pipeline(cfg, out).run()
    wall = time.perf_counter() - t0
    phase_wall = sum(p["wall_s"] for p in r["phases"])
    evals = r["evaluations"]
    v, target = r["validation"], r["froude_target"]
    speed_err = abs(v["speed_mps"] - target["speed_mps"]) / target["speed_mps"]
    last = r["phases"][-1]
    last_dir = out / "phases" / f"{len(r['phases']) - 1}_{last['name']}"
    start = read_stats_csv(last_dir / "stats.csv")[0]["best"]  # generation 0 of the final phase
    final = last["best_fitness"]
    checks = {
        f"walks {r['validation_cycles']:g} cycles without falling": not v["fallen"] and not v["diverged"],
        f"mean duty factor {v['duty_factor']:.3f} in 0.55-0.70": 0.55 <= v["duty_factor"] <= 0.70,
        f"footfall {','.join(v['footfall_order'])} is LH,LF,RH,RF": v["footfall_order"]
        == ["LH", "LF", "RH", "RF"],
        f"speed {v['speed_mps']:.3f} m/s within 20% of {target['speed_mps']:.3f}": speed_err <= 0.20,
        f"{last['name']} phase best {final:.4g} at least 10% below its start point (generation 0 best, "
        f"which holds the base gait) {start:.4g}": final <= IMPROVEMENT * start,
    }
    print(f"{args.approach} ({args.optimiser}) run for a {args.age:g}-day horse: {out}")
    print(
        "phases: "
        + ", ".join(
            f"{p['name']} best {p['best_fitness']:.4g} ({p['evaluations']} evaluations, "
            f"{p['cache_hits']} cache hits, {p['wall_s']:.0f} s)"
            for p in r["phases"]
        )
    )
    print(
        f"evaluations {evals}, requested {sum((params.generations + 1) * params.population_size for _ in r['phases'])}; "
        f"cache saved {r['cache_hits']}"
    )
    for label, ok in checks.items():
        print(f"  [{'x' if ok else ' '}] {label}")
    print(
        f"  (reference, not the start point: base gait on the swept s-d {r['base_gait_fitness']:.4g}, "
        f"reconstructed walk seed {result_field(r, 'walk_seed_fitness'):.4g}; final gait fitness {r['gait_fitness']:.4g})"
    )
    rate = evals / phase_wall if phase_wall > 0 else 0.0
    print(
        f"wall_s={phase_wall:.1f} evaluations_per_s={rate:.2f} cache_saved={r['cache_hits']} "
        f"walks={all(checks.values())} (this call {wall:.1f} s)"
    )


if __name__ == "__main__":
    main()
