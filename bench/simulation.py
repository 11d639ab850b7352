"""Benchmark of the batch simulation hot path (printed figures, not a test).

For a batch of perturbed seed walks on one horse it measures BatchSimulator.run() (control tables,
model copies with per-candidate gains, mujoco.rollout, metrics) at 1 and 2 threads against the raw
C cost of the same model, `mujoco.mj_step(m, d, nstep=N)` with constant (standing) ctrl, measured in
the same run. Each figure is the best of `--repeats` runs.

    python bench/simulation.py [--age 300] [--candidates 75] [--cycles 4] [--repeats 2]

Last line: overhead_vs_raw_mj_step=<percent> thread_scaling_2=<x>
(overhead: 1-thread run() CPU time per physics step over raw mj_step CPU time per step, minus 1;
thread scaling: wall time of 1 thread over 2 threads, so it needs two otherwise idle cores.)
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from equigait.anatomy import build_spec
from equigait.gait import Curve, Gait, Term, seed_gait
from equigait.physics.metrics import compute_metrics
from equigait.physics.model import default_gains
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import SimConfig


def perturbed_seeds(n: int, rng: np.random.Generator, spread: float = 0.1) -> list[Gait]:
    seed = seed_gait()
    gaits = []
    for i in range(n):
        curves = {
            ch: Curve(
                c.offset_deg + rng.normal(0.0, 2.0 * spread),
                tuple(
                    Term(
                        t.amplitude_deg * (1 + rng.normal(0.0, spread)),
                        t.harmonic,
                        t.phase_rad + rng.normal(0.0, spread),
                        t.kind,
                    )
                    for t in c.terms
                ),
            )
            for ch, c in seed.curves.items()
        }
        period = seed.period_s * (1 + rng.uniform(-spread, spread) / 2)
        gaits.append(Gait(period_s=period, curves=curves, limb_phases=seed.limb_phases, name=f"p{i}"))
    return gaits


def raw_step_us(model: mujoco.MjModel, initial_state: np.ndarray, nstep: int, runs: int) -> float:
    """Per-step cost of the C loop from the standing state with constant ctrl."""
    data = mujoco.MjData(model)
    best = np.inf
    for _ in range(runs):
        mujoco.mj_setState(model, data, initial_state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        data.ctrl[:] = 0.0
        start = time.process_time()
        mujoco.mj_step(model, data, nstep=nstep)
        best = min(best, time.process_time() - start)
    return 1e6 * best / nstep


def python_side_ms(
    sim: BatchSimulator, gaits: list[Gait], kp: np.ndarray, kv: np.ndarray, repeats: int
) -> dict[str, float]:
    """Milliseconds of each numpy/Python part of run(), timed on their own (immune to CPU contention
    from other processes, unlike the end-to-end ratio)."""
    windows, nstep = sim.schedule(gaits)
    nb = len(gaits)
    kp_b, kv_b = np.broadcast_to(kp, (nb, kp.size)), np.broadcast_to(kv, (nb, kv.size))
    state = sim._state.view(nb, nstep, sim.initial_state.size)
    sensordata = sim._sensordata.view(nb, nstep, sim.model.nsensordata)
    control = sim._control.view(nb, nstep, kp.size)
    parts = {
        "gains": lambda: sim.models_for(kp_b, kv_b),
        "control table": lambda: sim.control_table(gaits, nstep, out=control),
        "metrics": lambda: compute_metrics(
            sensordata,
            state,
            control,
            sim.layout,
            windows,
            sim.config,
            dt=sim.config.timestep,
            t0=sim.t0,
            mass_kg=sim.mass_kg,
            hip_height_m=sim.hip_height_m,
            standing_height_m=sim.standing_height_m,
        ),
    }
    out = {}
    for name, fn in parts.items():
        best = np.inf
        for _ in range(repeats + 1):
            start = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - start)
        out[name] = 1e3 * best
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--age", type=float, default=300.0)
    ap.add_argument("--candidates", type=int, default=75)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    spec = build_spec(args.age)
    kp, kv = (np.asarray(a, dtype=np.float64) for a in default_gains(spec))
    gaits = perturbed_seeds(args.candidates, np.random.default_rng(args.seed))
    config = SimConfig(cycles=args.cycles)
    timings: dict[int, float] = {}
    cpu_1thread = np.inf
    for nthread in (1, 2):
        with BatchSimulator(spec, SimConfig(cycles=args.cycles, nthread=nthread)) as sim:
            _, nstep = sim.schedule(gaits)
            best = np.inf
            for _ in range(args.repeats):
                start, cpu = time.perf_counter(), time.process_time()
                result = sim.run(gaits, kp, kv)
                best = min(best, time.perf_counter() - start)
                if nthread == 1:
                    cpu_1thread = min(cpu_1thread, time.process_time() - cpu)
            timings[nthread] = best
            parts = python_side_ms(sim, gaits, kp, kv, args.repeats)
            model, state0 = sim.model, sim.initial_state
    steps = len(gaits) * nstep
    raw = raw_step_us(model, state0, min(steps, 60_000), args.repeats)
    m = result.metrics
    print(
        f"batch {len(gaits)} candidates x {nstep} steps ({config.cycles:g} cycles, dt {config.timestep} s), "
        f"nq {model.nq}, nv {model.nv}, nu {model.nu}, nsensordata {model.nsensordata}"
    )
    print(
        f"fallen {int(m.fallen.sum())}, diverged {int(m.diverged.sum())}, mean speed {m.speed_mps.mean():.3f} m/s"
    )
    print(f"raw mj_step (C loop, constant ctrl, 1 thread): {raw:.2f} us/step (CPU time)")
    print(f"1-thread run(): {1e6 * cpu_1thread / steps:.2f} us/step (CPU time)")
    for nthread, run_s in timings.items():
        per_step = 1e6 * run_s / steps
        print(
            f"{nthread} thread(s): run() {run_s:.3f} s = {len(gaits) / run_s:.1f} candidates/s, "
            f"{per_step:.2f} us/step effective ({per_step * nthread:.2f} us/step/thread, {per_step / raw:.3f} x raw)"
        )
    total_ms = sum(parts.values())
    print(
        "python side of run() (best of repeats): "
        + ", ".join(f"{k} {v:.1f} ms" for k, v in parts.items())
        + f"; total {total_ms:.1f} ms = {100 * total_ms / 1e3 / (raw * 1e-6 * steps):.2f}% of the batch's raw step time"
    )
    # CPU time, not wall time: the ratio then survives other processes competing for the cores
    overhead = 100.0 * (1e6 * cpu_1thread / steps / raw - 1.0)
    scaling = timings[1] / timings[2]
    print(f"overhead_vs_raw_mj_step={overhead:.1f}% thread_scaling_2={scaling:.2f}")


if __name__ == "__main__":
    main()
