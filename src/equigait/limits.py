"""Upper bounds on every size and count a user can give, each with why it is where it is.

A value past a bound is rejected with an `InputError` that states the bound, before any work
starts: without them `--cycles 1e9` tried to allocate 92 TiB and a population of 10**12 grew
until the machine killed it. The bounds are far above any run the paper or a herd needs; they
only catch typos and units mistakes. Library code names the field (`SimConfig.cycles`), the CLI
names its flag.
"""

from __future__ import annotations

import math

from equigait.errors import InputError

# Gait cycles per simulation. A cycle is ~1.15 s of walk, 575 steps at the 2 ms timestep; each
# recorded step keeps ~100 float64 sensor values per candidate. 1000 cycles of a population of 75
# is ~3.5 GB of recordings: the most that fits a laptop. The paper uses 4 (validation 10).
MAX_CYCLES = 200.0  # 200 cycles of a 1.3 s gait at 0.1 ms: 2.6 M steps, a few GB of recorded state
# Smallest physics timestep: 0.1 ms is 20x finer than the default (2 ms) and keeps a 10-cycle run
# under ~0.2 M steps per candidate; finer only multiplies the memory for the same motion.
MIN_TIMESTEP_S = 1e-4
MAX_TIMESTEP_S = 0.02  # coarser than 20 ms, the implicit integrator no longer resolves a hoof strike
# GE sizes: Table 1 is 50 generations of 75. 10**5 individuals or generations are days of
# simulation each; anything larger is a typo.
MAX_POPULATION = 100_000
MAX_GENERATIONS = 100_000
MAX_RUNS = 10_000  # experiment runs per (model, approach): the paper uses 30
MAX_HORSES = 10_000  # horses in a herd
MAX_SWEEP_STEPS = 1_000  # s-d sweep grid steps per axis (the default is 8x4)
MAX_SELECTION_CANDIDATES = (
    10_000  # gaits the final selection re-checks (default 24), each a few validation runs
)
MAX_SWEEP_EXTEND_STEPS = 100  # steps the sweep grows past an edge (default 4), a row or column each
MAX_ROUNDS = 100  # calibration rounds (the shipped calibration used 3)
MAX_SCORE_FRICTIONS = 8  # floors each candidate is scored on (optimise --score-frictions); each one more run
MAX_WRAPS = 1_000  # GE genome wraps (Table 1: 3); each wrap re-reads the genome, so this bounds mapping time
# Worker processes: each holds a MuJoCo model and a Python interpreter (~150 MB); 1024 is past the
# largest single machine's cores, and more than the OS lets one user start on a small one.
MAX_WORKERS = 1024
# Joint gains, as multiples of the horse's own mass-scaled defaults (physics.model.default_gains).
# The calibrated adult moves between 1x and 8x k and 0.5x and 4x b (data/sd_base_range.toml); at
# 1e12 N m s/rad damping the horse is rigid and reported neither fallen nor diverged, which is
# a meaningless walk. 1000x the default is far past any gain that still lets the joints move.
MAX_GAIN_MULTIPLE = 1000.0
MAX_VIDEO_PIXELS = 4096  # frame width/height: 4K; MuJoCo's offscreen buffer is allocated at this size
MAX_VIDEO_SECONDS = 600.0  # 10 minutes of 30 fps frames (~18,000): a walk cycle loops after ~1 s
MAX_FPS = 240.0


def check_range(value: float, low: float, high: float, *, field: str, unit: str = "") -> float:
    """`value` if it is a finite number in [low, high]; else an InputError naming the field and bound."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(
            f"expected a finite number in [{low:g}, {high:g}]{unit}, got {value!r}", source=field
        )
    if not low <= value <= high:
        raise InputError(f"expected a number in [{low:g}, {high:g}]{unit}, got {value:g}", source=field)
    return value


def check_timestep(value: float, *, field: str) -> float:
    """`value` if it is a physics timestep in [MIN_TIMESTEP_S, MAX_TIMESTEP_S] seconds; else an InputError."""
    return check_range(value, MIN_TIMESTEP_S, MAX_TIMESTEP_S, field=field, unit=" s")


def check_count(value: int, low: int, high: int, *, field: str) -> int:
    """`value` if it is a whole number in [low, high]; else an InputError naming the field and bound."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise InputError(f"expected a whole number in [{low}, {high}], got {value!r}", source=field)
    return value
