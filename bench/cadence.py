"""Each run's best walk at a faster or slower cadence: what the walk checks and the search's fitness say.

    python bench/cadence.py RUN_DIR [RUN_DIR ...] [--scales 0.94,0.96,0.98,1] [--cycles 20]

A RUN_DIR is an `equigait optimise` run or a herd folder (every horse's run). Its best gait is
replayed with its period times each scale (the same curves, so the same stride pattern played
faster or slower), on its own gains, at its own timestep and cone, over `--cycles` cycles from
standing, one start-up cycle left out as the walk checks do. Per scale: the speed against the
Froude target, the lateral drift per `--cycles` cycles (the walk checks' figure), the per-hoof duty
factors and the nominal walk checks it fails (`walk_checks.nominal_passes`). Then the search's own
view: the gait fitness's weighted terms over the searches' window (the run's `cycles`, one start-up
cycle left out), each scale's minus the run's own (scale 1), so a positive figure is what the
search charges for that cadence (`--no-terms` leaves this out).

The must-show walks fail the Froude speed by 11-22 %; this asks whether cadence alone would close
it and what holds the searches at the cadence they chose. Last line: `scales_passing_more=<runs
where some scale passes more nominal checks than scale 1>/<runs>`.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from equigait.errors import InputError
from equigait.fitness import gait_fitness_terms, predict
from equigait.fitness.walk_checks import nominal_passes
from equigait.physics.sim_config import SimConfig
from equigait.physics.windows import simulate_windows

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import best_walk  # noqa: E402
from walk_quality import run_dirs  # noqa: E402


def parse_scales(text: str) -> list[float]:
    try:
        scales = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(
            f"expected comma-separated numbers such as 0.96,1, got {text!r}", source="--scales"
        ) from None
    if not scales or not all(0.5 <= s <= 2.0 for s in scales):
        raise InputError(f"expected scales between 0.5 and 2, got {text!r}", source="--scales")
    return scales if 1.0 in scales else [*scales, 1.0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--scales", default="0.94,0.96,0.98,1")
    ap.add_argument("--cycles", type=float, default=20.0)
    ap.add_argument("--no-terms", action="store_true")
    args = ap.parse_args()
    try:
        scales = parse_scales(args.scales)
    except InputError as e:
        raise SystemExit(f"error: {e}") from None
    own = scales.index(1.0)
    runs = [r for d in args.dirs for r in run_dirs(d)]
    better = 0
    for run in runs:
        cfg, gait, kp, kv = best_walk(run)
        gaits = [replace(gait, period_s=gait.period_s * s) for s in scales]
        kp_b, kv_b = np.repeat(kp[None], len(gaits), 0), np.repeat(kv[None], len(gaits), 0)
        spec = cfg.horse.spec()
        base = SimConfig(timestep=cfg.timestep, cone=cfg.cone)
        # the walk checks' window and the searches' window, read from one rollout (physics/windows.py)
        search_cycles = min(cfg.cycles, args.cycles)
        m, searched = simulate_windows(
            spec, gaits, kp_b, kv_b, replace(base, cycles=args.cycles),
            [(base.warmup_cycles, args.cycles), (base.warmup_cycles, search_cycles)],
        )  # fmt: skip
        target = float(np.ravel(predict(m.hip_height_m, cfg.gait_fitness.froude).speed_mps)[0])
        verdicts = nominal_passes(
            m, target_speed_mps=target, measured_cycles=args.cycles - base.warmup_cycles
        )
        passes = np.sum(np.stack([np.asarray(v, dtype=bool) for v in verdicts.values()]), axis=0)
        print(f"\n## {run} (age {cfg.age_days:g} d, period {gait.period_s:.4f} s, Froude {target:.3f} m/s)")
        print("| period x | speed m/s | vs Froude | drift m | duty LF RF LH RH | nominal checks failed |")
        print("|---|---|---|---|---|---|")
        for i, s in enumerate(scales):
            failed = [name for name, ok in verdicts.items() if not ok[i]]
            drift = abs(float(m.lateral_drift_m[i])) * args.cycles / 10.0
            print(
                f"| {s:g} | {m.speed_mps[i]:.3f} | {(m.speed_mps[i] / target - 1) * 100:+.1f} % | {drift:.3f} | "
                f"{' '.join(f'{d:.3f}' for d in m.duty_factors[i])} | {', '.join(failed) or '-'} |"
            )
        better += int(passes.max() > passes[own])
        if args.no_terms:
            continue
        terms = gait_fitness_terms(
            searched, cfg.gait_fitness, cycles=int(round(search_cycles - base.warmup_cycles))
        )
        names = [k for k, v in terms.items() if np.any(np.asarray(v) != 0)]
        print(f"\nsearch window ({search_cycles:g} cycles): fitness terms minus scale 1's")
        print("| period x | total | " + " | ".join(names) + " |")
        print("|---|---|" + "---|" * len(names))
        total = np.sum(np.stack(list(terms.values())), axis=0)
        for i, s in enumerate(scales):
            cells = " | ".join(f"{float(terms[k][i] - terms[k][own]):+.3f}" for k in names)
            print(f"| {s:g} | {float(total[i] - total[own]):+.3f} | {cells} |")
    print(f"\nscales_passing_more={better}/{len(runs)}")


if __name__ == "__main__":
    main()
