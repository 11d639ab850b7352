"""The credible-walk checks for run directories: one table per run, then the total.

    python bench/walk_quality.py RUN_DIR [RUN_DIR ...] [--cycles 20]

A RUN_DIR is an `equigait optimise` run (config.json, best_gait.toml, best_sd.toml) or a herd folder
(herd.json; every horse's run under horses/). Each best gait is replayed for 20 cycles nominally, at
floor friction 0.6, after +-0.1 m/s kicks and +-300 N pushes, and at 1 ms and 0.5 ms (half and a quarter
of the run's own timestep; definitions and limits: equigait.fitness.walk_checks). Beyond that list,
each is also replayed on a grippier floor (friction 1.2) from standing and switched to it once
walking (after cycle 6), its hind landing checked, its slip per
stance read at a quarter of the run's timestep, where it has converged, and it is started from
standing over 0.25 and over 1 cycle instead of 0.5 (`extra_checks_passed`, counted apart). Not a check: the
same walk measured after `--settled` (5) start-up cycles instead of one, over as many cycles (the
start from standing biases the first few: bench/start_up.py). The last line reads
walk_checks_passed=<passed>/<total>.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from equigait.fitness.walk_checks import check_walk
from equigait.optimise.sweep import SweepResult
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import best_walk  # noqa: E402


def run_dirs(path: Path) -> list[Path]:
    if (path / "best_gait.toml").is_file() and (path / "config.json").is_file():
        return [path]
    found = sorted(p.parent for p in path.rglob("best_gait.toml") if (p.parent / "config.json").is_file())
    if not found:
        raise SystemExit(f"{path}: no optimise run (config.json + best_gait.toml) in it")
    return found


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--cycles", type=float, default=20.0)
    ap.add_argument("--settled", type=float, default=5.0, help="start-up cycles of the settled line")
    args = ap.parse_args()
    passed = total = 0
    extra_passed = extra_total = 0
    for d in args.dirs:
        for run in run_dirs(d):
            cfg, gait, kp, kv = best_walk(run)
            base = SimConfig(timestep=cfg.timestep, cone=cfg.cone)
            sweep = run / "sweep.json"
            on_edge = (
                SweepResult.from_json(json.loads(sweep.read_text(encoding="utf-8"))).on_edge
                if sweep.is_file()
                else None
            )
            report = check_walk(
                cfg.horse.spec(),
                gait,
                kp,
                kv,
                cycles=args.cycles,
                froude=cfg.gait_fitness.froude,
                base=base,
                sweep_on_edge=on_edge,
            )
            print(f"\n## {run}  (age {cfg.age_days:g} d, conformation {dict(cfg.conformation) or '-'})")
            print("| check | passed | value |\n|---|---|---|")
            for c in report.checks:
                print(f"| {c.name} | {'yes' if c.passed else 'NO'} | {c.value} |")
            for c in report.extra:
                print(f"| (extra) {c.name} | {'yes' if c.passed else 'NO'} | {c.value} |")
            print(f"passed {report.passed}/{report.total}")
            settled = replace(base, cycles=args.settled + args.cycles - 1.0, warmup_cycles=args.settled)
            m = simulate(cfg.horse.spec(), [gait], kp[None], kv[None], settled).metrics
            duty = " ".join(f"{x:.3f}" for x in m.duty_factors[0])
            print(
                f"settled (cycles {args.settled:g}-{settled.cycles:g}, not a check): fallen {bool(m.fallen[0])}, "
                f"duty {duty}, speed {m.speed_mps[0]:.3f} m/s"
            )
            passed += report.passed
            total += report.total
            extra_passed += sum(c.passed for c in report.extra)
            extra_total += len(report.extra)
    print(f"extra_checks_passed={extra_passed}/{extra_total}")
    print(f"walk_checks_passed={passed}/{total}")


if __name__ == "__main__":
    sys.exit(main())
