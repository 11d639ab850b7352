"""Does a walk need its hooves to slide? Each walk replayed on floors from slippery to grippy.

    python bench/friction_sweep.py [RUN_DIR ...] [--ages 365,700,10000] [--frictions 0.4,...,1.5]
        [--cycles 20]

With run directories (`equigait optimise` runs), each best gait and its s-d constants; without,
each age's default walk (the calibrated base gait and gains, `equigait simulate --age A`). Prints per
walk and floor friction: fallen, speed, and the median slip per stance of the fore and hind hooves.
A real walk walks on any firm floor from a wet field to rubber matting, and slides less where
the floor grips more. Each floor is the default floor with another grip (physics/sim_config.py;
until 2026-12-24 MuJoCo's pyramid also softened the floor as friction rose, and some of the falls
at 1.2 read as "relies on sliding" came from that: bench/cone_friction.py). The last line reads `friction_band_walks=<walks>/<total>`:
walks that do not fall at any friction in [0.6, 1.2] (the walk checks' low friction and their
grip check).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import build_spec  # noqa: E402
from equigait.optimise.default_walk import default_walk  # noqa: E402
from equigait.physics.rollout import simulate  # noqa: E402
from equigait.physics.sim_config import SimConfig  # noqa: E402
from run_walk import best_walk  # noqa: E402

BAND = (0.6, 1.2)


def walks_of(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    if args.dirs:
        for d in args.dirs:
            cfg, gait, kp, kv = best_walk(d)
            yield str(d), cfg.horse.spec(), gait, kp, kv
    else:
        for age in (float(a) for a in args.ages.split(",")):
            spec = build_spec(age)
            w = default_walk(spec)
            yield f"default walk {age:g} d", spec, w.gait, w.kp, w.kv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="*", type=Path)
    ap.add_argument("--ages", default="365,700,10000")
    ap.add_argument("--frictions", default="0.4,0.6,0.8,1.0,1.2,1.5")
    ap.add_argument("--cycles", type=float, default=20.0)
    args = ap.parse_args()
    frictions = [float(f) for f in args.frictions.split(",")]
    ok = total = 0
    for name, spec, gait, kp, kv in walks_of(args):
        print(
            f"\n## {name}\n| friction | fallen | speed m/s | slip fore cm | slip hind cm |\n|---|---|---|---|---|"
        )
        band_ok = True
        for mu in frictions:
            m = simulate(spec, [gait], kp[None], kv[None], SimConfig(cycles=args.cycles, friction=mu)).metrics
            fell = bool(m.fallen[0] or m.diverged[0])
            slip = np.asarray(m.slip_per_stance_m[0]) * 100.0  # NaN where no stance completed
            fore, hind = (f"{v.mean():.1f}" if np.all(np.isfinite(v)) else "-" for v in (slip[:2], slip[2:]))
            print(f"| {mu:g} | {'yes' if fell else 'no'} | {m.speed_mps[0]:.3f} | {fore} | {hind} |")
            if BAND[0] <= mu <= BAND[1] and fell:
                band_ok = False
        ok += band_ok
        total += 1
    print(f"friction_band_walks={ok}/{total}")


if __name__ == "__main__":
    main()
