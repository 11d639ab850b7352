"""Where the time of one whole Table-1 sequential run goes (printed figures, not a test).

Runs `equigait.optimise(horse, approach="sequential")` (the library path of `equigait optimise`:
sweep, s-d phase, gait phase, final selection, report; Table 1: 50 generations x 75 per phase),
in-process, with timers wrapped around the parts it is made of, and prints:

- wall time per part of the pipeline (sweep, each phase, selection, report) and per generation
  (from each phase's stats.csv: min / median / max, and every generation's wall time);
- physics: wall time inside the rollouts (the C++ pool for full-length runs, the early-stop chunk
  loop for the rest; both run the stepping on all rollout threads);
- the Python side of the simulator (control tables, gain copies, metrics, the early stop's fall
  checks), of the fitness (phenotype parsing, scoring), and GE itself (a generation's wall time
  less its fitness calls: breeding, mapping, the cache, checkpoints, stats);
- fallen candidates: the physics steps simulated after a candidate's first fall, with early stop
  (as run) and as a full-length run would have simulated them, and their time [ESTIMATE: steps x
  this run's mean wall time per simulated step];
- fitness-cache hits (GE's cache and duplicates: candidates that needed no simulation).

    python bench/profile_table1.py [--age 4000] [--seed 1] [--out DIR] [--generations N] [--population N]

`--generations/--population` shrink the run for a smoke test; the figures are a Table-1 run's only
without them. The run folder is a temporary one unless `--out` names one (rerun to resume: the
profile then covers only what is left).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import tempfile
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from mujoco import rollout as mj_rollout

import equigait as eg
from equigait.io import read_json
from equigait.optimise import evaluate
from equigait.physics import rollout as physics_rollout
from equigait.physics.early_stop import ChunkedRollout
from equigait.physics.rollout import BatchSimulator

TIMES: dict[str, float] = defaultdict(float)
CALLS: dict[str, int] = defaultdict(int)
SIMULATORS: list[BatchSimulator] = []
_MAIN = threading.main_thread()
_INSIDE = threading.local()


def timed(owner: Any, name: str, key: str, *, main_thread_only: bool = False) -> None:
    """Wrap owner.name so that its wall time adds up under `key` (outermost call only)."""
    original: Callable[..., Any] = getattr(owner, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if main_thread_only and (threading.current_thread() is not _MAIN or getattr(_INSIDE, "loop", False)):
            return original(*args, **kwargs)
        # a call inside another of the same key (BatchSimulator.run splits a large batch into
        # sub-batches by calling itself) is already inside the outer call's time
        depth = getattr(_INSIDE, "depth", None)
        if depth is None:
            depth = _INSIDE.depth = defaultdict(int)
        if depth[key]:
            return original(*args, **kwargs)
        depth[key] += 1
        t = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            TIMES[key] += time.perf_counter() - t
            CALLS[key] += 1
            depth[key] -= 1

    setattr(owner, name, wrapper)


@contextmanager
def inside_loop() -> Iterator[None]:
    _INSIDE.loop = True
    try:
        yield
    finally:
        _INSIDE.loop = False


def instrument() -> None:
    original_init = BatchSimulator.__init__

    def init(self: BatchSimulator, *args: Any, **kwargs: Any) -> None:
        original_init(self, *args, **kwargs)
        SIMULATORS.append(self)

    BatchSimulator.__init__ = init  # type: ignore[method-assign]
    # physics: the full-length pool rollouts (main thread), the whole early-stop loop
    timed(mj_rollout.Rollout, "rollout", "physics: full-length rollouts", main_thread_only=True)
    original_loop = ChunkedRollout.run

    def loop(self: ChunkedRollout, *args: Any, **kwargs: Any) -> Any:
        t = time.perf_counter()
        with inside_loop():
            try:
                return original_loop(self, *args, **kwargs)
            finally:
                TIMES["physics: early-stop chunk loop"] += time.perf_counter() - t
                CALLS["physics: early-stop chunk loop"] += 1

    ChunkedRollout.run = loop  # type: ignore[method-assign]
    timed(physics_rollout, "unconfirmed", "simulator: early stop safety-net check")
    timed(ChunkedRollout, "settled", "simulator: fall checks (summed over threads)")
    timed(BatchSimulator, "control_table", "simulator: control tables")
    timed(BatchSimulator, "models_for", "simulator: gain copies")
    timed(BatchSimulator, "perturbation_forces", "simulator: perturbation forces")
    timed(physics_rollout, "compute_metrics", "simulator: metrics")
    timed(BatchSimulator, "run", "simulator: run() total")
    timed(evaluate.PhenotypeFitness, "__call__", "fitness calls (GE/CMA-ES batches)")
    timed(evaluate.PhenotypeFitness, "candidate", "fitness: phenotype parsing")
    timed(evaluate.PhenotypeFitness, "score", "fitness: scoring")


def phase_rows(run_dir: Path) -> dict[str, list[dict[str, str]]]:
    out = {}
    for stats in sorted(run_dir.glob("phases/*/stats.csv")):
        with stats.open(encoding="utf-8") as fh:
            out[stats.parent.name] = list(csv.DictReader(fh))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--age", type=float, default=4000.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--generations", type=int, default=None)
    ap.add_argument("--population", type=int, default=None)
    args = ap.parse_args()

    instrument()
    tmp = tempfile.TemporaryDirectory() if args.out is None else None
    out = Path(tmp.name) / "run" if tmp is not None else args.out
    t0, c0 = time.perf_counter(), time.process_time()
    run = eg.optimise(
        eg.Horse(age_days=args.age),
        out=out,
        approach="sequential",
        seed=args.seed,
        generations=args.generations,
        population=args.population,
    )
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    result = read_json(out / "result.json")
    phases = phase_rows(out)
    if tmp is not None:
        tmp.cleanup()

    res: dict[str, Any] = dict(result)
    evals = int(res["evaluations"])
    print(
        f"Table-1 sequential run, age {args.age:g} d, seed {args.seed}: wall {wall:.1f} s, CPU {cpu:.1f} s "
        f"(CPU/wall {cpu / wall:.2f}), {evals} evaluations = {evals / wall:.2f} evaluations/s, "
        f"best fitness {run.best_fitness:.4f}"
    )
    print(f"cache hits: {res['cache_hits']} (candidates that needed no simulation)")

    print("\n## time per part of the pipeline")
    print("| part | wall s | evaluations | cache hits | evaluations/s |")
    print("|---|---|---|---|---|")
    by_kind = res["evaluations_by_kind"]
    walls = res["wall_s_by_kind"]
    print(
        f"| sweep | {walls['sweep']:.1f} | {by_kind['sweep']} | 0 | {by_kind['sweep'] / max(walls['sweep'], 1e-9):.1f} |"
    )
    for p in res["phases"]:
        rate = p["evaluations"] / max(p["wall_s"], 1e-9)
        print(
            f"| phase {p['name']} | {p['wall_s']:.1f} | {p['evaluations']} | {p['cache_hits']} | {rate:.1f} |"
        )
    sel = walls["selection"]
    print(
        f"| selection | {sel:.1f} | {by_kind['selection']} | 0 | {by_kind['selection'] / max(sel, 1e-9):.1f} |"
    )
    rest = wall - walls["sweep"] - sum(p["wall_s"] for p in res["phases"]) - sel
    print(f"| report, set-up and the rest | {rest:.1f} | {by_kind['report']} | 0 | |")

    print("\n## time per generation (wall s, from each phase's stats.csv)")
    for name, rows in phases.items():
        w = [float(r["wall_s"]) for r in rows]
        hits = sum(int(r["cache_hits"]) for r in rows)
        ev = [int(r["evaluations"]) for r in rows]
        print(
            f"- {name}: {len(w)} generations, min {min(w):.2f}, median {statistics.median(w):.2f}, "
            f"max {max(w):.2f}, total {sum(w):.1f}; evaluations per generation mean "
            f"{statistics.mean(ev):.1f}; cache hits {hits}"
        )
        print(f"  - every generation: {' '.join(f'{x:.2f}' for x in w)}")

    print("\n## where the time goes (wall s; the physics rows run on all rollout threads)")
    print("| part | wall s | calls | share of run |")
    print("|---|---|---|---|")
    for key in sorted(TIMES):
        print(f"| {key} | {TIMES[key]:.2f} | {CALLS[key]} | {100 * TIMES[key] / wall:.1f}% |")
    physics = TIMES["physics: full-length rollouts"] + TIMES["physics: early-stop chunk loop"]
    fitness_calls = TIMES["fitness calls (GE/CMA-ES batches)"]
    gen_total = sum(float(r["wall_s"]) for rows in phases.values() for r in rows)
    ge_side = gen_total - fitness_calls
    sim_python = TIMES["simulator: run() total"] - physics
    print(f"| physics (both kinds of rollout) | {physics:.2f} | | {100 * physics / wall:.1f}% |")
    print(
        f"| simulator Python side (run() less physics) | {sim_python:.2f} | | {100 * sim_python / wall:.1f}% |"
    )
    print(
        f"| GE itself (generations' wall less their fitness calls) | {ge_side:.2f} | | {100 * ge_side / wall:.1f}% |"
    )

    print("\n## physics steps and fallen candidates")
    steps = {
        k: sum(getattr(s.steps, k) for s in SIMULATORS)
        for k in ("runs", "candidates", "simulated", "full", "fallen_after", "fallen_after_full")
    }
    per_step = physics / max(steps["simulated"], 1)
    print(
        f"- {steps['runs']} simulator runs, {steps['candidates']} candidate simulations; steps simulated "
        f"{steps['simulated']:,} of {steps['full']:,} a full-length run of each would take "
        f"({100 * (1 - steps['simulated'] / max(steps['full'], 1)):.1f}% saved)"
    )
    print(f"- mean physics wall time per simulated step: {1e6 * per_step:.2f} us (all rollout threads)")
    print(
        f"- steps after a candidate's first fall: {steps['fallen_after']:,} with early stop, "
        f"{steps['fallen_after_full']:,} at full length; their time [ESTIMATE: steps x mean wall time per step]: "
        f"{steps['fallen_after'] * per_step:.1f} s with early stop, {steps['fallen_after_full'] * per_step:.1f} s "
        "at full length"
    )


if __name__ == "__main__":
    main()
