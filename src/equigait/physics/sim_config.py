"""How a batch of gaits is simulated and judged: run length, start-up, fall and divergence limits.

Policy (why each default):
- Every candidate starts from the model's "stand" keyframe at rest, with targets ramped smoothly
  from square standing (q = 0) into its gait over the first `ramp_cycles` of its own period, so a
  gait never starts with a step change in targets.
- A candidate runs `cycles` of its own period. The first `warmup_cycles` are start-up: metrics are
  measured over the cycles after it, on each candidate's own window (gaits may differ in period;
  the batch is simulated to the longest).
- Fallen: at any time up to the end of its window the trunk is below `fall_height_fraction` of its
  standing height, or its roll or pitch exceeds `fall_tilt_deg`.
- Diverged: MuJoCo flagged the step (it then resets the data and the rollout freezes: the time
  column stops advancing), a NaN appeared, or a joint speed exceeded `max_qvel`.
- Contact: a hoof is loaded when its touch force exceeds `contact_fraction_bw` of body weight;
  contact blips and gaps shorter than `debounce_s` are removed (walking notes: at most ~20 ms, a
  longer debounce hides bouncing gaits).
"""

from __future__ import annotations

import os
from dataclasses import dataclass


def default_nthread() -> int:
    """Two threads: the project's machines have 2 cores, and callers may run several simulators."""
    return max(1, min(2, os.cpu_count() or 1))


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

    def __post_init__(self) -> None:
        if not self.timestep > 0:
            raise ValueError(f"SimConfig.timestep must be > 0 s, got {self.timestep}")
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
        if self.nthread < 0:
            raise ValueError(f"SimConfig.nthread must be >= 0, got {self.nthread}")
        if not self.frame_rate > 0:
            raise ValueError(f"SimConfig.frame_rate must be > 0, got {self.frame_rate}")

    @property
    def threads(self) -> int:
        return self.nthread or default_nthread()
