"""The default walk played on model variants of one stiffness each: the loop `bench/pelvis_hinge.py`
and `bench/fore_sling.py` share (each passes its own model builder).

For every age, lever (`bench/gait_levers.py`'s spelling) and stiffness K (`rigid`: the shipped
model), one 20-cycle walk at 1 ms on the variant model; one table row each (falls, speed against
the Froude target, duty, planted duty, slip, touchdowns, and any extra cells), then
`rows_walking=<rows that stand>/<rows>`.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import HorseSpec, build_spec  # noqa: E402
from equigait.fitness import GaitFitnessConfig  # noqa: E402
from equigait.fitness.froude import predict  # noqa: E402
from equigait.optimise.default_walk import default_walk  # noqa: E402
from equigait.physics.metrics_types import Metrics  # noqa: E402
from equigait.physics.model import build_model, default_gains  # noqa: E402
from equigait.physics.rollout import BatchSimulator  # noqa: E402
from equigait.physics.sim_config import SimConfig  # noqa: E402
from gait_levers import apply, walk_figures  # noqa: E402
from run_walk import calibration_cone, calibration_files  # noqa: E402

TIMESTEP_S = 0.001


def parse_stiffnesses(text: str, unit: str, prog: str) -> list[float | None]:
    """`--K`: 'rigid' (None) or finite numbers > 0 joined by commas; else one line, exit 2."""
    try:
        values = [None if k == "rigid" else float(k) for k in text.split(",")]
    except ValueError:
        print(
            f"{prog}: --K: expected 'rigid' or {unit} numbers joined by commas, got {text!r}", file=sys.stderr
        )
        raise SystemExit(2) from None
    if any(k is not None and not (np.isfinite(k) and k > 0) for k in values):
        print(f"{prog}: --K: every stiffness must be a finite number > 0, got {text!r}", file=sys.stderr)
        raise SystemExit(2)
    return values


def print_variant_table(
    ages: Sequence[float],
    levers: Sequence[str],
    stiffnesses: Sequence[float | None],
    *,
    unit: str,
    model_for: Callable[[HorseSpec, float], mujoco.MjModel],
    cycles: float = 20.0,
    calibration: Path | None = None,
    cone: str | None = None,
    extra_header: Sequence[str] = (),
    extra_cells: Callable[[Metrics], str] | None = None,
) -> None:
    """The table; `model_for(spec, K)` builds the variant at the adult stiffness K (it scales K to
    the horse itself); `extra_cells(m)` gives a walking row's cells after the touchdowns, ending in
    '|' (a fallen row gets empty ones)."""
    cone = cone or calibration_cone(calibration)
    fit = GaitFitnessConfig()
    walking = rows = 0
    head = ["age d", "lever", f"K {unit}", "falls", "speed (target) m/s", "duty LF RF LH RH", "planted"]
    head += ["slip cm", "touchdowns", *extra_header]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for age in ages:
        spec = build_spec(age)
        w = default_walk(spec, **calibration_files(calibration))
        target = float(predict(spec.hip_height_m, fit.froude).speed_mps)
        defaults = default_gains(spec)
        for lv in levers:
            gait, kp, kv = apply(lv, w.gait, w.kp, w.kv, defaults)
            for k in stiffnesses:
                model = build_model(spec, timestep=TIMESTEP_S) if k is None else model_for(spec, k)
                config = SimConfig(cycles=cycles, timestep=TIMESTEP_S, cone=cone, nthread=1)
                with BatchSimulator(
                    model, config, mass_kg=spec.mass_kg, hip_height_m=spec.hip_height_m
                ) as sim:
                    m = sim.run([gait], kp[None], kv[None]).metrics
                fell = bool(m.fallen[0] or m.diverged[0])
                rows += 1
                walking += not fell
                tail = ""
                if extra_cells is not None:
                    tail = " " + ("|" * len(extra_header) if fell else extra_cells(m))
                print(
                    f"| {age:g} | {lv} | {'rigid' if k is None else f'{k:g}'} | {'yes' if fell else 'no'} | "
                    f"{m.speed_mps[0]:.3f} ({target:.3f}) {walk_figures(m, 0)}{tail}",
                    flush=True,
                )
    print(f"rows_walking={walking}/{rows}")
