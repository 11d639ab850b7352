"""Do two versions of equigait rank the same candidates alike? (a check for changes of what is
simulated: early stop, contact models; printed figures and an exit code, not a test).

`score` scores fixed batches with whatever equigait is on PYTHONPATH and writes their fitness:
generation 0 of the Table-1 gait phase and s-d phase (75 GE individuals each, the centre one
among them) for horses of 4000 and 365 days, GE seeds 1 and 2: 600 candidates. The s-d values are
fixed (the calibration's multipliers of each horse's default gains), not swept, so both versions
score the same phenotypes. `compare` reads two such files and prints, per batch and over all:
Spearman's rank correlation of the fitness, the agreement of the walk / fail split (a candidate
fails when it fell or diverged: its fitness is above the walking bound), and whether the walkers'
fitness is bit-identical. Exit 1 unless Spearman >= 0.95 and agreement >= 98 % over all (issue 14).

    git archive <commit> src | tar -x -C /tmp/old            # the version before the change
    PYTHONPATH=/tmp/old/src python bench/rank_agreement.py score /tmp/old.npz
    PYTHONPATH=src python bench/rank_agreement.py score /tmp/new.npz
    PYTHONPATH=src python bench/rank_agreement.py compare /tmp/old.npz /tmp/new.npz

`score` uses only APIs older versions have too (Pipeline.problem, Engine, PhenotypeFitness).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import spearmanr

AGES = (4000.0, 365.0)
PHASES = ("gait", "sd")
SEEDS = (1, 2)


def generation_zero(age: float, seed: int, phase: str, run_dir: Path) -> tuple[Any, list[str]]:
    """The Table-1 search's problem fitness and its first generation's phenotypes for that horse,
    seed and phase ("sd" or "gait"), from the shipped calibration (a pipeline in `run_dir`)."""
    from equigait.ge import Engine, dialect_for, load_params, parse_grammar
    from equigait.io import data_path
    from equigait.optimise.calibration_data import load_sd_multipliers
    from equigait.optimise.config import OptimiseConfig
    from equigait.optimise.pipeline import Pipeline
    from equigait.optimise.space import joint_gains_to_channels

    params = load_params(data_path("table1.toml"))
    km, bm = load_sd_multipliers()
    pipe = Pipeline(OptimiseConfig(age_days=age, params=params, seed=seed), run_dir)
    k, b = joint_gains_to_channels(pipe.start.base_kp * km, pipe.start.base_kv * bm)
    index = 0 if phase == "sd" else 1
    problem = pipe.problem(index, phase, phase, params.generations, pipe.base_gait, k, b)
    grammar = parse_grammar(problem.grammar_text, dialect=dialect_for(problem.params.codon_consumption))
    seeds = [problem.start_genome] if problem.start_genome is not None else []
    return problem.fitness, Engine(grammar, problem.params, problem.seed, seed_genomes=seeds).ask()


def score(out: Path) -> None:
    arrays: dict[str, np.ndarray] = {}
    for age in AGES:
        for phase in PHASES:
            for seed in SEEDS:
                with tempfile.TemporaryDirectory() as tmp:
                    fit, phenotypes = generation_zero(age, seed, phase, Path(tmp) / "run")
                    bound = fit.gait_config.walking_bound  # type: ignore[attr-defined]
                    if phase == "sd":
                        bound += fit.sd_config.walking_bound  # type: ignore[attr-defined]
                    key = f"age{age:g}_{phase}_seed{seed}"
                    arrays[key] = np.asarray(fit(phenotypes), dtype=np.float64)
                    arrays[key + "__phenotypes"] = np.asarray(phenotypes)
                    arrays[key + "__bound"] = np.asarray(bound)
                    print(f"{key}: {len(phenotypes)} candidates scored", flush=True)
    np.savez(out, **arrays)


def compare(old_path: Path, new_path: Path) -> int:
    old, new = np.load(old_path), np.load(new_path)
    keys = [k for k in old.files if "__" not in k]
    all_old, all_new, fail_old, fail_new = [], [], [], []
    print("| batch | n | walk (old, new) | walkers bit-identical | Spearman | Spearman among failed |")
    print("|---|---|---|---|---|---|")
    for k in keys:
        if not np.array_equal(old[k + "__phenotypes"], new[k + "__phenotypes"]):
            print(f"{k}: the versions scored different phenotypes; not comparable")
            return 1
        fo, fn, bound = old[k], new[k], float(old[k + "__bound"])
        wo, wn = fo <= bound, fn <= bound
        same = bool((wo == wn).all() and fo[wo].tobytes() == fn[wn].tobytes())
        both = ~wo & ~wn
        rho = spearmanr(fo, fn).statistic
        rho_f = spearmanr(fo[both], fn[both]).statistic if both.sum() > 2 else float("nan")
        print(
            f"| {k} | {fo.size} | {wo.sum()}, {wn.sum()} | {same} | {rho:.4f} | {rho_f:.4f} (n={both.sum()}) |"
        )
        all_old.append(fo)
        all_new.append(fn)
        fail_old.append(~wo)
        fail_new.append(~wn)
    fo, fn = np.concatenate(all_old), np.concatenate(all_new)
    rho = float(spearmanr(fo, fn).statistic)
    agree = float((np.concatenate(fail_old) == np.concatenate(fail_new)).mean())
    ok = rho >= 0.95 and agree >= 0.98
    print(f"spearman={rho:.4f} fall_agreement={100 * agree:.2f}% candidates={fo.size} ok={ok}")
    return 0 if ok else 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("score")
    s.add_argument("out", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("old", type=Path)
    c.add_argument("new", type=Path)
    args = ap.parse_args()
    if args.cmd == "score":
        score(args.out)
        return 0
    return compare(args.old, args.new)


if __name__ == "__main__":
    sys.exit(main())
