"""One small experiment run by `--executor local` (one process per run) and `--executor lockstep`
(the runs as threads, each round's batches of a horse simulated as one), side by side.

Each executor runs the same design into a fresh folder, alternately, `--repeats` times; each figure
is the best of its repeats. The check (exit 1 on failure): both give the same all_generations.csv
(wall-time columns aside) and the same result.json for every run (wall times aside).

    python bench/lockstep.py [--runs 4] [--generations 2] [--population 20] [--cycles 4]
                             [--timestep 0.001] [--repeats 1]

Last line: local_s=<x> lockstep_s=<y> ratio_local_over_lockstep=<x/y> identical=<bool>
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from equigait.cli.main import main as cli
from equigait.experiments.collect import WALL_COLUMNS
from equigait.optimise.reporting import without_wall_times


def _outcome(out: Path) -> tuple[list[dict[str, str]], dict[str, Any]]:
    with open(out / "all_generations.csv", newline="") as f:
        rows = [{k: v for k, v in r.items() if k not in WALL_COLUMNS} for r in csv.DictReader(f)]
    runs = {
        p.name: without_wall_times(json.loads((p / "result.json").read_text()))
        for p in (out / "runs").iterdir()
    }
    return rows, runs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--generations", type=int, default=2)
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument("--timestep", type=float, default=0.001)
    ap.add_argument("--repeats", type=int, default=1)
    a = ap.parse_args()
    design = [
        "--runs", str(a.runs), "--models", "I", "--approaches", "sequential",
        "--generations", str(a.generations), "--population", str(a.population),
        "--cycles", str(a.cycles), "--timestep", str(a.timestep),
        "--validation-cycles", "3", "--selection-candidates", "4", "--seed", "1",
    ]  # fmt: skip
    best: dict[str, float] = {}
    outcomes: dict[str, tuple[list[dict[str, str]], dict[str, Any]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeats):
            for executor in ("local", "lockstep"):
                out = Path(tmp) / f"{executor}{r}"
                t0 = time.perf_counter()
                code = cli(["experiment", "paper", "--out", str(out), *design, "--executor", executor])
                wall = time.perf_counter() - t0
                if code != 0:
                    print(f"{executor}: exit {code}")
                    return 1
                best[executor] = min(best.get(executor, wall), wall)
                outcomes[executor] = _outcome(out)
                print(f"{executor} repeat {r + 1}: {wall:.1f} s")
    identical = outcomes["local"] == outcomes["lockstep"]
    ratio = best["local"] / best["lockstep"]
    print(
        f"local_s={best['local']:.1f} lockstep_s={best['lockstep']:.1f} "
        f"ratio_local_over_lockstep={ratio:.3f} identical={identical}"
    )
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
