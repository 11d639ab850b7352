"""The floor a walk needs once it walks, apart from the start it walks from. Printed figures.

A walk replayed from standing on another floor tests two things at once: the start (half a cycle
ramping the targets from square standing into the gait) and the walk. This bench takes them apart:

1. switch: each walk runs `--switch-cycle` (6) cycles on the nominal floor (friction 0.8 on the
   pyramidal cone, `SimConfig`'s defaults), then the rest of its `--cycles` (20) on each floor of
   `--floors` (`MU@CONE`; MuJoCo's pyramid held at the nominal floor's softness by
   `floor_impratio`, as every friction replay is; `physics.floor_switch`). It walks the same walk
   there when it does not fall (SimConfig's fall limits) and its speed over the switched cycles is
   within 5 % of the unswitched run's over the same cycles (the timestep checks' tolerance). A walk that needs its
   hooves to slide falls or changes its walk on a grippier floor; one that needs more grip than
   the floor gives, on a slipperier one.
2. starts: each walk from standing on the nominal floor with its targets ramped in over each of
   `--ramps` cycles (SimConfig.ramp_cycles; every run and check uses 0.5), measured over cycles
   max(1, ramp + 0.5) to 20: walks or falls, and its speed; the same walk as the runs' own start
   (ramp 0.5) when it walks within 5 % of that start's speed.

The state carried across the switch is MuJoCo's full physics state (time, qpos, qvel, act); the
solver's warm start is not, so a switch to the nominal floor itself continues the walk to within
a fraction of a per cent, not bit for bit (tests/physics/test_floor_switch.py,
tests/gait/test_floor_switch.py).

    python bench/floor_switch.py [--ages 10000,540,365] [--runs DIR...] [--calibration DIR]
        [--floors 0.6@pyramidal,1.2@pyramidal,0.8@elliptic,1.2@elliptic] [--switch-cycle 6]
        [--ramps 0.25,0.4,0.5,0.6,0.75,1.0]

Last line: `switch_same_walk=<walk-floor pairs that walk the same walk>/<pairs>
start_walks=<walk-ramp pairs that walk 20 cycles from standing>/<pairs>
start_same_walk=<walk-ramp pairs, ramps other than 0.5, that walk the walk of the 0.5 start>/<pairs>`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from equigait.anatomy import HorseSpec
from equigait.errors import InputError
from equigait.fitness.walk_checks import LIMITS
from equigait.gait import Gait
from equigait.physics.floor_switch import simulate_switched
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import CONES, DEFAULT_FRICTION, MAX_FRICTION, SimConfig, start_overrides

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import replay_walks  # noqa: E402

SAME_SPEED = LIMITS["dt_speed_rel"]  # the timestep checks' tolerance: speed within 5 %
DEFAULT_FLOORS = "0.6@pyramidal,1.2@pyramidal,0.8@elliptic,1.2@elliptic"
DEFAULT_RAMPS = "0.25,0.4,0.5,0.6,0.75,1.0"
RUNS_RAMP = SimConfig().ramp_cycles  # every run's and check's start


@dataclass(frozen=True)
class Switched:
    """One walk on one floor after the switch: fell, and its speed over the switched cycles (m/s),
    against the unswitched run's over the same cycles."""

    fell: bool
    speed_mps: float
    nominal_speed_mps: float
    nominal_fell: bool = False  # the unswitched run fell: there is no walk to keep

    @property
    def same_walk(self) -> bool:
        ok = not (self.fell or self.nominal_fell) and self.nominal_speed_mps > 0.0
        return ok and abs(self.speed_mps / self.nominal_speed_mps - 1.0) <= SAME_SPEED


def parse_floors(text: str) -> list[tuple[float, str]]:
    """`MU@CONE,...` -> [(mu, cone)]; InputError naming the bad entry."""
    floors = []
    for part in text.split(","):
        mu_s, _, cone = part.partition("@")
        try:
            mu = float(mu_s)
        except ValueError:
            raise InputError(f"{part!r}: expected MU@CONE, MU a number", source="--floors") from None
        if not 0.0 < mu <= MAX_FRICTION or cone not in CONES:
            raise InputError(
                f"{part!r}: expected MU in (0, {MAX_FRICTION:g}] and CONE one of {', '.join(CONES)}",
                source="--floors",
            )
        floors.append((mu, cone))
    return floors


def switch_floors(
    spec: HorseSpec,
    gaits: Sequence[Gait],
    kp: np.ndarray,
    kv: np.ndarray,
    floors: Sequence[tuple[float, str]],
    *,
    timestep: float,
    cycles: float = 20.0,
    switch_cycle: float = 6.0,
) -> list[list[Switched]]:
    """Each walk (gaits[i] on kp[i], kv[i], (B, nj)) on the nominal floor for `switch_cycle` of its
    own cycles, then on each floor to the end of its `cycles` (module docstring); [walk][floor]."""
    if not 0.0 < switch_cycle < cycles:
        raise InputError(f"expected a switch inside the run's {cycles:g} cycles", source="--switch-cycle")
    config = SimConfig(cycles=cycles, timestep=timestep)
    run = simulate_switched(spec, gaits, kp, kv, config, floors, switch_cycle=switch_cycle)
    nominal, switched = run.nominal, run.switched
    nominal_fell = np.asarray(nominal.fallen, bool) | np.asarray(nominal.diverged, bool)
    out = []
    for i in range(len(gaits)):
        walk = []
        for m in switched:
            fell = bool(m.fallen[i] or m.diverged[i])
            walk.append(
                Switched(fell, float(m.speed_mps[i]), float(nominal.speed_mps[i]), bool(nominal_fell[i]))
            )
        out.append(walk)
    return out


def starts(
    spec: HorseSpec, gait: Gait, kp: np.ndarray, kv: np.ndarray, ramps: list[float], *, timestep: float,
    cycles: float = 20.0,
) -> list[tuple[bool, float]]:  # fmt: skip
    """(fell, speed m/s) of the walk from standing with its targets ramped in over each ramp (cycles)."""
    out = []
    for ramp in ramps:
        cfg = replace(SimConfig(cycles=cycles, timestep=timestep), **start_overrides(ramp))
        m = simulate(spec, [gait], kp[None], kv[None], cfg).metrics
        out.append((bool(m.fallen[0] or m.diverged[0]), float(m.speed_mps[0])))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000,540,365")
    ap.add_argument("--runs", nargs="*", type=Path, default=[])
    ap.add_argument("--calibration", type=Path, default=None)
    ap.add_argument("--floors", default=DEFAULT_FLOORS)
    ap.add_argument("--switch-cycle", type=float, default=6.0)
    ap.add_argument("--ramps", default=DEFAULT_RAMPS)
    ap.add_argument("--cycles", type=float, default=20.0)
    a = ap.parse_args()
    floors = parse_floors(a.floors)
    try:
        ramps = [float(r) for r in a.ramps.split(",") if r]
    except ValueError:
        raise InputError(f"expected comma-separated numbers, got {a.ramps!r}", source="--ramps") from None
    if any(not 0.0 <= r < a.cycles - 1.5 for r in ramps):
        raise InputError(f"expected ramps in [0, {a.cycles - 1.5:g}) cycles", source="--ramps")
    ages = [float(x) for x in a.ages.split(",") if x]
    print(f"nominal floor: friction {DEFAULT_FRICTION:g}, pyramidal; switch at cycle {a.switch_cycle:g}")
    fl = " | ".join(f"{mu:g}@{cone}" for mu, cone in floors)
    print(f"| walk | unswitched m/s | {fl} |")
    print("|---|---|" + "---|" * len(floors))
    same = pairs = walked = tried = same_start = other_starts = 0
    rows = []
    walks = list(replay_walks(ages, a.runs, default_timestep=0.001, calibration=a.calibration))
    for label, spec, gait, kp, kv, dt in walks:
        (res,) = switch_floors(
            spec,
            [gait],
            kp[None],
            kv[None],
            floors,
            timestep=dt,
            cycles=a.cycles,
            switch_cycle=a.switch_cycle,
        )
        cells = [
            ("falls" if r.fell else f"{r.speed_mps:.3f}") + ("" if r.same_walk else " (not the same)")
            for r in res
        ]
        same += sum(r.same_walk for r in res)
        pairs += len(res)
        print(f"| {label} | {res[0].nominal_speed_mps:.3f} | {' | '.join(cells)} |", flush=True)
        # the runs' own start is simulated once, whether or not --ramps names it
        needed = ramps if RUNS_RAMP in ramps else [*ramps, RUNS_RAMP]
        by_ramp = dict(
            zip(needed, starts(spec, gait, kp, kv, needed, timestep=dt, cycles=a.cycles), strict=True)
        )
        st = [by_ramp[r] for r in ramps]
        own_fell, own = by_ramp[RUNS_RAMP]
        walked += sum(not f for f, _ in st)
        tried += len(st)
        other = [(f, v) for r, (f, v) in zip(ramps, st, strict=True) if r != RUNS_RAMP]
        same_start += sum(not f and not own_fell and abs(v / own - 1.0) <= SAME_SPEED for f, v in other)
        other_starts += len(other)
        rows.append(f"| {label} | " + " | ".join("falls" if f else f"{v:.3f}" for f, v in st) + " |")
    print()
    print("| walk from standing, ramp (cycles) | " + " | ".join(f"{r:g}" for r in ramps) + " |")
    print("|---|" + "---|" * len(ramps))
    print("\n".join(rows))
    print(
        f"switch_same_walk={same}/{pairs} start_walks={walked}/{tried} "
        f"start_same_walk={same_start}/{other_starts}"
    )


if __name__ == "__main__":
    try:
        main()
    except InputError as exc:
        print(f"floor_switch.py: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
