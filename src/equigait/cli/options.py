"""Option definitions shared by the commands: one spelling per concept, one help text, one parser.

Each is an `Annotated` type; a command gives its own default (`cycles: Cycles = 4.0`). Where a
command words a shared concept its own way (or types it differently), it uses the concept's
factory (`seed_option("Base seed; ...")`), so the option's name is still spelled only here. Values that
typer would reject with a usage traceback (an age of "abc") are taken as text and parsed here
into one-line `InputError`s that name the option.

Renamed for one spelling per concept; the old spellings are still accepted for one release as
hidden aliases (not in --help; README "Commands" lists them), each mapped by `alias`:
    herd --breed FILE          -> --growth FILE         (growth curves of another breed)
    model --breed FILE         -> --base-model FILE     (the mature base model)
    experiment --sweep-steps 8,4 -> --sweep 8x4
    herd/demo --budget GENxPOP -> --generations GEN --population POP (quick, table1 still read)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

from equigait.errors import InputError

T = TypeVar("T")


def _shared(name: str, default_help: str) -> Callable[..., Any]:
    """An option factory: `name` is spelled here only; a command may word the help its own way
    (`Annotated[int, seed_option("Herd seed: ...")]`) where the concept reads differently there."""

    def make(help: str = default_help) -> Any:
        return typer.Option(name, help=help)

    return make


# The shared concepts (tests/structure/test_cli_options.py: no command spells these names itself)
SHARED_NAMES = (
    "--age",
    "--cycles",
    "--generations",
    "--population",
    "--seed",
    "--executor",
    "--workers",
    "--address",
)
age_option = _shared("--age", "Age of the horse in days.")
cycles_option = _shared("--cycles", "Gait cycles simulated per evaluation.")
generations_option = _shared("--generations", "Generations of each search (overrides the parameters).")
population_option = _shared("--population", "Population of each search (overrides the parameters).")
seed_option = _shared("--seed", "Random seed (same seed, same result).")
executor_option = _shared("--executor", "inprocess, local (worker processes on this machine) or ray.")
workers_option = _shared("--workers", "Worker processes for local/ray.")
address_option = _shared("--address", "Address of an existing Ray cluster ('host:port' of its head node).")

Age = Annotated[str, age_option()]
Cycles = Annotated[float, cycles_option()]
SimCycles = Annotated[float, cycles_option("Gait cycles to simulate; the first is start-up, not measured.")]
ValidationCycles = Annotated[
    float, typer.Option("--validation-cycles", help="Cycles of the final check and the recorded walk.")
]
SelectionCandidates = Annotated[
    int,
    typer.Option(
        "--selection-candidates",
        help="Best distinct gaits the final selection re-checks over the validation cycles and its harder "
        "conditions; the walk it records is the best of them that walks.",
    ),
]
SelectionStartRamps = Annotated[
    str,
    typer.Option(
        "--selection-start-ramps",
        help="The final selection also starts each candidate from standing with its targets ramped in over "
        "each of these many cycles (comma list; the searches' start is 0.5), or 'none'; runs made before "
        "2026-12-24 had none (resume them with --selection-start-ramps none).",
    ),
]
SelectionWalkChecks = Annotated[
    bool,
    typer.Option(
        "--selection-walk-checks/--no-selection-walk-checks",
        help="The final selection also counts the walk checks each candidate's nominal validation run "
        "passes (duty band, Froude speed, planted stance, slip, drift, ...); runs made before 2026-12-20 "
        "did not (resume them with --no-selection-walk-checks --selection-candidates 8).",
    ),
]
SelectionStartSameWalk = Annotated[
    bool,
    typer.Option(
        "--selection-start-same-walk/--no-selection-start-same-walk",
        help="A candidate passes one of the final selection's other starts when it walks the same walk "
        "as its nominal run (footfall order, speed within 10 %: the walk checks' start checks), and the "
        "starts rank after the other conditions; runs made before 2026-12-25 asked only that it not fall "
        "and counted it with the rest (resume them with --no-selection-start-same-walk).",
    ),
]
Generations = Annotated[int | None, generations_option()]
Population = Annotated[int | None, population_option()]
Params = Annotated[
    Path | None, typer.Option("--params", help="GE parameters TOML (GEVA key names); default: Table 1.")
]
Seed = Annotated[int, seed_option()]
Growth = Annotated[Path | None, typer.Option("--growth", help="Growth-curve TOML of another breed.")]
Sweep = Annotated[str, typer.Option("--sweep", help="s-d range sweep grid, k steps x b steps (e.g. 8x4).")]
SweepExtend = Annotated[
    int,
    typer.Option(
        "--sweep-extend",
        help="Steps the sweep's grid may grow past each edge its best double sits on (0: the box alone).",
    ),
]
Executor = Annotated[str, executor_option()]
Workers = Annotated[int | None, workers_option()]
Address = Annotated[str | None, address_option()]
AsJson = Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")]
Backend = Annotated[
    str,
    typer.Option(
        "--backend",
        help="Physics engine: mujoco (C MuJoCo) or mjx (MuJoCo MJX on JAX, for a GPU; pip install '.\\[mjx]'). "
        "Part of a run's configuration: a run resumes on the engine that began it.",
    ),
]

# hidden aliases (old spellings, one release)
OldBreed = Annotated[Path | None, typer.Option("--breed", hidden=True)]
OldSweepSteps = Annotated[str | None, typer.Option("--sweep-steps", hidden=True)]
OldBudget = Annotated[str | None, typer.Option("--budget", hidden=True)]


def alias(new: T | None, old: T | None, *, new_name: str, old_name: str) -> T | None:
    """The value of an option given under its new or its old (hidden) spelling, not both."""
    if old is None:
        return new
    if new is not None:
        raise InputError(f"is the old spelling of {new_name}: give one of them", source=old_name)
    return old


def parse_age(text: str) -> float:
    """--age: a finite number of days (the growth file's youngest age is checked where it is read)."""
    try:
        age = float(text)
    except ValueError:
        raise InputError(f"age must be a number of days, got {text!r}", source="--age") from None
    if not math.isfinite(age):
        raise InputError(f"age must be a finite number of days, got {text!r}", source="--age")
    return age


def parse_backend(text: str) -> str:
    """--backend: "mujoco" or "mjx"; mjx only where JAX and MuJoCo MJX import (the [mjx] extra)."""
    from equigait.physics.mjx_backend import BACKENDS

    if text not in BACKENDS:
        raise InputError(f"expected one of {', '.join(BACKENDS)}, got {text!r}", source="--backend")
    if text == "mjx":
        from equigait.physics.mjx_model import import_mjx

        try:
            import_mjx()
        except ImportError as exc:
            missing = f" (no module {exc.name!r} here)" if exc.name else ""
            raise InputError(f"--backend mjx needs `pip install '.[mjx]'`{missing}") from None
    return text


def parse_steps(text: str, source: str = "--sweep") -> tuple[int, int]:
    """--sweep `8x4` (or the old `8,4`) -> (8, 4): k steps and b steps of the s-d sweep, each >= 2."""
    parts = text.lower().replace(",", "x").split("x")
    try:
        k, b = (int(p) for p in parts)
    except ValueError:
        raise InputError(f"expected KxB with both >= 2 (e.g. 8x4), got {text!r}", source=source) from None
    if k < 2 or b < 2:
        raise InputError(f"expected KxB with both >= 2 (e.g. 8x4), got {text!r}", source=source)
    from equigait import limits

    if max(k, b) > limits.MAX_SWEEP_STEPS:
        raise InputError(
            f"expected KxB with both <= {limits.MAX_SWEEP_STEPS} (the sweep simulates K x B horses at once), "
            f"got {text!r}",
            source=source,
        )
    return k, b


FitnessFile = Annotated[
    Path | None,
    typer.Option(
        "--fitness",
        help="TOML of gait and s-d fitness weights (\\[gait], \\[sd]; every key optional, see "
        "equigait.fitness.config_file); recorded in the run's config.",
    ),
]

CalibrationDir = Annotated[
    Path | None,
    typer.Option(
        "--calibration",
        help="Folder with sd_base_range.toml and base_gait.toml (`equigait calibrate --write-data`); "
        "default: the one in $EQUIGAIT_DATA_DIR or ~/.local/share/equigait if written, else the shipped one.",
    ),
]
ScoreFrictions = Annotated[
    str | None,
    typer.Option(
        "--score-frictions",
        help="Score every candidate on floors of these frictions, e.g. 0.6,1.2 (the worst run counts; "
        "the nominal floor is 0.8) and check each in the final selection: a walk should need neither "
        "sliding hooves nor more grip than a field gives. Default: the nominal floor only.",
    ),
]
ScoreStartRamps = Annotated[
    str,
    typer.Option(
        "--score-start-ramps",
        help="Score every candidate from these starts from standing too, its targets ramped in over so many "
        "cycles, e.g. 0.5,1 (the worst run counts; the searches' own start is 0.5, list it to score it) and "
        "check each in the final selection: a walk selected from one start can fall from another. "
        "Default: none, the searches' start only.",
    ),
]


RunTimestep = Annotated[
    float,
    typer.Option(
        "--timestep",
        help="Physics timestep in seconds of every simulation of the run. At 2 ms (runs before 2026-12-19) "
        "gaits rank unlike a 0.5 ms reference and the fore hooves' drag at lift-off does not show; 1 ms "
        "costs about twice the physics of 2 ms.",
    ),
]

RunCone = Annotated[
    str,
    typer.Option(
        "--cone",
        help="Friction cone of every simulation: pyramidal (MuJoCo's default, every run before 2026-12-24) or "
        "elliptic (Coulomb's circle: the hooves slide less). A search needs a calibration made on the same "
        "cone (`equigait calibrate --cone elliptic`, then --calibration).",
        callback=lambda value: parse_cone(value),  # checked while parsing: a bad one writes nothing
    ),
]


def parse_cone(text: str) -> str:
    from equigait.physics.sim_config import CONES

    if text not in CONES:
        raise InputError(f"expected one of {', '.join(CONES)}, got {text!r}", source="--cone")
    return text


def _numbers(text: str, *, expected: str, source: str) -> tuple[float, ...]:
    """'0.6,1.2' -> (0.6, 1.2); anything else is one line naming `source` and what was `expected`."""
    try:
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"expected {expected}, got {text!r}", source=source) from None


def parse_start_ramps(text: str, source: str = "--selection-start-ramps") -> tuple[float, ...]:
    """'0.25,1' -> (0.25, 1.0); 'none' (or empty) -> () (the searches' start only)."""
    if not text.strip() or text.strip().lower() == "none":
        return ()
    return _numbers(text, expected="comma-separated cycles such as 0.25,1 or none", source=source)


def parse_frictions(text: str | None) -> tuple[float, ...]:
    """'0.6,1.2' -> (0.6, 1.2); None -> () (the nominal floor only)."""
    if text is None or not text.strip():
        return ()
    return _numbers(text, expected="comma-separated numbers such as 0.6,1.2", source="--score-frictions")
