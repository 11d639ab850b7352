"""Levers on the default walk's duty factor and speed, each played on the unoptimised default walk.

The must-show walks fail two checks almost everywhere: the duty factor (0.53-0.55 against the
0.55-0.70 band) and the speed (12-21 % below the Froude target). This replays the default walk of
each age (the shipped base gait moved to the horse, on its gains times the calibrated multipliers:
`optimise.default_walk`) with one change at a time, 20 cycles at 1 ms, to see which change moves
those two figures and what it costs in slip, planted stance and falls. Levers (spelled on the
command line as below):

- `base`: no change.
- `warp:A:B`: stance time warp of every limb curve. The new stance, curve phase [-A, 0.62 + B),
  plays the old stance [0, 0.62) (walk_curves.md's stance), and the swing is compressed into the
  rest of the cycle; the warped curves are refitted with harmonics 1-8 (amplitudes >= 0.3 deg).
  A > 0 lands the hoof earlier, B > 0 lifts it off later, if the contacts follow the curves.
- `amp:CHANNELS:S`: every term amplitude of those gait channels times S (CHANNELS is `prox` for
  fore_shoulder and hind_hip, `limbs` for every limb channel, or a `+`-joined channel list).
- `shift:CHANNELS:D`: those channels' curves played D of a cycle earlier (D < 0: later), e.g.
  `shift:prox:0.03` brings the shoulder's and hip's peak protraction 0.03 cycle before touchdown.
- `off:CHANNELS:DEG`: those channels' curves DEG degrees further flexed throughout (DEG < 0:
  more extended), e.g. `off:fore_fetlock:-2`: the limb's length through its stance.
- `period:P`: the gait period times P (same curves, faster cadence for P < 1).
- `k:JOINTS:S`: the spring constant of every joint whose name contains one of the `+`-joined
  substrings times S (damping unchanged), e.g. `k:coffin:0.5`.
- `b:JOINTS:S`: the same for the damping (springs unchanged), e.g. `b:fore+hind:0.8`.
- `A/B`: lever A, then lever B on its result (e.g. `amp:prox:1.2/sd:1.6:0.5`).
- `sd:K:B`: every joint on the horse's own mass-scaled default gains times the uniform double
  (K, B) instead of the calibrated one (`physics.model.default_gains`; the calibration's sweep
  grid is such doubles), e.g. `sd:1.6:0.5`.

A lever passes at an age when the walk stands 20 cycles with duty factor >= 0.55 at every hoof,
speed within 10 % of the Froude target, planted duty >= 0.50, slip per stance <= 3 cm and one
touchdown per hoof per cycle (within 0.05): the must-show checks these levers are meant to move,
plus the two they most often break. Printed figures, one row per lever and age.

    python bench/gait_levers.py [--ages 10000,700,365] [--cycles 20] [--levers base,warp:0.04:0.02,...]
        [--calibration DIR] [--cone pyramidal|elliptic] [--gait FILE]

--gait plays FILE in place of the base gait (moved to each horse by dynamic similarity, as the base
gait is), on the calibration's gains: e.g. a stance-fitted gait from bench/stance_kinematics.py.

Last line: `levers_passing=<rows that pass>/<rows>` (the base rows included).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from equigait.anatomy import HorseSpec, build_spec
from equigait.anatomy.names import gait_channels, joint_names
from equigait.errors import InputError
from equigait.fitness import GaitFitnessConfig
from equigait.fitness.froude import predict
from equigait.fitness.walk_checks import LIMITS
from equigait.gait import Gait
from equigait.gait.fourier import fit_curves
from equigait.optimise.default_walk import DefaultWalk, default_walk
from equigait.physics.metrics_types import Metrics
from equigait.physics.model import default_gains
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_walk import calibration_cone, calibration_files  # noqa: E402

SEED_STANCE = 0.62  # walk_curves.md: the stance is curve phase [0, 0.62)
WARP_SAMPLES = 256
DEFAULT_LEVERS = (
    "base,warp:0.02:0.02,warp:0.05:0,warp:0:0.05,amp:prox:1.1,amp:prox:1.2,amp:limbs:1.1,"
    "period:0.95,period:0.9,k:coffin:0.7,k:coffin:0.5,k:fetlock:0.5,k:shoulder+hip:1.3"
)


def warp_phase(u: np.ndarray, a: float, b: float, stance: float = SEED_STANCE) -> np.ndarray:
    """Old curve phase for new phase u: [-a, stance + b) -> [0, stance) and the rest -> [stance, 1)."""
    x = np.mod(u + a, 1.0)
    new = stance + a + b
    return np.where(x < new, x / new * stance, stance + (x - new) / (1.0 - new) * (1.0 - stance))


def limb_channels() -> tuple[str, ...]:
    return tuple(c for c in gait_channels() if c.startswith(("fore_", "hind_")))


def warped(gait: Gait, a: float, b: float) -> Gait:
    x = np.arange(WARP_SAMPLES) / WARP_SAMPLES
    limbs = [c for c in limb_channels() if c in gait.curves]
    fit = fit_curves(
        x,
        {c: gait.curves[c].evaluate_deg(warp_phase(x, a, b)) for c in limbs},
        threshold_deg=0.3,
        max_harmonic=8,
        period_s=gait.period_s,
        limb_phases=gait.limb_phases,
    )
    return replace(gait, curves={**gait.curves, **fit.gait.curves})


def scaled(gait: Gait, channels: tuple[str, ...], s: float) -> Gait:
    curves = dict(gait.curves)
    for c in channels:
        curve = curves[c]
        terms = tuple(replace(t, amplitude_deg=t.amplitude_deg * s) for t in curve.terms)
        curves[c] = replace(curve, terms=terms)
    return replace(gait, curves=curves)


# lever kind -> what its arguments are: "f" a number, "c" gait channels, "j" joint-name substrings
# ("s": a signed number)
LEVER_ARGS = {
    "base": "",
    "warp": "ff",
    "amp": "cf",
    "shift": "cs",
    "period": "f",
    "k": "jf",
    "b": "jf",
    "off": "cs",
    "sd": "ff",
}
LEVER_SPELLING = "base, warp:A:B, amp:CHANNELS:S, shift:CHANNELS:D, off:CHANNELS:DEG, period:P, k:JOINTS:S, b:JOINTS:S, sd:K:B, or such levers joined by /"
CHANNEL_GROUPS = ("prox", "limbs")


def lever_error(lever: str) -> str | None:
    """What is wrong with a lever's spelling (None when it is well formed), checked before any run."""
    for part in lever.split("/"):
        kind, *args = part.split(":")
        shape = LEVER_ARGS.get(kind)
        if shape is None or len(args) != len(shape):
            return f"{part!r}: expected {LEVER_SPELLING}"
        for arg, what in zip(args, shape, strict=True):
            if what in "fs":
                try:
                    value = float(arg)
                except ValueError:
                    return f"{part!r}: {arg!r} is not a number"
                if what == "s" and not np.isfinite(value):
                    return f"{part!r}: {arg!r} must be a finite number"
                if what == "f" and (not np.isfinite(value) or value < 0 or (kind != "warp" and value == 0)):
                    return f"{part!r}: {arg!r} must be a finite number > 0 (>= 0 for warp)"
            elif what == "c":
                known = set(gait_channels())
                bad = [c for c in arg.split("+") if c not in known] if arg not in CHANNEL_GROUPS else []
                if bad:
                    return f"{part!r}: unknown gait channel {bad[0]!r} (prox, limbs or +-joined channels)"
            elif not all(arg.split("+")):
                return f"{part!r}: expected +-joined joint-name substrings, got {arg!r}"
    return None


def shifted(gait: Gait, channels: tuple[str, ...], d: float) -> Gait:
    """Those channels' curves played `d` of a cycle earlier: new(u) = old(u + d)."""
    curves = dict(gait.curves)
    for c in channels:
        curve = curves[c]
        terms = tuple(replace(t, phase_rad=t.phase_rad + 2.0 * np.pi * t.harmonic * d) for t in curve.terms)
        curves[c] = replace(curve, terms=terms)
    return replace(gait, curves=curves)


def offset(gait: Gait, channels: tuple[str, ...], deg: float) -> Gait:
    """Those channels' curves `deg` degrees further flexed throughout (deg < 0: extended)."""
    curves = dict(gait.curves)
    for c in channels:
        curves[c] = replace(curves[c], offset_deg=curves[c].offset_deg + deg)
    return replace(gait, curves=curves)


def apply(
    lever: str, gait: Gait, kp: np.ndarray, kv: np.ndarray, defaults: tuple[np.ndarray, np.ndarray]
) -> tuple[Gait, np.ndarray, np.ndarray]:
    if "/" in lever:  # levers joined by / apply one after another
        for part in lever.split("/"):
            gait, kp, kv = apply(part, gait, kp, kv, defaults)
        return gait, kp, kv
    kind, *args = lever.split(":")
    if kind == "base":
        return gait, kp, kv
    if kind == "warp":
        return warped(gait, float(args[0]), float(args[1])), kp, kv
    if kind in ("amp", "shift", "off"):
        named = {"prox": ("fore_shoulder", "hind_hip"), "limbs": limb_channels()}
        channels = named.get(args[0]) or tuple(args[0].split("+"))
        change = {"amp": scaled, "shift": shifted, "off": offset}[kind]
        return change(gait, channels, float(args[1])), kp, kv
    if kind == "period":
        return replace(gait, period_s=gait.period_s * float(args[0])), kp, kv
    if kind in ("k", "b"):
        subs = args[0].split("+")
        hit = np.array([any(s in j for s in subs) for j in joint_names()])
        if kind == "k":
            return gait, np.where(hit, kp * float(args[1]), kp), kv
        return gait, kp, np.where(hit, kv * float(args[1]), kv)
    if kind == "sd":
        return gait, defaults[0] * float(args[0]), defaults[1] * float(args[1])
    raise ValueError(f"{lever!r}: expected {LEVER_SPELLING}")  # main() checks every lever first


def applied_levers(
    spec: HorseSpec, walk: DefaultWalk, levers: list[str]
) -> tuple[list[Gait], np.ndarray, np.ndarray]:
    """Each lever applied to `walk` (its gait and gains, the horse's own defaults for `sd:`): the
    batch's gaits and (B, nj) springs and dampers."""
    played = [apply(lv, walk.gait, walk.kp, walk.kv, default_gains(spec)) for lv in levers]
    return [g for g, _, _ in played], np.stack([k for _, k, _ in played]), np.stack([b for _, _, b in played])


def play_levers(spec: HorseSpec, walk: DefaultWalk, levers: list[str], config: SimConfig) -> Metrics:
    """Each lever applied to `walk` (`applied_levers`), all played in one batch under `config`."""
    return simulate(spec, *applied_levers(spec, walk, levers), config).metrics


def check_levers(levers: list[str], prog: str) -> None:
    """Every lever spelled right, else one line naming the first that is not, exit 2."""
    for lv in levers:
        if (err := lever_error(lv)) is not None:
            print(f"{prog}: --levers: {err}", file=sys.stderr)
            raise SystemExit(2)


def walk_figures(m: Metrics, i: int) -> str:
    """Candidate i's duty, planted duty, slip (cm) and touchdown cells of the lever tables."""
    if bool(m.fallen[i] or m.diverged[i]):
        return "| | | | |"
    duty, planted = np.asarray(m.duty_factors[i]), np.asarray(m.planted_duty_factors[i])
    slip, td = np.asarray(m.slip_per_stance_m[i]), np.asarray(m.touchdowns_per_cycle[i])
    return (
        f"| {' '.join(f'{d:.3f}' for d in duty)} | {' '.join(f'{p:.2f}' for p in planted)} | "
        f"{' '.join(f'{s * 100:.1f}' for s in slip)} | {' '.join(f'{t:.2f}' for t in td)} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000,700,365")
    ap.add_argument("--cycles", type=float, default=20.0)
    ap.add_argument("--levers", default=DEFAULT_LEVERS)
    ap.add_argument(
        "--calibration", type=Path, default=None, help="a calibration folder's base gait and range"
    )
    ap.add_argument("--cone", default=None, help="friction cone (default: the calibration's own)")
    ap.add_argument(
        "--gait",
        type=Path,
        default=None,
        help="a gait TOML played instead of the base gait (moved to each horse as it is)",
    )
    a = ap.parse_args()
    levers = a.levers.split(",")
    check_levers(levers, "gait_levers.py")
    cone = a.cone or calibration_cone(a.calibration)
    print(f"cone={cone}")
    fit = GaitFitnessConfig()
    passing = rows = 0
    print(
        "| age d | lever | falls | speed (target) m/s | duty LF RF LH RH | planted | slip cm | touchdowns | passes |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for age in (float(x) for x in a.ages.split(",")):
        spec = build_spec(age)
        files = calibration_files(a.calibration)
        if a.gait is not None:
            files["base_gait_file"] = a.gait
        w = default_walk(spec, **files)
        target = float(predict(spec.hip_height_m, fit.froude).speed_mps)
        m = play_levers(spec, w, levers, SimConfig(cycles=a.cycles, timestep=0.001, cone=cone))
        for i, lv in enumerate(levers):
            fell = bool(m.fallen[i] or m.diverged[i])
            duty, planted = np.asarray(m.duty_factors[i]), np.asarray(m.planted_duty_factors[i])
            slip, td = np.asarray(m.slip_per_stance_m[i]), np.asarray(m.touchdowns_per_cycle[i])
            ok = (
                not fell
                and bool(np.all(duty >= LIMITS["duty_low"]))
                and abs(float(m.speed_mps[i]) / target - 1.0) <= LIMITS["speed_rel"]
                and bool(np.all(planted >= LIMITS["planted"]))
                and bool(np.all(slip <= LIMITS["slip_m"]))
                and bool(np.all(np.abs(td - 1.0) <= 0.05))
            )
            passing += ok
            rows += 1
            print(
                f"| {age:g} | {lv} | {'yes' if fell else 'no'} | {m.speed_mps[i]:.3f} ({target:.3f}) {walk_figures(m, i)} "
                f"{'yes' if ok else 'no'} |"
            )
    print(f"levers_passing={passing}/{rows}")


if __name__ == "__main__":
    try:
        main()
    except InputError as exc:  # a bad --gait or --calibration file: one line, as the CLI says it
        print(f"gait_levers.py: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
