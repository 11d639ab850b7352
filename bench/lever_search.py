"""Is there a default walk that passes the speed, the duty band and the grip together? A CMA-ES search
over the gait levers of `gait_levers.py`, scored by how far the walk misses the checks.

Every lever table so far moved one or two levers at a time and found a front: each change that makes
the walk faster costs duty factor, planted stance or grip (`bench/results/speed_levers_*.md`). This
bench searches the levers together, 13 of them, for the walk that misses the checks least at
several ages at once (default: the adult and 365 d, the knife-edge age). Each candidate is the
default walk (shipped base gait moved to the horse, calibrated gains) with, applied in turn:

    amp:fore_shoulder:A0 / amp:hind_hip:A1 / shift:fore_shoulder:D2 / shift:hind_hip:D3 / period:P4 /
    amp:<fore distal>:A5 / amp:<hind distal>:A6 / shift:<fore distal>:D7 / shift:<hind distal>:D8 /
    k:neck+head+fore+hind:K9 / b:neck+head+fore+hind:B10 / off:<fore distal>:O11 / off:<hind distal>:O12

(fore distal: elbow, carpus, fetlock, coffin; hind distal: stifle, hock, fetlock, coffin). The search
variable x (13 numbers, CMA-ES starting at 0 with sigma 0.5) maps to A = exp(0.15 x), D = 0.02 x,
P = exp(0.05 x), K = exp(0.2 x), B = exp(0.3 x), O = 1.5 x degrees: x = 0 is the default walk
itself.

Miss of one walk (0 when it passes every check below, 20 cycles at 1 ms: the levers bench's checks,
the walk checks' drift, crab, fore load and energy bounds, and the extra check's hind load):

    fell or diverged          10 + 10 (1 - upright fraction)
    speed                     max(0, 0.90 - v / v_Froude) / 0.10
    duty factor, each hoof    max(0, 0.55 - duty) / 0.05
    planted duty, each hoof   max(0, 0.50 - planted) / 0.05
    slip per stance, each     max(0, slip - 0.03 m) / 0.01 m
    touchdowns, each hoof     max(0, |touchdowns - 1| - 0.05) / 0.05
    lateral drift             max(0, |drift per 20 cycles| - 0.3 m) / 0.1 m
    crab angle                max(0, |crab| - 2 deg) / 1 deg
    fore, hind peak load      max(0, load - 10 N/kg) / 1 N/kg, max(0, load - 6.6 N/kg) / 1 N/kg
    cost of transport         max(0, per-joint COT - 0.6) / 0.1

`--grip` and `--ellipse` also replay each candidate at friction 1.2 (the walk checks' grip check)
and on the elliptic cone, and add a miss for each: 0 when it walks the same walk there. Since the
ninth stop the replay switches to that floor once walking, after `--switch-cycle` (6) cycles on the
nominal floor (`floor_switch.switch_floors`), so it scores the walk's own need of the floor, not the
start from standing (`bench/results/floor_switch_2026-12-24.md`: the start is a knife edge, and the
eighth stop's sixth leg, replayed from standing, scored it). Its miss: a fall 15, else each 0.05 of
speed beyond 5 % apart 1 (`switch_misses`). `--switch-cycle 0` replays from standing as that leg
did (`same_walk_misses`: footfall order too).
A candidate's score is the sum of its ages' misses. The best candidate is replayed at `--verify`
ages with the levers bench's own table (`gait_levers.py --levers <printed string>` gives the same
rows), so a result can be checked by hand.

    python bench/lever_search.py [--ages 10000,365] [--generations 30] [--popsize 12] [--seed 1]
        [--cycles 20] [--verify 10000,700,540,365,180,120] [--x0 X,...] [--sigma 0.5]
        [--margin 0] [--grip] [--ellipse] [--switch-cycle 6] [--calibration DIR] [--write-calibration DIR]

--write-calibration DIR writes the best point as a calibration folder (base_gait.toml and
sd_base_range.toml: the base gait with the gait levers, the s-d double times the gain levers, the
base range kept); `--generations 0 --x0 X` writes the point X itself.

Last lines: `best_miss=<score>` and `lever_search_passing=<ages passing>/<verify ages>`.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

import cma
import numpy as np

from equigait.anatomy import build_spec
from equigait.anatomy.names import joint_names
from equigait.fitness import GaitFitnessConfig
from equigait.fitness.froude import predict
from equigait.fitness.gait_fitness import gait_fitness
from equigait.fitness.walk_checks import LIMITS as L
from equigait.gait.io import save_gait
from equigait.optimise.calibration_data import load_base_gait, load_sd_multipliers
from equigait.optimise.config import ADULT_AGE_DAYS
from equigait.optimise.default_walk import default_walk
from equigait.optimise.transfer import start_point
from equigait.physics.metrics_types import Metrics
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import DEFAULT_CONE, DEFAULT_FRICTION, SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))
from floor_switch import Switched, switch_floors  # noqa: E402
from gait_levers import applied_levers, apply, check_levers, play_levers, walk_figures  # noqa: E402
from run_walk import calibration_files  # noqa: E402

FORE_DISTAL = "fore_elbow+fore_carpus+fore_fetlock+fore_coffin"
HIND_DISTAL = "hind_stifle+hind_hock+hind_fetlock+hind_coffin"
N_LEVERS = 13
SHIPPED_RANGE = Path(__file__).resolve().parents[1] / "src" / "equigait" / "data" / "sd_base_range.toml"
ALL_JOINTS = "neck+head+fore+hind"  # uniform gain changes, as a calibration's s-d double is


def lever_string(x: np.ndarray) -> str:
    """The `gait_levers.py` spelling of search point x (x = 0: every lever at no change)."""
    a = [math.exp(0.15 * x[i]) for i in (0, 1, 5, 6)]
    d = [0.02 * x[i] for i in (2, 3, 7, 8)]
    parts = [
        f"amp:fore_shoulder:{a[0]:.4f}",
        f"amp:hind_hip:{a[1]:.4f}",
        f"shift:fore_shoulder:{d[0]:.4f}",
        f"shift:hind_hip:{d[1]:.4f}",
        f"period:{math.exp(0.05 * x[4]):.4f}",
        f"amp:{FORE_DISTAL}:{a[2]:.4f}",
        f"amp:{HIND_DISTAL}:{a[3]:.4f}",
        f"shift:{FORE_DISTAL}:{d[2]:.4f}",
        f"shift:{HIND_DISTAL}:{d[3]:.4f}",
        f"k:{ALL_JOINTS}:{math.exp(0.2 * x[9]):.4f}",
        f"b:{ALL_JOINTS}:{math.exp(0.3 * x[10]):.4f}",
        f"off:{FORE_DISTAL}:{1.5 * x[11]:.4f}",
        f"off:{HIND_DISTAL}:{1.5 * x[12]:.4f}",
    ]
    return "/".join(parts)


def misses(m: Metrics, target_mps: float, margin: float = 0.0) -> np.ndarray:
    """Each candidate's miss of the checks (module docstring); 0 where it passes them all. With
    `margin` M each bound is moved M x (0.02 of the Froude speed, 0.005 duty, 0.01 planted duty,
    2 mm slip, 2 cm drift, 0.2 deg crab, 0.2 N/kg load, 0.02 cost of transport) inside the band, so
    a walk must pass with that much to spare."""
    fell = np.asarray(m.fallen, bool) | np.asarray(m.diverged, bool)
    up = np.asarray(m.upright_fraction, float)
    lo_speed = 1.0 - L["speed_rel"] + 0.02 * margin
    speed = np.maximum(0.0, lo_speed - np.asarray(m.speed_mps) / target_mps) / 0.10
    duty = np.maximum(0.0, L["duty_low"] + 0.005 * margin - np.asarray(m.duty_factors)).sum(axis=1) / 0.05
    planted_lo = L["planted"] + 0.01 * margin
    planted = np.maximum(0.0, planted_lo - np.asarray(m.planted_duty_factors)).sum(axis=1) / 0.05
    slip = np.maximum(0.0, np.asarray(m.slip_per_stance_m) - L["slip_m"] + 0.002 * margin).sum(axis=1) / 0.01
    td = np.maximum(0.0, np.abs(np.asarray(m.touchdowns_per_cycle) - 1.0) - 0.05).sum(axis=1) / 0.05
    # the walk checks' straightness, landing and energy bounds (walk_checks.LIMITS): drift <= 0.3 m
    # per 20 cycles (the metric is per 10), |crab| <= 2 deg, fore peak load <= 10 N/kg, per-joint
    # cost of transport <= 0.6, and the extra check's hind peak load <= 6.6 N/kg
    drift_20 = 2.0 * np.abs(np.asarray(m.lateral_drift_m))
    drift = np.maximum(0.0, drift_20 - L["drift_m_per_20"] + 0.02 * margin) / 0.1
    crab = np.maximum(0.0, np.abs(np.asarray(m.crab_angle_deg)) - L["crab_deg"] + 0.2 * margin) / 1.0
    load = np.asarray(m.peak_hoof_load_n_per_kg)
    fore = np.maximum(0.0, load[:, 0] - L["fore_load_n_per_kg"] + 0.2 * margin) / 1.0
    hind = np.maximum(0.0, load[:, 1] - L["hind_load_n_per_kg"] + 0.2 * margin) / 1.0
    cot = np.maximum(0.0, np.asarray(m.cost_of_transport) - L["cot"] + 0.02 * margin) / 0.1
    total = speed + duty + planted + slip + td + drift + crab + fore + hind + cot
    walking = np.nan_to_num(total, nan=10.0, posinf=10.0)
    return np.where(fell, 10.0 + 10.0 * (1.0 - up), walking)


def same_walk_misses(nominal: Metrics, other: Metrics) -> np.ndarray:
    """Each candidate's miss of one harder condition's replay (`--grip`, `--ellipse`): 0 where it
    walks there the walk it walks nominally: no fall, the same footfall order, speed within 5 % (the
    timestep checks' tolerance, `LIMITS["dt_speed_rel"]`; stricter than the grip check's 10 %); a fall
    10 + 10 (1 - upright fraction); another footfall order 1; each 0.05 of speed beyond the 5 % adds
    1."""
    fell = np.asarray(other.fallen, bool) | np.asarray(other.diverged, bool)
    up = np.asarray(other.upright_fraction, float)
    with np.errstate(all="ignore"):
        ratio = np.asarray(other.speed_mps) / np.asarray(nominal.speed_mps)
    tol = L["dt_speed_rel"]
    speed = np.nan_to_num(np.maximum(0.0, np.abs(ratio - 1.0) - tol) / 0.05, nan=10.0, posinf=10.0)
    order = np.array(
        [a != b for a, b in zip(other.footfall_order, nominal.footfall_order, strict=True)], float
    )
    return np.where(fell, 10.0 + 10.0 * (1.0 - up), speed + order)


def switch_misses(walks: list[Switched]) -> np.ndarray:
    """Each candidate's miss of one floor switched to once walking (`--grip`, `--ellipse` with a
    switch cycle): 0 where it walks on at its speed (within 5 %, `floor_switch.SAME_SPEED`); a fall
    (or a nominal run that fell) 15; each 0.05 of speed beyond the 5 % adds 1."""
    out = []
    for w in walks:
        if w.fell or w.nominal_fell or not w.nominal_speed_mps > 0.0:
            out.append(15.0)
        else:
            out.append(max(0.0, abs(w.speed_mps / w.nominal_speed_mps - 1.0) - L["dt_speed_rel"]) / 0.05)
    return np.array(out)


class Horses:
    """The default walk of each age (of `calibration`, the shipped one when None), ready to play lever
    strings on; `conditions`: SimConfig changes each candidate is also replayed under, its miss
    growing by `same_walk_misses` for each."""

    def __init__(
        self,
        ages: list[float],
        cycles: float,
        margin: float = 0.0,
        calibration: Path | None = None,
        conditions: tuple[dict[str, object], ...] = (),
        switch_cycle: float = 0.0,
    ) -> None:
        self.margin = margin
        self.conditions = conditions
        self.switch_cycle = switch_cycle
        self.fit = GaitFitnessConfig()
        self.config = SimConfig(cycles=cycles, timestep=0.001)
        self.horses = []
        for age in ages:
            spec = build_spec(age)
            w = default_walk(spec, **calibration_files(calibration))
            target = float(predict(spec.hip_height_m, self.fit.froude).speed_mps)
            self.horses.append((age, spec, w, target))

    def play(self, levers: list[str]) -> list[tuple[float, float, Metrics, np.ndarray]]:
        out = []
        for age, spec, w, target in self.horses:
            m = play_levers(spec, w, levers, self.config)
            miss = misses(m, target, self.margin)
            if self.conditions and self.switch_cycle > 0:
                floors = [
                    (float(c.get("friction", DEFAULT_FRICTION)), str(c.get("cone", DEFAULT_CONE)))  # type: ignore[arg-type]
                    for c in self.conditions
                ]
                switched = switch_floors(
                    spec, *applied_levers(spec, w, levers), floors, timestep=self.config.timestep,
                    cycles=self.config.cycles, switch_cycle=self.switch_cycle,
                )  # fmt: skip
                for f in range(len(floors)):
                    miss = miss + switch_misses([walk[f] for walk in switched])
            else:
                for change in self.conditions:
                    other = play_levers(spec, w, levers, replace(self.config, **change))  # type: ignore[arg-type]
                    miss = miss + same_walk_misses(m, other)
            out.append((age, target, m, miss))
        return out


def write_calibration(levers: str, out: Path, calibration: Path | None, command: str) -> None:
    """A calibration folder (`--calibration` of optimise, herd, experiment; `calibrate --write-data`'s
    two files) whose default walk is `levers` played on `calibration`'s: its base gait with the gait
    levers, its s-d double times the uniform gain levers, its base range kept."""
    files = calibration_files(calibration)
    gait = load_base_gait(files.get("base_gait_file"))
    range_file = files.get("base_range_file", SHIPPED_RANGE)
    km, bm = load_sd_multipliers(range_file)
    parts = levers.split("/")
    gains = [p for p in parts if p.startswith(("k:", "b:"))]
    assert all(p.split(":")[1] == ALL_JOINTS for p in gains)  # a calibration's double is uniform
    k = math.prod(float(p.split(":")[2]) for p in gains if p.startswith("k:"))
    b = math.prod(float(p.split(":")[2]) for p in gains if p.startswith("b:"))
    ones = np.ones(len(joint_names()))
    gait_levers = "/".join(p for p in parts if p not in gains)
    gait, _, _ = apply(gait_levers, gait, ones, ones, (ones, ones))
    double = (km * k, bm * b)
    # the base gait's fitness at that double, measured as `calibrate --rounds 0` measures it: the
    # adult base model, the calibration's 6 cycles at 1 ms, the gait fitness over the 5 measured
    spec = build_spec(ADULT_AGE_DAYS)
    start = start_point(spec, gait)
    m = simulate(
        spec,
        [start.base_gait],
        (start.base_kp * double[0])[None],
        (start.base_kv * double[1])[None],
        SimConfig(cycles=6.0, timestep=0.001),
    ).metrics
    fitness = float(gait_fitness(m, GaitFitnessConfig(), cycles=5)[0])
    out.mkdir(parents=True, exist_ok=True)
    save_gait(
        gait, out / "base_gait.toml", header=f"Base-model gait: {command} (the gait levers {gait_levers})"
    )
    text = range_file.read_text(encoding="utf-8")
    kept = [
        line for line in text.splitlines() if not line.startswith(("sd_multipliers", "base_gait_fitness"))
    ]
    at = kept.index("[calibration]") + 1
    kept[at:at] = [
        f"sd_multipliers = [{double[0]!r}, {double[1]!r}]  # the lever search's double: {command}",
        f"base_gait_fitness = {fitness!r}",
    ]
    (out / "sd_base_range.toml").write_text("\n".join(kept) + "\n", encoding="utf-8")
    print(f"wrote {out}/base_gait.toml and sd_base_range.toml (k x{double[0]:.4f}, b x{double[1]:.4f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000,365")
    ap.add_argument("--generations", type=int, default=30)
    ap.add_argument("--popsize", type=int, default=12)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cycles", type=float, default=20.0)
    ap.add_argument("--verify", default="10000,700,540,365,180,120")
    ap.add_argument("--x0", default=None, help="start point: 13 comma-separated numbers (default 0s)")
    ap.add_argument("--sigma", type=float, default=0.5)
    ap.add_argument(
        "--margin", type=float, default=0.0, help="search with the bounds moved inside (misses())"
    )
    ap.add_argument("--calibration", type=Path, default=None, help="search from this calibration's walks")
    ap.add_argument(
        "--write-calibration", type=Path, default=None, help="write the best point as a calibration folder"
    )
    ap.add_argument("--grip", action="store_true", help="also replay each candidate at friction 1.2")
    ap.add_argument("--ellipse", action="store_true", help="also replay each candidate on the elliptic cone")
    ap.add_argument(
        "--switch-cycle", type=float, default=6.0,
        help="--grip/--ellipse: switch to that floor after this many cycles (0: replay from standing)",
    )  # fmt: skip
    a = ap.parse_args()
    conditions: list[dict[str, object]] = []
    if a.grip:
        conditions.append({"friction": 1.2})
    if a.ellipse:
        conditions.append({"cone": "elliptic"})
    ages = [float(x) for x in a.ages.split(",")]
    if not 0.0 <= a.switch_cycle < a.cycles:
        print(f"lever_search.py: --switch-cycle: expected 0 <= cycles < {a.cycles:g}", file=sys.stderr)
        raise SystemExit(2)
    search = Horses(ages, a.cycles, a.margin, a.calibration, tuple(conditions), a.switch_cycle)
    x0 = np.zeros(N_LEVERS) if a.x0 is None else np.array([float(v) for v in a.x0.split(",")])
    if x0.shape != (N_LEVERS,):
        print(f"lever_search.py: --x0: expected {N_LEVERS} comma-separated numbers", file=sys.stderr)
        raise SystemExit(2)
    es = cma.CMAEvolutionStrategy(x0, a.sigma, {"popsize": a.popsize, "seed": a.seed, "verbose": -9})
    start = search.play([lever_string(x0)])
    print(f"start: miss {sum(float(r[3][0]) for r in start):.3f}")
    best_x, best_score = x0, sum(float(r[3][0]) for r in start)
    for gen in range(a.generations):
        xs = es.ask()
        levers = [lever_string(np.asarray(x)) for x in xs]
        check_levers(levers, "lever_search.py")
        scores = np.sum([r[3] for r in search.play(levers)], axis=0)
        es.tell(xs, scores.tolist())
        i = int(np.argmin(scores))
        if scores[i] < best_score:
            best_score, best_x = float(scores[i]), np.asarray(xs[i])
        print(
            f"generation {gen + 1}: best {scores[i]:.3f}, median {np.median(scores):.3f}, so far {best_score:.3f}"
        )
        sys.stdout.flush()
    best = lever_string(best_x)
    print(f"best levers: {best}")
    print(f"best x: {','.join(f'{v:.4f}' for v in best_x)}")
    if a.write_calibration is not None:
        command = "python bench/lever_search.py " + " ".join(sys.argv[1:])
        write_calibration(best, a.write_calibration, a.calibration, command)
    verify = Horses([float(x) for x in a.verify.split(",")], a.cycles, calibration=a.calibration)
    print(
        "| age d | lever | falls | speed (target) m/s | duty LF RF LH RH | planted | slip cm | touchdowns | miss |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    passing = 0
    for age, target, m, miss in verify.play(["base", best]):
        for i, name in enumerate(("base", "best")):
            fell = bool(m.fallen[i] or m.diverged[i])
            print(
                f"| {age:g} | {name} | {'yes' if fell else 'no'} | {m.speed_mps[i]:.3f} ({target:.3f}) "
                f"{walk_figures(m, i)} {miss[i]:.3f} |"
            )
        passing += bool(miss[1] == 0.0)
    print(f"best_miss={best_score:.3f}")
    print(f"lever_search_passing={passing}/{len(verify.horses)}")


if __name__ == "__main__":
    main()
