"""How a batch of gaits is simulated and judged: run length, start-up, fall and divergence limits.

Policy (why each default):
- Every candidate starts from the model's "stand" keyframe at rest, with targets ramped smoothly
  from square standing (q = 0) into its gait over the first `ramp_cycles` of its own period, so a
  gait never starts with a step change in targets.
- A candidate runs `cycles` of its own period. The first `warmup_cycles` are start-up: metrics are
  measured over the cycles after it, on each candidate's own window (gaits may differ in period;
  the batch is simulated to the longest).
- Fallen: at any time up to the end of its window the trunk is below `fall_height_fraction` of its
  standing height, or its roll or pitch exceeds `fall_tilt_deg`. Its run ends there: distance is
  measured up to the fall, what follows (a blow-up included) is not looked at, and the simulation
  stops soon after it (physics/early_stop.py).
- Diverged: MuJoCo flagged the step (it then resets the data and the rollout freezes: the time
  column stops advancing), a NaN appeared, or a joint speed exceeded `max_qvel`.
- Contact: a hoof is loaded when its touch force exceeds `contact_fraction_bw` of body weight;
  contact blips and gaps shorter than `debounce_s` are removed (walking notes: at most ~20 ms, a
  longer debounce hides bouncing gaits).
- Ground: `friction` is the hoof-floor sliding friction coefficient (set on the floor and on every
  sole; MuJoCo takes the larger of the two geoms'). Default 0.8 [ESTIMATE]: an unshod hoof on dry,
  firm ground. Vos & Riemersma 2006 (Equine and Comparative Exercise Physiology) measured
  hoof-ground friction of shod and unshod hooves on concrete, tarmac and rubber and found bare
  hooves grip hard surfaces better than shod ones; their values were not available here, so 0.8 is
  an estimate, and every walk is also checked at 0.6 (`bench/walk_quality.py`).
- Friction cone: `cone` "pyramidal" (the default, every run so far) or "elliptic". MuJoCo's
  pyramidal cone (condim 3) bounds |f_t1| + |f_t2| <= mu f_n, a square inside Coulomb's circle
  |f_t| <= mu f_n, which is what the elliptic cone imposes. Measured (bench/results/
  contact_solver_2026-12-24.md): elliptic hooves slide 0.3-0.9 cm less per stance, but a search
  needs a base gait and s-d range calibrated on the same cone (`equigait calibrate --cone`): on
  the pyramidal calibration its walks lose must-show checks (32/40 against 36/40).
- A floor of another friction is the same floor with another grip. On MuJoCo's pyramidal cone
  the contact's softness grows with mu: every pyramid edge row gets the regulariser
  R_py = 2 mu^2 (1 + mu^2) w (1 - d)/d / impratio (engine_core_constraint.c, mj_diagApprox and
  mj_makeImpedance; MJX's constraint.py the same), so at impratio 1 the standing adult sinks 0.87 mm
  at mu 0.6, 1.80 at 0.8 and 5.48 at 1.2 (the elliptic cone: 3.22 mm at every mu), and its
  default walk replayed at mu 1.2 fell from the softer floor, not the grip (bench/results/
  cone_friction_2026-12-24.md; younger horses' walks still fall at some grippier floors on the
  held pyramid, not on the ellipse). So on the pyramid `impratio` is `floor_impratio(friction)`,
  mu^2 (1 + mu^2) / (mu0^2 (1 + mu0^2)) with mu0 = DEFAULT_FRICTION: R_py, and the standing sink
  (1.72-1.79 mm at mu 0.4-2.0), stay the default floor's. At the default friction it is exactly 1.
- Perturbations (robustness checks, off by default): `kick_mps` changes the whole horse's lateral
  (world y) velocity by that much at the start of cycle `kick_cycle` (a force m_i dv / dt on every
  body for one step); `push_n` pushes the trunk sideways with that force for `push_duration_s`
  from the start of cycle `push_cycle`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from equigait import limits
from equigait.jobs import available_cpus


def default_nthread() -> int:
    """Two threads: the project's machines have 2 cores, and callers may run several simulators.
    Fewer where this process may use fewer CPUs (`jobs.available_cpus`, the one CPU count)."""
    return min(2, available_cpus())


DEFAULT_FRICTION = 0.8  # [ESTIMATE], see the module docstring
DEFAULT_CONE = "pyramidal"
CONES = ("pyramidal", "elliptic")
LEGACY_CONE = "pyramidal"  # of every run, herd and calibration made before the setting (2026-12-24)
MAX_CYCLES = limits.MAX_CYCLES
MAX_FRICTION = 5.0


def floor_impratio(friction: float, cone: str) -> float:
    """MuJoCo's opt.impratio that keeps the floor's softness at `friction` that of DEFAULT_FRICTION
    (module docstring): 1 on the elliptic cone, whose normal rows do not depend on mu."""
    if cone != "pyramidal":
        return 1.0
    return friction**2 * (1.0 + friction**2) / (DEFAULT_FRICTION**2 * (1.0 + DEFAULT_FRICTION**2))


MAX_KICK_MPS = 5.0
MAX_PUSH_N = 1e5


@dataclass(frozen=True)
class SimConfig:
    cycles: float = 4.0
    warmup_cycles: float = 1.0
    ramp_cycles: float = 0.5
    timestep: float = 0.002
    integrator: str = "implicitfast"
    nthread: int = 0  # 0: default_nthread()
    fall_height_fraction: float = 0.7
    fall_tilt_deg: float = 35.0
    max_qvel: float = 200.0  # rad/s (m/s for the trunk): far above any gait, below a blow-up
    contact_fraction_bw: float = 0.02
    debounce_s: float = 0.02
    frame_rate: float = 30.0  # frames per second of recorded qpos for exporters
    friction: float = DEFAULT_FRICTION
    cone: str = DEFAULT_CONE
    kick_mps: float = 0.0
    kick_cycle: float = 2.0
    push_n: float = 0.0
    push_cycle: float = 2.0
    push_duration_s: float = 0.2
    backend: str = "mujoco"  # "mujoco" (C MuJoCo, rollout.py) or "mjx" (MuJoCo MJX, mjx_backend.py)

    def __post_init__(self) -> None:
        if not limits.MIN_TIMESTEP_S <= self.timestep <= limits.MAX_TIMESTEP_S:
            raise ValueError(
                f"SimConfig.timestep must be in [{limits.MIN_TIMESTEP_S:g}, {limits.MAX_TIMESTEP_S:g}] s, "
                f"got {self.timestep}"
            )
        if not self.cycles <= MAX_CYCLES:
            raise ValueError(f"SimConfig.cycles must be <= {MAX_CYCLES:g}, got {self.cycles}")
        if not 0.0 < self.friction <= MAX_FRICTION:
            raise ValueError(f"SimConfig.friction must be in (0, {MAX_FRICTION:g}], got {self.friction}")
        if not abs(self.kick_mps) <= MAX_KICK_MPS:
            raise ValueError(f"SimConfig.kick_mps must be within +-{MAX_KICK_MPS:g} m/s, got {self.kick_mps}")
        if not abs(self.push_n) <= MAX_PUSH_N:
            raise ValueError(f"SimConfig.push_n must be within +-{MAX_PUSH_N:g} N, got {self.push_n}")
        for name, active in (("kick_cycle", self.kick_mps != 0.0), ("push_cycle", self.push_n != 0.0)):
            v = getattr(self, name)
            if not (0.0 <= v < self.cycles or (not active and v >= 0.0)):
                raise ValueError(f"SimConfig.{name} must be in [0, cycles={self.cycles:g}), got {v}")
        if not 0.0 < self.push_duration_s <= 10.0:
            raise ValueError(f"SimConfig.push_duration_s must be in (0, 10] s, got {self.push_duration_s}")
        if not 0 <= self.ramp_cycles <= self.warmup_cycles:
            raise ValueError(
                f"SimConfig.ramp_cycles must be in [0, warmup_cycles={self.warmup_cycles}], got {self.ramp_cycles}"
            )
        if not self.cycles > self.warmup_cycles:
            raise ValueError(
                f"SimConfig.cycles must exceed warmup_cycles={self.warmup_cycles}, got {self.cycles}"
            )
        if self.integrator not in ("implicitfast", "implicit", "euler", "rk4"):
            raise ValueError(
                f"SimConfig.integrator must be implicitfast/implicit/euler/rk4, got {self.integrator!r}"
            )
        if self.cone not in CONES:
            raise ValueError(f"SimConfig.cone must be pyramidal or elliptic, got {self.cone!r}")
        if self.backend not in ("mujoco", "mjx"):
            raise ValueError(f"SimConfig.backend must be mujoco or mjx, got {self.backend!r}")
        if self.nthread < 0:
            raise ValueError(f"SimConfig.nthread must be >= 0, got {self.nthread}")
        if not self.frame_rate > 0:
            raise ValueError(f"SimConfig.frame_rate must be > 0, got {self.frame_rate}")

    @property
    def perturbed(self) -> bool:
        return self.kick_mps != 0.0 or self.push_n != 0.0

    @property
    def threads(self) -> int:
        return self.nthread or default_nthread()


def start_overrides(ramp_cycles: float, warmup_cycles: float = SimConfig.warmup_cycles) -> dict[str, float]:
    """SimConfig changes for a start from standing with the targets ramped in over `ramp_cycles`:
    measured from half a cycle after the ramp ends (or from `warmup_cycles`, if later), so the start's
    own blend is never measured. The walk checks' start checks, the final selection's other starts
    and bench/floor_switch.py all start a walk this way."""
    return {
        "ramp_cycles": float(ramp_cycles),
        "warmup_cycles": max(float(warmup_cycles), float(ramp_cycles) + 0.5),
    }


def started_from(config: SimConfig, ramp_cycles: float) -> SimConfig:
    """`config` started with its targets ramped in over `ramp_cycles` (start_overrides), run longer
    by as much as its measurement starts later, so it measures as many cycles as `config` does: a
    search scores every start over the same window (evaluate.PhenotypeFitness.score_start_ramps)."""
    o = start_overrides(ramp_cycles, config.warmup_cycles)
    later = o["warmup_cycles"] - config.warmup_cycles
    return replace(
        config, cycles=config.cycles + later, warmup_cycles=o["warmup_cycles"], ramp_cycles=o["ramp_cycles"]
    )
