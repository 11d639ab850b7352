"""Contact and solver alternatives measured on what matters: timestep ranking and walk measures.

For each variant of the horse model (a change to the horse's MJCF or to the compiled MjModel):
- the horse's default walk (base gait by dynamic similarity, calibrated gains) for 20 cycles at the
  runs' timestep (1 ms): falls, speed, duty factor, planted duty, slip per stance, and the
  single-thread wall time per physics step (a noisy figure on a shared machine: compare variants
  printed side by side, and repeat `base` to see the spread);
- the same perturbations of the start gait at `--dt` (the runs' 1 ms) and at the 0.5 ms reference:
  the Spearman rank correlation of the gait fitness and of the distance, the falls at both
  timesteps, mean speed and planted duty factor at both, and wall time;
- with `--against-base`, the Spearman correlation of each variant's scores at `--dt` with those of
  the first variant listed (list `base` first), and the fall agreement: does the change keep which
  candidates walk?

    python bench/contact_variants.py [--ages 180,10000] [--candidates 16] [--dt 0.001] [--against-base]
        [--variants base,elliptic,solref01,impratio10,solimp,arm2,arm4,arm8,arm4sr01,noslip]
        [--calibration DIR]

`--calibration DIR` plays that calibration folder's default walk (base gait and range, and its
friction cone) in place of the shipped one.

Variants (join several with +, e.g. spheres3+elliptic): elliptic cone; sole contact time constant
10 ms (solref01; default 20 ms); srN: sole contact time constant N ms (sr40: softer); swN: sole
solimp (0.5, 0.95, N mm), the impedance rising from 0.5 over N mm of penetration (a softer, deeper
contact); impratioN (impratio N); solimp (0.95, 0.99, 0.001); hinge
armature x2 / x4 / x8 (numerical inertia, see physics/model.py); noslip (noslip_iterations 3);
spheres4 / spheres3 / spheres2: each box sole replaced by small spheres (5 mm) on its bottom face,
at its 4 corners / toe centre and both heel corners / toe and heel centres, the contact sensors
summing over the hoof's spheres (fewer contact points, fewer constraint rows per step); tolN
(solver tolerance 1e-N; default 1e-8), itN (at most N solver iterations; default 100), lsN (line
search iterations), cg (CG solver in place of Newton). bench/results/contact_solver_2026-12-24.md
records the figures.
"""

from __future__ import annotations

import argparse
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
from scipy.stats import spearmanr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import build_spec, names  # noqa: E402
from equigait.fitness import GaitFitnessConfig, gait_fitness  # noqa: E402
from equigait.optimise.config import TIMESTEP_S  # noqa: E402
from equigait.optimise.default_walk import default_walk  # noqa: E402
from equigait.physics.model import build_mjcf, sole_geom  # noqa: E402
from equigait.physics.rollout import BatchSimulator  # noqa: E402
from equigait.physics.sim_config import SimConfig  # noqa: E402
from run_walk import calibration_cone, calibration_files  # noqa: E402
from simulation import perturbed_seeds  # noqa: E402

SOLES = [f"{names.hoof_body(h)}_sole" for h in names.HOOVES]
SPHERE_RADIUS_M = 0.005
# where each sphere sits on the sole's bottom face, in units of its half length (x) and half width (y)
SPHERE_LAYOUTS = {
    "spheres4": ((1, -1), (1, 1), (-1, -1), (-1, 1)),
    "spheres3": ((1, 0), (-1, -1), (-1, 1)),
    "spheres2": ((1, 0), (-1, 0)),
}


def sphere_soles(spec, layout: tuple[tuple[int, int], ...], timestep: float) -> mujoco.MjModel:  # type: ignore[no-untyped-def]
    """The horse with each box sole replaced by spheres on its bottom face; the first keeps the
    sole's name (friction settings find it), the contact sensors sum over the hoof body."""
    root = ET.fromstring(build_mjcf(spec, timestep=timestep))
    for hoof in names.HOOVES:
        body = root.find(f".//body[@name='{names.hoof_body(hoof)}']")
        assert body is not None
        sole = body.find(f"geom[@name='{sole_geom(hoof)}']")
        assert sole is not None
        cx, cy, cz = (float(v) for v in sole.get("pos", "0 0 0").split())
        hx, hy, hz = (float(v) for v in sole.get("size", "0 0 0").split())
        body.remove(sole)
        for i, (sx, sy) in enumerate(layout):
            ET.SubElement(
                body, "geom", name=sole_geom(hoof) + ("" if i == 0 else f"_{i}"), type="sphere",
                size=repr(SPHERE_RADIUS_M), pos=f"{cx + sx * hx!r} {cy + sy * hy!r} {cz - hz + SPHERE_RADIUS_M!r}",
                contype=sole.get("contype", "2"), conaffinity=sole.get("conaffinity", "1"), condim="3",
                friction=sole.get("friction", "1 0.005 0.0001"), mass="0",
            )  # fmt: skip
    for sensor in root.iter("contact"):
        geom2 = sensor.get("geom2", "")
        if geom2.endswith("_sole"):
            del sensor.attrib["geom2"]
            sensor.set("body2", geom2[: -len("_sole")])
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def variant(spec, name: str, timestep: float = TIMESTEP_S) -> mujoco.MjModel:  # type: ignore[no-untyped-def]
    parts = name.split("+")
    layout = next((SPHERE_LAYOUTS[p] for p in parts if p in SPHERE_LAYOUTS), None)
    m = (
        sphere_soles(spec, layout, timestep)
        if layout
        else mujoco.MjModel.from_xml_string(build_mjcf(spec, timestep=timestep))
    )
    for part in parts:
        if part == "elliptic":
            m.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        elif part.startswith("impratio"):
            m.opt.impratio = float(part[len("impratio") :])
        elif part.startswith("noslip"):
            m.opt.noslip_iterations = int(part[len("noslip") :] or 3)
        elif part == "solimp":
            for s in SOLES:
                m.geom(s).solimp[:3] = (0.95, 0.99, 0.001)
        elif part.startswith("tol"):
            m.opt.tolerance = 10.0 ** -int(part[3:])
        elif part.startswith("it"):
            m.opt.iterations = int(part[2:])
        elif part.startswith("ls"):
            m.opt.ls_iterations = int(part[2:])
        elif part == "cg":
            m.opt.solver = mujoco.mjtSolver.mjSOL_CG
        if "solref01" in part or "sr01" in part:
            for s in SOLES:
                m.geom(s).solref[:] = (0.01, 1.0)
        elif part.startswith("sr") and part[2:].isdigit():
            for s in SOLES:
                m.geom(s).solref[:] = (int(part[2:]) / 1000.0, 1.0)
        elif part.startswith("sw") and part[2:].isdigit():
            for s in SOLES:
                m.geom(s).solimp[:3] = (0.5, 0.95, int(part[2:]) / 1000.0)
        for k in (2, 4, 8):
            if f"arm{k}" in part:
                m.dof_armature[6:] *= k
    return m


def run(spec, name: str, gaits, kp, kv, config: SimConfig):  # type: ignore[no-untyped-def]
    """Metrics and wall seconds of one batch on the variant model."""
    if "elliptic" in name.split("+"):
        # BatchSimulator sets the cone from its SimConfig on every model it is given (a run
        # setting since bf8a5aa), so the variant's own opt.cone alone would be undone
        config = replace(config, cone="elliptic")
    sim = BatchSimulator(
        variant(spec, name, config.timestep), config, mass_kg=spec.mass_kg, hip_height_m=spec.hip_height_m
    )
    try:
        start = time.perf_counter()
        metrics = sim.run(gaits, kp, kv).metrics
        return metrics, time.perf_counter() - start
    finally:
        sim.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ages", default="180,10000")
    ap.add_argument("--candidates", type=int, default=16)
    ap.add_argument("--cycles", type=float, default=4.0)
    ap.add_argument("--dt", type=float, default=TIMESTEP_S, help="the timestep checked (the runs' own)")
    ap.add_argument("--reference-dt", type=float, default=0.0005)
    ap.add_argument(
        "--against-base", action="store_true", help="compare each variant's scores with the first's"
    )
    ap.add_argument(
        "--variants", default="base,elliptic,solref01,impratio10,solimp,arm2,arm4,arm8,arm4sr01,noslip"
    )
    ap.add_argument("--calibration", type=Path, default=None, help="a calibration folder's default walk")
    args = ap.parse_args()
    files = calibration_files(args.calibration)
    cone = calibration_cone(args.calibration)
    cfg = GaitFitnessConfig()
    measured = int(round(args.cycles - SimConfig().warmup_cycles))
    for age in (float(a) for a in args.ages.split(",")):
        spec = build_spec(age)
        w = default_walk(spec, **files)
        gaits = perturbed_seeds(args.candidates, np.random.default_rng(1), spread=0.15, base=w.gait)
        print(f"\n## {age:g} d")
        base_scores = None
        for name in args.variants.split(","):
            walk, wall = run(
                spec,
                name,
                [w.gait],
                w.kp[None],
                w.kv[None],
                SimConfig(cycles=20.0, timestep=args.dt, nthread=1, cone=cone),
            )
            steps = 20.0 * w.gait.period_s / args.dt
            fell = bool(walk.fallen[0] or walk.diverged[0])
            print(
                f"{name:10s} walk: fell={fell} speed={walk.speed_mps[0]:.3f} "
                f"duty={' '.join(f'{x:.3f}' for x in walk.duty_factors[0])} "
                f"planted={' '.join(f'{x:.2f}' for x in walk.planted_duty_factors[0])} "
                f"slip_cm={' '.join(f'{100 * x:.1f}' for x in walk.slip_per_stance_m[0])} "
                f"us_per_step={1e6 * wall / steps:.1f}" + (" (fell: fewer steps)" if fell else ""),
                flush=True,
            )
            res = {}
            t0 = time.perf_counter()
            for dt in (args.dt, args.reference_dt):
                res[dt] = run(
                    spec, name, gaits, w.kp, w.kv, SimConfig(cycles=args.cycles, timestep=dt, cone=cone)
                )[0]
            a, b = res[args.dt], res[args.reference_dt]
            score_a = gait_fitness(a, cfg, cycles=measured)
            rho = spearmanr(score_a, gait_fitness(b, cfg, cycles=measured)).statistic
            falls_a = a.fallen | a.diverged
            line = (
                f"{name:10s} spearman_score={rho:.3f} "
                f"spearman_distance={spearmanr(a.distance_m, b.distance_m).statistic:.3f} "
                f"falls_dt={int(falls_a.sum())} falls_reference={int((b.fallen | b.diverged).sum())} "
                f"speed={a.speed_mps.mean():.2f}/{b.speed_mps.mean():.2f} "
                f"planted={a.planted_duty_factors.mean():.2f}/{b.planted_duty_factors.mean():.2f} "
                f"wall={time.perf_counter() - t0:.1f}s"
            )
            if args.against_base:
                if base_scores is None:
                    base_scores = (score_a, falls_a)
                line += (
                    f" spearman_vs_first={spearmanr(score_a, base_scores[0]).statistic:.3f} "
                    f"fall_agreement_vs_first={int((falls_a == base_scores[1]).sum())}/{len(gaits)}"
                )
            print(line, flush=True)


if __name__ == "__main__":
    main()
