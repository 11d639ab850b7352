"""Do a gait's target angles describe a steady walk on this model? Trunk-fixed hoof paths.

For each gait (the reconstructed walk seed, the shipped base gait, and the best gait of any run
directories given), played on its horse with the trunk held at its standing pose
(physics/hoof_path.py), prints per fitted limb the stance sweep (how far the sole moves back while
it should be on the ground), the fore/hind sweep ratio, how much the sole rises and falls during
the stance, its largest tilt and its swing clearance. In a steady walk both limbs' stances sweep
the same length (the trunk moves on by the same distance over both) at one height; a fore/hind
mismatch makes the limbs of one stance fight through the ground (the hooves slide).

    python bench/stance_kinematics.py [RUN_DIR ...] [--duty 0.62] [--fit SPEED --fit-out FILE]
                                      [--fit-from seed|base] [--fit-hooves LF,LH] [--clearance 0.06]

--fit SPEED also fits the walk seed's limb curves for a steady stance at SPEED m/s
(optimise/stance_fit.py), prints the fitted gait's row and writes it to --fit-out (a gait TOML that
`equigait simulate --gait` plays and `equigait calibrate --start-gait` starts from). --fit-from
base fits the shipped base gait instead; --fit-hooves LH fits the hind limb alone (the fore curves
kept); --clearance sets the mid-swing clearance asked for, in m. The hind-limb fit of
bench/results/speed_calibration_2026-12-20.md is
`--fit 1.40 --fit-from base --fit-hooves LH --clearance 0.05` (1.40 m/s x 0.62 x 1.0925 s is the
base gait's fore sweep, 0.95 m).

Checks (each can fail): fore/hind sweep ratio within 0.9-1.1; stance height range <= 2 cm per limb.
Last line: stance_checks_passed=<passed>/<total>.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from equigait.anatomy import build_spec
from equigait.gait.io import load_gait, save_gait
from equigait.gait.seed import seed_gait
from equigait.optimise.calibration_data import load_base_gait
from equigait.optimise.config import ADULT_AGE_DAYS
from equigait.optimise.stance_fit import StanceFitConfig, fit_stance
from equigait.physics.hoof_path import gait_limb_path, stance_summary
from equigait.physics.model import build_model

RATIO_BAND = (0.9, 1.1)
MAX_HEIGHT_RANGE_M = 0.02


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", type=Path)
    ap.add_argument("--duty", type=float, default=0.62, help="stance fraction of the curve phase")
    ap.add_argument("--fit", type=float, default=None, metavar="SPEED")
    ap.add_argument("--fit-out", type=Path, default=Path("stance_fit.toml"))
    ap.add_argument("--fit-from", choices=("seed", "base"), default="seed")
    ap.add_argument("--fit-hooves", default="LF,LH")
    ap.add_argument("--clearance", type=float, default=StanceFitConfig().clearance_m)
    args = ap.parse_args()
    cases = [
        ("walk seed (adult)", ADULT_AGE_DAYS, seed_gait()),
        ("base gait (adult)", ADULT_AGE_DAYS, load_base_gait(None)),
    ]
    if args.fit is not None:
        start = seed_gait() if args.fit_from == "seed" else load_base_gait(None)
        hooves = tuple(args.fit_hooves.split(","))
        cfg = StanceFitConfig(duty_factor=args.duty, clearance_m=args.clearance)
        model = build_model(build_spec(ADULT_AGE_DAYS))
        fit = fit_stance(model, start, speed_mps=args.fit, config=cfg, hooves=hooves)
        save_gait(fit.gait, args.fit_out)
        label = f"{'walk seed' if args.fit_from == 'seed' else 'base gait'} {'+'.join(hooves)} stance-fit"
        cases.append((f"{label} at {args.fit:g} m/s (adult)", ADULT_AGE_DAYS, fit.gait))
    for run in args.runs:
        result = json.loads((run / "result.json").read_text())
        cases.append((str(run), float(result["age_days"]), load_gait(run / "best_gait.toml")))
    passed = total = 0
    print(
        "| gait | limb | stance sweep m | fore/hind | height range cm | max tilt deg | swing clearance cm |"
    )
    print("|---|---|---|---|---|---|---|")
    for label, age, gait in cases:
        model = build_model(build_spec(age))
        s = {h: stance_summary(gait_limb_path(model, gait, h), args.duty) for h in ("LF", "LH")}
        ratio = s["LF"].sweep_m / s["LH"].sweep_m
        for h, v in s.items():
            print(
                f"| {label} | {h} | {v.sweep_m:.3f} | {ratio:.2f} | {100 * v.height_range_m:.1f} | "
                f"{v.max_pitch_deg:.1f} | {100 * v.swing_clearance_m:.1f} |"
            )
        checks = [RATIO_BAND[0] <= ratio <= RATIO_BAND[1]] + [
            v.height_range_m <= MAX_HEIGHT_RANGE_M for v in s.values()
        ]
        passed += sum(checks)
        total += len(checks)
    print(f"stance_checks_passed={passed}/{total}")


if __name__ == "__main__":
    main()
