"""The start from standing in the measured figures: how long it lasts, what it biases, and whether the
search's short window ranks candidates as steady walking does. Printed figures, not a test.

Every run starts at rest in the stand keyframe and ramps into its gait over half a cycle; metrics
leave out one start-up cycle (`SimConfig.warmup_cycles`). The search scores cycles 1-4, the walk
checks cycles 1-20. Per age, the default walk (shipped base gait on the calibrated gains, 1 ms)
measured over:

- `1-4`: the search's window; `1-20`: the walk checks'; `5-25`: after five start-up cycles;
- `mirror 1-20`: the same walk with the right side's limb phases given to the left (the right hind
  steps first). The horse is mirror-symmetric, so a per-hoof difference that swaps sides here is
  the start's, not the walk's.

`--ranking` also scores generation 0 of the Table-1 gait phase (75 GE individuals, seeds 1 and 2,
ages 4000, 700, 365 d) over windows 1-4, 2-5, 2-6 and 4-7 against cycles 4-14 and prints, per
batch, Spearman's rho among candidates that walk both, over all, the walk/fall agreement and how
many of the ten best are the same (about 3 min on 2 cores).

`--phases 0,0.125,...` also starts the same default walk at each of those gait phases instead of 0
(LH touching down; every limb phase and the neck and head curves shifted, so the walk once going is
the same) and measures cycles 1-20: which hoof the start shortens, and how far it turns the horse
(lateral drift per 10 cycles, heading change).

    python bench/start_up.py [--ages 10000,700,365] [--ranking] [--phases 0,0.125,0.25,0.375,0.5]

Last line: `start_settled=<ages whose fore and hind pairs' duty factors agree within 0.003 over
5-25>/<ages that walk>`.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from equigait.anatomy import build_spec
from equigait.fitness import GaitFitnessConfig
from equigait.fitness.froude import predict
from equigait.gait import Gait
from equigait.optimise.default_walk import default_walk
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))  # rank_agreement, a sibling bench

MIRROR = {"LH": 0.5, "LF": 0.75, "RH": 0.0, "RF": 0.25}
WINDOWS = (("1-4", 1.0, 4.0, False), ("1-20", 1.0, 20.0, False), ("5-25", 5.0, 25.0, False))
RANK_WINDOWS = ((1.0, 4.0), (2.0, 5.0), (2.0, 6.0), (4.0, 7.0))
RANK_REFERENCE = (4.0, 14.0)
SETTLED = 0.003


def walk_table(ages: list[float]) -> tuple[int, int]:
    print(
        "| age d | window | speed (Froude) m/s | duty LF RF LH RH | LF-RF | planted LF RF LH RH | slip cm |"
    )
    print("|---|---|---|---|---|---|---|")
    settled = walking = 0
    froude = GaitFitnessConfig().froude
    for age in ages:
        spec = build_spec(age)
        w = default_walk(spec)
        target = float(predict(spec.hip_height_m, froude).speed_mps)
        rows = [(n, a, b, w.gait) for n, a, b, _ in WINDOWS]
        rows.append(("mirror 1-20", 1.0, 20.0, replace(w.gait, limb_phases=MIRROR)))
        for name, warmup, cycles, gait in rows:
            cfg = SimConfig(cycles=cycles, warmup_cycles=warmup, timestep=0.001)
            m = simulate(spec, [gait], w.kp[None], w.kv[None], cfg).metrics
            if m.fallen[0] or m.diverged[0]:
                print(f"| {age:g} | {name} | falls | | | | |")
                continue
            d = m.duty_factors[0]
            duty = " ".join(f"{x:.3f}" for x in d)
            planted = " ".join(f"{x:.3f}" for x in m.planted_duty_factors[0])
            slip = " ".join(f"{100 * x:.1f}" for x in m.slip_per_stance_m[0])
            speed = f"{m.speed_mps[0]:.3f} ({target:.3f})"
            print(f"| {age:g} | {name} | {speed} | {duty} | {d[0] - d[1]:+.4f} | {planted} | {slip} |")
            if name == "5-25":
                walking += 1
                settled += int(abs(d[0] - d[1]) < SETTLED and abs(d[2] - d[3]) < SETTLED)
    return settled, walking


def started_at(gait: Gait, phase: float) -> Gait:
    """The same walk started at gait phase `phase`: targets(t) = old targets(t + phase T)."""
    curves = dict(gait.curves)
    for c in ("neck", "head"):  # the channels on the gait's own phase (no limb phase)
        shift = 2.0 * np.pi * phase
        curves[c] = replace(
            curves[c],
            terms=tuple(replace(t, phase_rad=t.phase_rad + shift * t.harmonic) for t in curves[c].terms),
        )
    phases = {h: (p - phase) % 1.0 for h, p in gait.limb_phases.items()}
    return replace(gait, curves=curves, limb_phases=phases)


def phase_table(ages: list[float], phases: list[float]) -> int:
    """Cycles 1-20 of each age's default walk started at each gait phase; how many starts walk."""
    print(
        "\n| age d | start phase | speed m/s | duty LF RF LH RH | lowest fore | drift m / 10 cycles | heading deg |"
    )
    print("|---|---|---|---|---|---|---|")
    walking = 0
    for age in ages:
        spec = build_spec(age)
        w = default_walk(spec)
        gaits = [started_at(w.gait, p) for p in phases]
        n = len(gaits)
        cfg = SimConfig(cycles=21.0, warmup_cycles=1.0, timestep=0.001)
        m = simulate(spec, gaits, np.repeat(w.kp[None], n, 0), np.repeat(w.kv[None], n, 0), cfg).metrics
        for i, p in enumerate(phases):
            if m.fallen[i] or m.diverged[i]:
                print(f"| {age:g} | {p:g} | falls | | | | |")
                continue
            walking += 1
            d = m.duty_factors[i]
            print(
                f"| {age:g} | {p:g} | {m.speed_mps[i]:.3f} | {' '.join(f'{x:.3f}' for x in d)} | {min(d[0], d[1]):.3f} | "
                f"{m.lateral_drift_m[i]:+.3f} | {m.heading_change_deg[i]:+.2f} |"
            )
    return walking


def window_scores(fit: Any, phenotypes: list[str], warmup: float, cycles: float) -> np.ndarray:
    """The search's fitness of each phenotype, measured over cycles warmup..cycles."""
    f = replace(fit, sim=replace(fit.sim, cycles=cycles, warmup_cycles=warmup))
    return np.asarray(f(phenotypes), dtype=np.float64)


def ranking() -> None:
    from scipy.stats import spearmanr

    from rank_agreement import generation_zero

    ref_name = f"{RANK_REFERENCE[0]:g}-{RANK_REFERENCE[1]:g}"
    print(
        f"\n| age d | seed | window vs {ref_name} | rho (walkers) | rho (all) | walk/fall agreement | same of 10 best |"
    )
    print("|---|---|---|---|---|---|---|")
    for age in (4000.0, 700.0, 365.0):
        for seed in (1, 2):
            with tempfile.TemporaryDirectory() as tmp:
                fit, phenotypes = generation_zero(age, seed, "gait", Path(tmp) / "run")
                bound = fit.gait_config.walking_bound  # type: ignore[attr-defined]
                ref = window_scores(fit, phenotypes, *RANK_REFERENCE)
                for warmup, cycles in RANK_WINDOWS:
                    s = window_scores(fit, phenotypes, warmup, cycles)
                    both = (s <= bound) & (ref <= bound)
                    rho = spearmanr(s[both], ref[both]).statistic if both.sum() > 2 else float("nan")
                    agree = float(np.mean((s <= bound) == (ref <= bound)))
                    same = len(set(np.argsort(s)[:10]) & set(np.argsort(ref)[:10]))
                    print(
                        f"| {age:g} | {seed} | {warmup:g}-{cycles:g} | {rho:.3f} (n={int(both.sum())}) | "
                        f"{spearmanr(s, ref).statistic:.3f} | {agree:.3f} | {same} |",
                        flush=True,
                    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000,700,365")
    ap.add_argument("--ranking", action="store_true")
    ap.add_argument("--phases", default=None, help="gait phases to start at, e.g. 0,0.375")
    a = ap.parse_args()
    ages = [float(x) for x in a.ages.split(",")]
    settled, walking = walk_table(ages)
    if a.ranking:
        ranking()
    if a.phases:
        phases = [float(x) for x in a.phases.split(",")]
        print(f"start_phases_walking={phase_table(ages, phases)}/{len(ages) * len(phases)}")
    print(f"start_settled={settled}/{walking}")


if __name__ == "__main__":
    main()
