"""Candidates per second of one Table-1 search batch, early stop off and on, side by side.

The batch is what a Table-1 sequential run simulates: generation 0 of its gait phase (or s-d phase,
`--phase sd`) for a horse of `--age` days, i.e. 75 GE individuals drawn by Table 1's RampedFullGrow
from the phase's own grammar (GrammarWriter's, centred on the transferred base gait and the horse's
s-d sweep) with the centre individual among them, scored by the phase's own fitness at Table-1
cycles (`OptimiseConfig.cycles`). `--generation N` breeds N generations first (with early stop)
for a population with fewer fallers. The same batch runs on two simulators that differ only in
`early_stop`, alternately, `--repeats` times each; each figure is the best of its repeats.

The check (exit 1 on failure): every Metrics field and every fitness value is bit-identical
between the two, and early stop simulated fewer steps whenever a candidate fell.

    python bench/throughput.py [--age 4000] [--phase gait] [--generation 0] [--repeats 2] [--threads 2]

Last line: candidates_per_s_off=<x> candidates_per_s_on=<y> ratio=<y/x> identical=<bool>
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from equigait.ge import Engine, dialect_for, load_params, parse_grammar
from equigait.io import data_path
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.evaluate import PhenotypeFitness
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.space import channel_gains_to_joints
from equigait.physics.metrics_types import Metrics
from equigait.physics.rollout import BatchSimulator


def population(pipe: Pipeline, phase: str, generation: int) -> tuple[PhenotypeFitness, list[str]]:
    """The phase's fitness and the distinct phenotypes of its generation `generation`."""
    sweep = pipe.run_sweep()
    k, b = np.array(sweep.k), np.array(sweep.b)
    index = 0 if phase == "sd" else 1
    problem = pipe.problem(index, phase, phase, pipe.config.params.generations, pipe.base_gait, k, b)
    grammar = parse_grammar(
        problem.grammar_text,
        source=problem.grammar_source,
        dialect=dialect_for(problem.params.codon_consumption),
    )
    seeds = [problem.start_genome] if problem.start_genome is not None else []
    engine = Engine(grammar, problem.params, problem.seed, seed_genomes=seeds)
    fitness = problem.fitness
    assert isinstance(fitness, PhenotypeFitness)
    for _ in range(generation):
        engine.tell(fitness(engine.ask()))
    return fitness, engine.ask()


def metrics_bytes(m: Metrics) -> list[bytes]:
    out = []
    for f in fields(Metrics):
        v = getattr(m, f.name)
        out.append(repr(v).encode() if isinstance(v, float | tuple) else np.asarray(v).tobytes())
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--age", type=float, default=4000.0)
    ap.add_argument("--phase", choices=("gait", "sd"), default="gait")
    ap.add_argument("--generation", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--threads", type=int, default=0, help="rollout threads (0: the default, 2)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    params = load_params(data_path("table1.toml"))
    cfg = OptimiseConfig(age_days=args.age, params=params, seed=args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        pipe = Pipeline(cfg, Path(tmp) / "run", nthread=args.threads)
        fitness, phenotypes = population(pipe, args.phase, args.generation)
    cands = [fitness.candidate(p) for p in phenotypes]
    gains = [channel_gains_to_joints(c.k, c.b) for c in cands]
    kp, kv = np.array([g[0] for g in gains]), np.array([g[1] for g in gains])
    gaits = [c.gait for c in cands]
    spec = fitness.horse.spec()
    sim_cfg = replace(fitness.sim, nthread=args.threads)

    sims = {False: BatchSimulator(spec, sim_cfg, early_stop=False), True: BatchSimulator(spec, sim_cfg)}
    wall = {False: np.inf, True: np.inf}
    cpu = {False: np.inf, True: np.inf}
    results: dict[bool, Metrics] = {}
    try:
        for _ in range(args.repeats):
            for stop, sim in sims.items():
                t, c = time.perf_counter(), time.process_time()
                results[stop] = sim.run(gaits, kp, kv).metrics
                wall[stop] = min(wall[stop], time.perf_counter() - t)
                cpu[stop] = min(cpu[stop], time.process_time() - c)
        steps = {stop: sim.steps for stop, sim in sims.items()}
        nthread = sims[True].nthread
    finally:
        for sim in sims.values():
            sim.close()

    off, on = results[False], results[True]
    score_off, score_on = fitness.score(off), fitness.score(on)
    identical = metrics_bytes(off) == metrics_bytes(on) and score_off.tobytes() == score_on.tobytes()
    fallen, diverged = int(off.fallen.sum()), int(off.diverged.sum())
    walkers = len(cands) - fallen - diverged
    r = args.repeats
    full_steps, es_steps = steps[False].simulated // r, steps[True].simulated // r
    stopped_less = es_steps < full_steps or fallen + diverged == 0
    _, nstep = sims[True].schedule(gaits)
    print(
        f"Table-1 {args.phase} phase, generation {args.generation}: {len(cands)} candidates, age {args.age:g} d, "
        f"{sim_cfg.cycles:g} cycles (batch {nstep} steps, dt {sim_cfg.timestep} s), {nthread} rollout thread(s)"
    )
    print(f"walk {walkers}, fallen {fallen}, diverged {diverged}; best fitness {score_on.min():.4f}")
    print(
        f"steps simulated: full length {full_steps}, early stop {es_steps} "
        f"({100 * (1 - es_steps / full_steps):.1f}% fewer); steps after a fall: full "
        f"{steps[True].fallen_after_full // r}, early stop {steps[True].fallen_after // r}"
    )
    for stop in (False, True):
        name = "early stop on " if stop else "early stop off"
        print(
            f"{name}: {wall[stop]:.3f} s wall = {len(cands) / wall[stop]:.1f} candidates/s; "
            f"{cpu[stop]:.3f} s CPU"
        )
    print(f"identical Metrics and fitness: {identical}; fewer steps: {stopped_less}")
    ratio = wall[False] / wall[True]
    print(
        f"candidates_per_s_off={len(cands) / wall[False]:.2f} candidates_per_s_on={len(cands) / wall[True]:.2f} "
        f"ratio={ratio:.2f} identical={identical}"
    )
    return 0 if identical and stopped_less else 1


if __name__ == "__main__":
    sys.exit(main())
