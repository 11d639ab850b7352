"""What a friction replay changes on each friction cone: the grip, and on MuJoCo's pyramid the floor too.

Coulomb friction does not change how deep a body at rest sinks into the floor: the normal force
holds the weight whatever mu is. MuJoCo's elliptic cone keeps this; its pyramidal cone does not:
every pyramid edge row (n +- mu t) gets the regulariser R_py = 2 mu^2 (1 + mu^2) w (1 - d)/d /
impratio (engine_core_constraint.c: mj_diagApprox, mj_makeImpedance), so at impratio 1 the
contact gets softer as mu grows (MuJoCo issues #449 and #1649 report it). Since this stop the
project holds the floor: on the pyramid `impratio = floor_impratio(mu)` (physics/sim_config.py),
R_py and the standing sink stay the default floor's. This bench shows both.

Printed figures, per age or run:
1. standing sink: the horse held in its stand pose (targets q = 0, the walk's gains) for 2 s at
   each mu: the deepest sole contact's penetration (mm) on MuJoCo's own pyramid (impratio 1), on
   the project's (floor held) and on the elliptic cone. Known answer: on the elliptic cone the sink
   is the same at every mu, and the floor held keeps the pyramid's within a few per cent (last line).
2. the walk (20 cycles) at each mu on the three: falls or walks, speed, the largest slip per stance.
3. the cause, the other way round: the elliptic cone at `--cause-mu` (1.2) softened (every geom's
   solref time constant raised, by bisection) to MuJoCo's own pyramid's sink there. If MuJoCo's
   pyramid falls there, the held floor walks and the softened ellipse falls, the falls came from the
   floor's softness, not its grip.
`--runs DIR...` also replays optimise runs' best walks at their own timestep.

    python bench/cone_friction.py [--ages 10000,700] [--mus 0.6,0.8,1.0,1.2,1.5,2.0] [--runs DIR...]

Last line: `elliptic_sink_spread_mm=<max - min over mu, every horse; 0 is Coulomb's answer>
held_sink_spread=<largest |sink / sink at the default mu - 1| on the held pyramid, every horse>
raw_sink_ratio=<MuJoCo's pyramid: sink at --cause-mu / at the default mu, first horse>
cause_confirmed=<horses whose walk falls on MuJoCo's pyramid at --cause-mu, walks on the held floor
and falls on the softened ellipse>/<horses whose walk falls on MuJoCo's pyramid there>`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mujoco

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.optimise.config import TIMESTEP_S  # noqa: E402
from equigait.physics.model import build_model  # noqa: E402
from equigait.physics.rollout import BatchSimulator  # noqa: E402
from equigait.physics.sim_config import DEFAULT_FRICTION, SimConfig  # noqa: E402
from run_walk import replay_walks  # noqa: E402

FLOORS = ("raw", "held", "elliptic")  # MuJoCo's own pyramid (impratio 1), the project's, Coulomb's
STAND_S = 2.0


def contact_model(spec, kp, kv, mu: float, floor: str, timestep: float, timeconst: float | None = None):  # type: ignore[no-untyped-def]
    cone = "elliptic" if floor == "elliptic" else "pyramidal"
    m = build_model(spec, kp=kp, kv=kv, timestep=timestep, friction=mu, cone=cone)
    if floor == "raw":
        m.opt.impratio = 1.0  # BatchSimulator keeps it: the friction it sets is the model's own
    if timeconst is not None:
        m.geom_solref[:, 0] = timeconst  # floor and soles: MuJoCo mixes a pair's solref
    return m


def standing_sink(
    spec, kp, kv, mu: float, floor: str, timestep: float, timeconst: float | None = None
) -> float:  # type: ignore[no-untyped-def]
    """The deepest sole penetration (mm) after STAND_S s held in the stand pose."""
    m = contact_model(spec, kp, kv, mu, floor, timestep, timeconst)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "stand"))
    d.ctrl[:] = 0.0  # square standing targets, as every run starts
    for _ in range(round(STAND_S / timestep)):
        mujoco.mj_step(m, d)
    return -1000.0 * min(d.contact[i].dist for i in range(d.ncon))


def walk(spec, gait, kp, kv, mu: float, floor: str, timestep: float, timeconst: float | None = None) -> str:  # type: ignore[no-untyped-def]
    cone = "elliptic" if floor == "elliptic" else "pyramidal"
    cfg = SimConfig(cycles=20.0, timestep=timestep, friction=mu, cone=cone)
    model = contact_model(spec, kp, kv, mu, floor, timestep, timeconst)
    with BatchSimulator(model, cfg, mass_kg=spec.mass_kg, hip_height_m=spec.hip_height_m) as sim:
        m = sim.run([gait], kp[None], kv[None]).metrics.candidate(0)
    if m["fallen"]:
        return "falls"
    slip = max(m["slip_per_stance_m"].values())
    return f"{m['speed_mps']:.3f} m/s, slip {100 * slip:.1f} cm"


def matched_timeconst(spec, kp, kv, mu: float, floor: str, timestep: float, target_mm: float) -> float:  # type: ignore[no-untyped-def]
    """The solref time constant at which the standing sink is target_mm (the sink grows with it)."""
    lo, hi = 2.0 * timestep, 0.08  # MuJoCo keeps time constants at least 2 timesteps
    for _ in range(18):
        mid = 0.5 * (lo + hi)
        sink = standing_sink(spec, kp, kv, mu, floor, timestep, mid)
        lo, hi = (mid, hi) if sink < target_mm else (lo, mid)
    return 0.5 * (lo + hi)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ages", default="10000,700")
    ap.add_argument("--mus", default="0.6,0.8,1.0,1.2,1.5,2.0")
    ap.add_argument("--runs", type=Path, nargs="*", default=[])
    ap.add_argument("--cause-mu", type=float, default=1.2, help="the mu of section 3 (the extra check's)")
    args = ap.parse_args()
    mus = [float(x) for x in args.mus.split(",")]
    high = args.cause_mu
    if high not in mus:
        raise SystemExit(f"--cause-mu {high:g}: expected one of --mus")
    ages = [float(a) for a in args.ages.split(",")]
    horses = list(replay_walks(ages, args.runs, default_timestep=TIMESTEP_S))

    spread = held = 0.0
    ratio = None
    confirmed = falling = 0
    for label, spec, gait, kp, kv, dt in horses:
        print(f"\n## {label} ({spec.mass_kg:.0f} kg)\n")
        print(
            "| mu | sink mm: MuJoCo's pyramid | held | elliptic | walk: MuJoCo's pyramid | held | elliptic |"
        )
        print("|---|---|---|---|---|---|---|")
        sinks: dict[tuple[str, float], float] = {}
        walks: dict[tuple[str, float], str] = {}
        for mu in mus:
            for f in FLOORS:
                sinks[f, mu] = standing_sink(spec, kp, kv, mu, f, dt)
                walks[f, mu] = walk(spec, gait, kp, kv, mu, f, dt)
            print(
                f"| {mu:g} | "
                + " | ".join(f"{sinks[f, mu]:.2f}" for f in FLOORS)
                + " | "
                + " | ".join(walks[f, mu] for f in FLOORS)
                + " |"
            )
        ell = [sinks["elliptic", mu] for mu in mus]
        spread = max(spread, max(ell) - min(ell))
        ref = standing_sink(spec, kp, kv, DEFAULT_FRICTION, "held", dt)
        held = max(held, *(abs(sinks["held", mu] / ref - 1.0) for mu in mus))
        raw_high = sinks["raw", high]
        if ratio is None:
            ratio = raw_high / ref
        if walks["raw", high] != "falls":
            continue
        falling += 1
        soft = matched_timeconst(spec, kp, kv, high, "elliptic", dt, raw_high)
        w_soft = walk(spec, gait, kp, kv, high, "elliptic", dt, soft)
        print(
            f"\nmu {high:g}, ellipse softened to MuJoCo's pyramid's sink there ({raw_high:.2f} mm; "
            f"solref {1000 * soft:.1f} ms, default 20): {w_soft}"
        )
        confirmed += walks["held", high] != "falls" and w_soft == "falls"
    print(
        f"\nelliptic_sink_spread_mm={spread:.4f} held_sink_spread={held:.3f} "
        f"raw_sink_ratio={ratio if ratio is None else round(ratio, 2)} cause_confirmed={confirmed}/{falling}"
    )


if __name__ == "__main__":
    main()
