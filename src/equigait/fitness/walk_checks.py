"""The credible-walk checks: does a gait on a horse walk as a biomechanist and an animator expect?

Each best gait is replayed for `cycles` (20) cycles, nominally and under harder conditions, and
checked against fixed limits (the walks issue's list; limits are data, in `LIMITS`):

- nominal run: never falls; lateral-sequence footfall (LH, LF, RH, RF); every hoof's duty factor in
  [0.55, 0.70]; speed within 10 % of its Froude target; exactly one touchdown per hoof per cycle;
  planted duty factor >= 0.5 and median slip per stance <= 3 cm for every hoof; lateral drift
  <= 0.3 m per 20 cycles and |crab angle| <= 2 deg; peak fore-hoof load <= 10 N/kg; per-joint cost
  of transport <= 0.6; every joint's omega*dt <= 1 at the gains used;
- still walks (does not fall) at floor friction 0.6, after a +-0.1 m/s lateral kick and after a
  +-300 N x 0.2 s lateral push (at cycle 2);
- at 1 ms and 0.5 ms: does not fall, same footfall order, speed within 5 % and every duty factor
  within 0.03 of the 2 ms run. (Generally at a half and a quarter of the run's own timestep: a run
  optimised at 1 ms is checked at 0.5 and 0.25 ms, so neither check is the nominal run again.)

Beyond the issue's list (`WalkReport.extra`, counted apart so the list's totals stay comparable):
- walks on a grippier floor, friction 1.2 [ESTIMATE: rubber-like footing]: does not fall, same
  footfall order, speed within 10 % of the nominal run (0.02 m/s for a horse that hardly moves).
  Every friction replay is the same floor with another grip (physics/sim_config.py: before
  2026-12-24 MuJoCo's pyramid also made the floor 3x softer at 1.2 and 2x harder at 0.6: the
  adult's default walk fell at 1.2 from the softer floor; bench/cone_friction.py).
- peak hind-hoof load <= 6.6 N/kg [ESTIMATE: the fore limit's margin, 10 / 7.1 = 1.4x Bobbert et
  al. 2007's walking fore peak, applied to their hind peak 4.7 N/kg, H confidence]. The list checks
  the fore only; the shipped default walks land the hind at 9.2 N/kg (adult, 1 ms), an impact at
  about twice its mean stance load.
- slip per stance <= 3 cm at a quarter of the run's timestep (0.5 ms for a 2 ms run): the figure
  the nominal check reads at the run's timestep, where it has converged. At 2 ms a loaded hoof's
  contact point oscillates back and forth, and the fore hooves' drag at lift-off is not resolved
  (bench/slip_profile.py), so the 2 ms slip is not the walk's slip.
- the same walk from a quicker and from a slower start: the targets ramped in from standing over
  0.25 and over 1 cycle instead of the runs' 0.5 (measured from cycle max(1, ramp + 0.5)): does
  not fall, same footfall order, speed within 10 % of the nominal run. Every search scores its
  walks from one start; once walking they keep their walk on other floors (bench/floor_switch.py),
  but started otherwise about a quarter fall and a third of the rest settle into another walk
  (bench/results/floor_switch_2026-12-24.md): a walk a horse can start into only one way.
- the same walk at friction 1.2 once walking: the floor switched to it at cycle 6 (mid-run for
  shorter check runs; physics/floor_switch.py), the walk after the switch against the nominal run
  over the same cycles (no fall, same footfall order, speed within 10 %). The grip check above
  starts from standing on the grippier floor, so it tests the start with the grip; this one tests
  the walk's own need of the floor.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from equigait.anatomy import HorseSpec
from equigait.fitness.froude import DEFAULT_FROUDE, predict
from equigait.gait import Gait
from equigait.physics.floor_switch import simulate_switched
from equigait.physics.metrics_types import Metrics
from equigait.physics.model import build_model
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig, start_overrides
from equigait.physics.stability import omega_dt

LATERAL_SEQUENCE = "LH,LF,RH,RF"
LIMITS: Mapping[str, float] = MappingProxyType(
    {
        "duty_low": 0.55,
        "duty_high": 0.70,
        "speed_rel": 0.10,
        "planted": 0.50,
        "slip_m": 0.03,
        "drift_m_per_20": 0.3,
        "crab_deg": 2.0,
        "fore_load_n_per_kg": 10.0,
        "cot": 0.6,
        "omega_dt": 1.0,
        "low_friction": 0.6,
        "kick_mps": 0.1,
        "push_n": 300.0,
        "dt_speed_rel": 0.05,
        "dt_duty": 0.03,
        "grip_friction": 1.2,
        "grip_speed_rel": 0.10,
        "hind_load_n_per_kg": 6.6,
        "quick_start_ramp_cycles": 0.25,
        "slow_start_ramp_cycles": 1.0,
        "start_speed_rel": 0.10,
        "grip_switch_cycle": 6.0,
    }
)


@dataclass(frozen=True)
class Check:
    name: str
    passed: bool
    value: str  # the measured figure(s), formatted


@dataclass(frozen=True)
class WalkReport:
    checks: tuple[Check, ...]
    nominal: Metrics
    extra: tuple[Check, ...] = ()  # beyond the list (module docstring)

    @property
    def passed(self) -> int:
        return sum(c.passed for c in self.checks)

    @property
    def total(self) -> int:
        return len(self.checks)


def _walks(m: Metrics) -> bool:
    return not (bool(m.fallen[0]) or bool(m.diverged[0]))


def nominal_passes(m: Metrics, *, target_speed_mps: float, measured_cycles: float) -> dict[str, np.ndarray]:
    """Per candidate of the batch `m` (B,), whether it passes each check of the list that reads the
    nominal run's metrics alone (names as `check_walk` prints them; NaN, nothing measured, fails):
    footfall, duty band, Froude speed, touchdowns, planted stance, slip, drift, crab, fore load and
    cost of transport. `check_walk` takes its nominal verdicts from here, and the final selection
    (optimise/selection.py) counts them, so both judge a walk alike."""
    L = LIMITS
    duty = np.asarray(m.duty_factors, dtype=np.float64)
    speed = np.asarray(m.speed_mps, dtype=np.float64)
    td = np.asarray(m.touchdowns_per_cycle, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        return {
            "lateral footfall": np.array([o == LATERAL_SEQUENCE for o in m.footfall_order], dtype=bool),
            "duty factor 0.55-0.70": np.all((duty >= L["duty_low"]) & (duty <= L["duty_high"]), axis=1),
            "speed within 10% of Froude": np.abs(speed - target_speed_mps) / target_speed_mps
            <= L["speed_rel"],
            "1 touchdown per hoof per cycle": np.all(np.abs(td - 1.0) < 0.5 / measured_cycles, axis=1),
            "planted duty >= 0.50": np.all(np.asarray(m.planted_duty_factors) >= L["planted"], axis=1),
            "slip per stance <= 3 cm": np.all(np.asarray(m.slip_per_stance_m) <= L["slip_m"], axis=1),
            # lateral_drift_m is per 10 cycles
            "drift <= 0.3 m / 20 cycles": np.abs(np.asarray(m.lateral_drift_m)) * 2.0 <= L["drift_m_per_20"],
            "|crab| <= 2 deg": np.abs(np.asarray(m.crab_angle_deg)) <= L["crab_deg"],
            "peak fore load <= 10 N/kg": np.asarray(m.peak_hoof_load_n_per_kg)[:, 0]
            <= L["fore_load_n_per_kg"],
            "per-joint CoT <= 0.6": np.asarray(m.cost_of_transport) <= L["cot"],
        }


def check_walk(
    spec: HorseSpec,
    gait: Gait,
    kp: np.ndarray,
    kv: np.ndarray,
    *,
    cycles: float = 20.0,
    froude: float = DEFAULT_FROUDE,
    base: SimConfig | None = None,
    sweep_on_edge: bool | None = None,
) -> WalkReport:
    base = replace(base or SimConfig(), cycles=cycles)
    kp_b, kv_b = np.asarray(kp)[None, :], np.asarray(kv)[None, :]

    def run(**kw: Any) -> Metrics:
        return simulate(spec, [gait], kp_b, kv_b, replace(base, **kw)).metrics

    L = LIMITS
    # the nominal run and the floor switched once walking (an extra check, below) are one rollout
    sw = min(L["grip_switch_cycle"], 0.5 * cycles)
    switch = simulate_switched(
        spec, [gait], kp_b, kv_b, base, [(L["grip_friction"], base.cone)], switch_cycle=sw
    )
    m = switch.whole
    checks: list[Check] = []

    def add(name: str, ok: bool, value: str) -> None:
        checks.append(Check(name, bool(ok), value))

    target = predict(m.hip_height_m, froude).speed_mps
    add("never falls", _walks(m), f"fallen={bool(m.fallen[0])} diverged={bool(m.diverged[0])}")
    duty = m.duty_factors[0]
    shown = [  # the figure each nominal check prints, in nominal_passes' order
        m.footfall_order[0] or "-",
        _fmt(duty, digits=3),  # 3 places: a 0.549 that fails the 0.55 band must not print as 0.55
        f"{m.speed_mps[0]:.3f} vs {target:.3f} m/s",
        _fmt(m.touchdowns_per_cycle[0]),
        _fmt(m.planted_duty_factors[0], digits=3),
        _fmt(m.slip_per_stance_m[0] * 100.0, "cm"),
        f"{abs(float(m.lateral_drift_m[0])) * 2.0:.3f} m",
        f"{float(m.crab_angle_deg[0]):.2f} deg",
        f"{float(m.peak_hoof_load_n_per_kg[0, 0]):.2f} N/kg",
        f"{float(m.cost_of_transport[0]):.3f}",
    ]
    verdicts = nominal_passes(m, target_speed_mps=target, measured_cycles=cycles - base.warmup_cycles)
    for (name, ok), value in zip(verdicts.items(), shown, strict=True):
        add(name, bool(ok[0]), value)
    wdt = omega_dt(build_model(spec), kp, base.timestep)
    add("omega*dt <= 1 every joint", float(wdt.max()) <= L["omega_dt"], f"max {wdt.max():.2f}")
    if sweep_on_edge is not None:
        add("sweep double not on box edge", not sweep_on_edge, "on edge" if sweep_on_edge else "interior")

    at = min(2.0, 0.5 * cycles)  # cycle 2, or mid-run for short check runs
    low = run(friction=L["low_friction"])
    add("walks at friction 0.6", _walks(low), f"speed {low.speed_mps[0]:.3f}")
    for sign in (1.0, -1.0):
        k = run(kick_mps=sign * L["kick_mps"], kick_cycle=at)
        add(
            f"walks after {sign * L['kick_mps']:+.1f} m/s kick",
            _walks(k),
            f"drift {k.lateral_drift_m[0]:.2f} m",
        )
    for sign in (1.0, -1.0):
        p = run(push_n=sign * L["push_n"], push_cycle=at)
        add(f"walks after {sign * L['push_n']:+.0f} N push", _walks(p), f"drift {p.lateral_drift_m[0]:.2f} m")
    v0 = abs(float(m.speed_mps[0]))
    finest = m
    for dt in (base.timestep / 2.0, base.timestep / 4.0):
        f = finest = run(timestep=dt)
        same = _same_walk(f, m, L["dt_speed_rel"] * v0) and bool(
            np.all(np.abs(f.duty_factors[0] - duty) <= L["dt_duty"])
        )
        add(
            f"same walk at {dt * 1000:g} ms",
            same,
            f"{f.footfall_order[0] or '-'} speed {f.speed_mps[0]:.3f} duty {_fmt(f.duty_factors[0])}",
        )
    grip = run(friction=L["grip_friction"])
    hind = float(m.peak_hoof_load_n_per_kg[0, 1])
    extra: tuple[Check, ...] = (
        Check(
            f"same walk at friction {L['grip_friction']:g}",
            _same_walk(grip, m, max(L["grip_speed_rel"] * v0, 0.02)),
            f"{grip.footfall_order[0] or '-'} speed {grip.speed_mps[0]:.3f}",
        ),
        Check(
            f"peak hind load <= {L['hind_load_n_per_kg']:g} N/kg",
            hind <= L["hind_load_n_per_kg"],
            f"{hind:.2f} N/kg",
        ),
        Check(
            f"slip per stance <= 3 cm at {base.timestep / 4.0 * 1000:g} ms",
            _walks(finest) and bool(np.all(finest.slip_per_stance_m[0] <= L["slip_m"])),
            _fmt(finest.slip_per_stance_m[0] * 100.0, "cm"),
        ),
    )
    after, (walking,) = switch.nominal, switch.switched
    va = abs(float(after.speed_mps[0]))
    last = Check(
        f"same walk at friction {L['grip_friction']:g} once walking",
        _same_walk(walking, after, max(L["grip_speed_rel"] * va, 0.02)),
        f"{walking.footfall_order[0] or '-'} speed {walking.speed_mps[0]:.3f} vs {va:.3f} from cycle {sw:g}",
    )
    for key in ("quick_start_ramp_cycles", "slow_start_ramp_cycles"):
        ramp = L[key]
        st = run(**start_overrides(ramp, base.warmup_cycles))
        extra += (
            Check(
                f"same walk from a {ramp:g}-cycle start",
                _same_walk(st, m, max(L["start_speed_rel"] * v0, 0.02)),
                f"{st.footfall_order[0] or '-'} speed {st.speed_mps[0]:.3f}",
            ),
        )
    return WalkReport(tuple(checks), m, (*extra, last))


def _same_walk(other: Metrics, nominal: Metrics, speed_tol_mps: float) -> bool:
    """`other` walks (no fall), in the nominal run's footfall order, within `speed_tol_mps` of its speed."""
    return (
        _walks(other)
        and other.footfall_order[0] == nominal.footfall_order[0]
        and abs(float(other.speed_mps[0]) - float(nominal.speed_mps[0])) <= speed_tol_mps
    )


def _fmt(values: np.ndarray, unit: str = "", *, digits: int = 2) -> str:
    return " ".join(f"{v:.{digits}f}" for v in np.asarray(values)) + (f" {unit}" if unit else "")
