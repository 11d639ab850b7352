"""Benchmark of the batch simulation hot path (printed figures, not a test).

For a batch of perturbed seed walks on one horse it measures BatchSimulator.run() (control tables,
model copies with per-candidate gains, mujoco.rollout, metrics) at 1 and 2 threads against the raw
C cost of the same work measured in the same run: every candidate of the batch stepped by
`mujoco.mj_step` on its own gains from the same start state with the same per-step controls (the
same trajectories, bit for bit), less the Python cost of that loop (see `raw_step_us`). The gaits
are perturbations of the shipped base-model gait on the gains it was calibrated with, so both
sides simulate walking. Each figure is the best of `--repeats` runs.

    python bench/simulation.py [--age 365] [--candidates 75] [--cycles 4] [--repeats 2] [--timestep 0.001]

`--timestep` defaults to the runs' own (optimise.config.TIMESTEP_S, 1 ms since 2026-12-19); the figures in
bench/results before 2026-12-20 (third session) were measured at the then default 2 ms.

Last line: overhead_vs_raw_mj_step=<percent> thread_scaling_2=<x>
(overhead: 1-thread run() CPU time per physics step over raw mj_step CPU time per step, minus 1;
thread scaling: wall time of 1 thread over 2 threads, so it needs two otherwise idle cores.)
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import mujoco
import numpy as np

from equigait.anatomy import build_spec
from equigait.gait import Curve, Gait, Term
from equigait.optimise.calibration_data import load_base_gait, load_sd_multipliers
from equigait.optimise.config import TIMESTEP_S
from equigait.physics.model import default_gains
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import SimConfig


def perturbed_seeds(
    n: int, rng: np.random.Generator, spread: float = 0.05, base: Gait | None = None
) -> list[Gait]:
    seed = base or load_base_gait()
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


_TRIVIAL = (
    "<mujoco><worldbody><body><joint name='j' type='hinge'/><geom size='0.1' mass='1'/></body>"
    "</worldbody><actuator><motor joint='j'/></actuator></mujoco>"
)


def raw_step_us(
    sim: BatchSimulator, gaits: list[Gait], kp: np.ndarray, kv: np.ndarray, runs: int, rows: np.ndarray
) -> float:
    """Per-step CPU cost of MuJoCo's own stepping of exactly the batch's work.

    Every candidate is stepped by `mj_step` from the same start state with its own gains and the
    same per-step controls, so it follows the same trajectory as in the rollout (bit for bit), for
    exactly the `rows` steps run() simulated of it (its early stop's): steps differ in cost (a
    fallen horse's, with fewer hooves on the ground, are cheaper), so a baseline that stepped every
    candidate to the batch's end would average in steps run() never takes. The
    Python cost of that loop (a ctrl copy and one binding call a step) is measured by the same loop
    on a one-hinge model and subtracted; that model's own stepping, which the subtraction takes away
    too, is added back as measured by the same number of its steps in one C loop (`mj_step(...,
    nstep=)`, no Python between steps). What remains errs low by the binding's per-call cost, so
    the overhead ratio errs high.
    """
    _, nstep = sim.schedule(gaits)
    nb = len(gaits)
    control = sim.control_table(gaits, nstep).copy()
    models = sim.models_for(np.broadcast_to(kp, (nb, kp.size)), np.broadcast_to(kv, (nb, kv.size)))
    datas = [mujoco.MjData(m) for m in models]
    tiny = mujoco.MjModel.from_xml_string(_TRIVIAL)
    tiny_data = mujoco.MjData(tiny)
    best = np.inf
    for _ in range(runs):
        for m, d in zip(models, datas, strict=True):
            mujoco.mj_setState(m, d, sim.initial_state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        start = time.process_time()
        for b, (m, d) in enumerate(zip(models, datas, strict=True)):
            ctrl = control[b]
            for t in range(int(rows[b])):
                d.ctrl[:] = ctrl[t]
                mujoco.mj_step(m, d)
        loop = time.process_time() - start
        start = time.process_time()
        for b in range(nb):
            ctrl = control[b]
            for t in range(int(rows[b])):
                tiny_data.ctrl[:] = ctrl[t, :1]
                mujoco.mj_step(tiny, tiny_data)
        python = time.process_time() - start
        start = time.process_time()
        mujoco.mj_step(tiny, tiny_data, nstep=int(rows.sum()))
        tiny_own = time.process_time() - start
        best = min(best, loop - python + tiny_own)
    return 1e6 * best / int(rows.sum())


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
        "metrics": lambda: sim.metrics_of(sensordata, state, control, windows),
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
    ap.add_argument("--age", type=float, default=365.0)
    ap.add_argument("--candidates", type=int, default=75)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timestep", type=float, default=TIMESTEP_S)
    args = ap.parse_args()

    spec = build_spec(args.age)
    # the gains the pipeline evolves the base gait with: the calibration's double of the adult's defaults
    km, bm = load_sd_multipliers()
    kp, kv = (np.asarray(a, dtype=np.float64) for a in default_gains(build_spec(10_000)))
    kp, kv = kp * km, kv * bm
    gaits = perturbed_seeds(args.candidates, np.random.default_rng(args.seed))
    config = SimConfig(cycles=args.cycles, timestep=args.timestep)
    timings: dict[int, float] = {}
    cpu_1thread = np.inf
    raw = np.nan
    for nthread in (1, 2):
        with BatchSimulator(spec, replace(config, nthread=nthread)) as sim:
            _, nstep = sim.schedule(gaits)
            best = np.inf
            before = sim.steps.simulated
            for _ in range(args.repeats):
                start, cpu = time.perf_counter(), time.process_time()
                result = sim.run(gaits, kp, kv)
                best = min(best, time.perf_counter() - start)
                if nthread == 1:
                    cpu_1thread = min(cpu_1thread, time.process_time() - cpu)
            timings[nthread] = best
            # steps run() really simulated: early stop ends each candidate at its own window's end
            # plus the metrics' look-ahead (and at a fall), not at the batch's longest run
            steps = (sim.steps.simulated - before) // args.repeats
            parts = python_side_ms(sim, gaits, kp, kv, args.repeats)
            model = sim.model
            if nthread == 1:
                raw = raw_step_us(sim, gaits, kp, kv, args.repeats, sim.steps.last_rows)
    m = result.metrics
    print(
        f"batch {len(gaits)} candidates x {nstep} steps ({config.cycles:g} cycles, dt {config.timestep} s; "
        f"{steps} steps simulated with early stop), "
        f"nq {model.nq}, nv {model.nv}, nu {model.nu}, nsensordata {model.nsensordata}"
    )
    print(
        f"fallen {int(m.fallen.sum())}, diverged {int(m.diverged.sum())}, mean speed {m.speed_mps.mean():.3f} m/s"
    )
    print(f"raw mj_step (same candidates, controls and trajectories, 1 thread): {raw:.2f} us/step (CPU time)")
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
