"""MJX backend throughput: candidates per second at batch sizes 75, 2,250 and 8,192 for 4 gait cycles,
and the paper-scale experiment's estimated wall time on this device.

Candidates: the yearling's (365 days) transferred base gait with its default gains, each candidate's
period and gains jittered by a fixed seed (as a generation's candidates differ). For each batch
size: one untimed call (the XLA compile, reported), then the best of REPEATS timed calls of
`MjxSimulator.run` (stepping on the device, the rows' transfer back and the same `compute_metrics`
as the C path), and, separately, the stepping alone (`simulate_rows`). The C path (`BatchSimulator`,
2 threads) is measured at batch 75 on the same inputs for comparison.

Paper-scale estimate: 30 runs x 5 series x 2 models, ~5,500 evaluations per run of ~2,400 steps
(issue 15) = 1.65 M evaluations, ~3.96 G candidate-steps; at batch 2,250 (one generation of 30
lockstep runs x 75) the estimate is evaluations / (candidates per second), scaled from the measured
steps per candidate to 2,400.

--quick: batch 75 only, 1 cycle (0.5 warm-up), 1 repeat: a CPU smoke run (~2 min on 2 busy cores).
On an accelerator (one prepared call, ~10 min at most): `python bench/mjx.py --repeats 1`, then
`--precision float32 --batches 2250 --repeats 1` for the float32 figure. The C baseline is measured
on that machine's CPU with 2 threads (the project's 2-core path), so its ratio holds on one host.
Last line: ``device=<name> cand_per_s_2250=<n> paper_scale_h=<x>`` (the largest batch measured when
2,250 was not).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from equigait.anatomy import build_spec
from equigait.optimise.default_walk import default_walk
from equigait.physics.mjx_backend import CPU_MAX_CHUNK, MjxSimulator
from equigait.physics.mjx_model import import_mjx
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import SimConfig

YEARLING_DAYS = 365
REPEATS = 3
PAPER_EVALUATIONS = 30 * 5 * 2 * 5_500
PAPER_STEPS = 2_400


def candidates(n: int, seed: int = 0) -> tuple[list, np.ndarray, np.ndarray]:
    spec = build_spec(YEARLING_DAYS)
    walk = default_walk(spec)
    rng = np.random.default_rng(seed)
    gaits = [replace(walk.gait, period_s=walk.gait.period_s * f) for f in rng.uniform(0.95, 1.05, n)]
    kp = walk.kp[None, :] * rng.uniform(0.9, 1.1, (n, 1))
    kv = walk.kv[None, :] * rng.uniform(0.9, 1.1, (n, 1))
    return gaits, kp, kv


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="batch 75, 1 cycle, 1 repeat (CPU smoke run)")
    ap.add_argument("--precision", choices=("float32", "float64"), default="float64")
    ap.add_argument("--batches", type=int, nargs="*", default=None)
    ap.add_argument("--repeats", type=int, default=None, help=f"timed calls per figure (default {REPEATS})")
    ap.add_argument("--chunk", type=int, default=None, help="MjxSimulator batch_chunk (default: whole batch)")
    args = ap.parse_args()
    jax, _ = import_mjx()
    device = jax.devices()[0]
    print(f"device: {device.platform} {device.device_kind} ({device})")
    if args.quick:
        config = SimConfig(cycles=1.0, warmup_cycles=0.5, ramp_cycles=0.5)
        batches, repeats = args.batches or [75], 1
    else:
        config = SimConfig(cycles=4.0)
        batches, repeats = args.batches or [75, 2_250, 8_192], REPEATS
    repeats = args.repeats or repeats
    spec = build_spec(YEARLING_DAYS)
    sim = MjxSimulator(spec, config, precision=args.precision, batch_chunk=args.chunk)
    cap = f" (at most {CPU_MAX_CHUNK} lanes per program on a CPU)" if sim.device.platform == "cpu" else ""
    print(f"precision {args.precision}, batch_chunk {args.chunk or 'whole batch'}{cap}")
    rate: dict[int, float] = {}
    steps_per_candidate = 0
    for nb in batches:
        gaits, kp, kv = candidates(nb)
        windows, nstep = sim.schedule(gaits)
        steps_per_candidate = nstep
        t = time.perf_counter()
        sim.run(gaits, kp, kv)
        compile_s = time.perf_counter() - t
        run_s = best_of(lambda g=gaits, a=kp, b=kv: sim.run(g, a, b), repeats)
        step_s = best_of(lambda g=gaits, a=kp, b=kv: sim.simulate_rows(g, a, b), repeats)
        rate[nb] = nb / run_s
        print(
            f"batch {nb:>5}: {nstep} steps, first call {compile_s:.1f} s (compile + run), "
            f"run {run_s:.2f} s = {nb / run_s:.1f} cand/s ({nb * nstep / run_s / 1e3:.1f} k cand-steps/s), "
            f"stepping only {step_s:.2f} s = {nb / step_s:.1f} cand/s",
            flush=True,
        )
    gaits, kp, kv = candidates(75)
    with BatchSimulator(spec, config) as c:
        c.run(gaits, kp, kv)
        c_s = best_of(lambda: c.run(gaits, kp, kv), repeats)
    print(f"C MuJoCo ({c.nthread} threads), batch 75: {c_s:.2f} s = {75 / c_s:.1f} cand/s")
    nb = 2_250 if 2_250 in rate else max(rate)
    per_s = rate[nb] * steps_per_candidate / PAPER_STEPS  # candidates/s at the paper's run length
    hours = PAPER_EVALUATIONS / per_s / 3600.0
    print(
        f"paper scale ({PAPER_EVALUATIONS:,} evaluations of {PAPER_STEPS} steps) at batch {nb}: "
        f"{hours:.2f} h on this device [ESTIMATE: from measured cand/s scaled by steps]"
    )
    print(
        f"device={device.platform}:{device.device_kind} cand_per_s_{nb}={rate[nb]:.1f} paper_scale_h={hours:.2f}"
    )


if __name__ == "__main__":
    main()
