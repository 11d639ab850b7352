"""Checks the commands share: library fields mapped to the command's flags, run-folder files.

Library code names the field at fault (`SimConfig.cycles`, `population_size`); a user typed a
flag. `flag_errors({"SimConfig.cycles": "--cycles"})` turns an error about a field into one that
starts with the flag and keeps the field: `--cycles: SimConfig.cycles must exceed ...`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from equigait import limits
from equigait.errors import InputError
from equigait.io import read_json_object


@contextmanager
def flag_errors(fields: Mapping[str, str]) -> Iterator[None]:
    """Re-raise an InputError or ValueError that names one of `fields` as an InputError of its flag
    (any other error passes unchanged: a ValueError about something else is a bug, not input).

    A qualified field (`SimConfig.cycles`, `'population_size'`) matches anywhere in the message; a
    bare one (`age_days`) only an InputError whose source it is, so `youngest_age_days` in a growth
    file's message is not taken for it."""
    try:
        yield
    except (InputError, ValueError) as exc:
        text = str(exc)
        source = exc.source if isinstance(exc, InputError) else None
        for field, flag in fields.items():
            qualified = "." in field or "'" in field
            if source == field or (qualified and field in text):
                raise InputError(text, source=flag) from None
        raise


def check_cycles(cycles: float, flag: str = "--cycles", *, timestep: float | None = None) -> None:
    """Cycles (and timestep) a SimConfig accepts, within the bounds of `equigait.limits`."""
    from equigait.physics.sim_config import SimConfig

    with flag_errors({"SimConfig.cycles": flag, "SimConfig.timestep": "--timestep"}):
        limits.check_range(cycles, 0.0, limits.MAX_CYCLES, field="SimConfig.cycles")
        if timestep is not None:
            limits.check_range(
                timestep, limits.MIN_TIMESTEP_S, limits.MAX_TIMESTEP_S, field="SimConfig.timestep", unit=" s"
            )
            SimConfig(cycles=cycles, timestep=timestep)
        else:
            SimConfig(cycles=cycles)


def check_age(age: float, flag: str = "--age") -> float:
    """A finite age of at most MAX_AGE_DAYS (older horses are all the mature base model). The
    youngest supported age is the growth file's; `build_spec` checks it (field `age_days`, which
    the commands map to --age with `AGE_FLAGS`)."""
    from equigait.herd.config import MAX_AGE_DAYS

    if not (isinstance(age, int | float) and math.isfinite(age) and age <= MAX_AGE_DAYS):
        raise InputError(
            f"expected an age in days of at most {MAX_AGE_DAYS:g} (older horses are the mature base model), "
            f"got {age!r}",
            source=flag,
        )
    return float(age)


AGE_FLAGS = {"age_days": "--age"}


def writable_dir(path: Path, flag: str = "--out") -> Path:
    """Create `path` (a folder) if needed and check a file can be written in it."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".equigait-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InputError(f"not writable ({exc.strerror})", source=f"{flag} {path}") from None
    return path


def writable_file(path: Path, flag: str = "--out") -> Path:
    """Check `path` (a file to be written) can be created: its folder exists or can be made."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create its folder ({exc.strerror})", source=f"{flag} {path}") from None
    if path.is_dir():
        raise InputError("is a folder; expected a file name", source=f"{flag} {path}")
    writable_dir(path.parent, flag)
    return path


# Files of an `equigait optimise` run folder that a resume reads back (optimise/pipeline.py).
RUN_JSON_FILES = (
    "config.json",
    "sweep.json",
    "range_sweep.json",
    "result.json",
    "selection.json",
    "phase.json",
)


def check_run_files(run: Path) -> None:
    """Every JSON state file in a run folder parses as an object (a resume would read them)."""
    if not run.is_dir():
        return
    for name in RUN_JSON_FILES:
        for path in sorted(run.rglob(name)):
            read_json_object(path)


def check_workers(workers: int | None) -> None:
    """--workers: None (the default) or a whole number in [1, limits.MAX_WORKERS]."""
    if workers is not None:
        limits.check_count(workers, 1, limits.MAX_WORKERS, field="--workers")


# The fields of the herd and experiment libraries, and the flags that set them.
HERD_FLAGS = {
    "HerdConfig.ages": "--ages",
    "HerdConfig.count": "--count",
    "HerdConfig.seed": "--seed",
    "HerdConfig.validation_cycles": "--validation-cycles",
    "HerdConfig.cycles": "--cycles",
    "HerdConfig.budget": "--budget",
    "HerdConfig.backend": "--backend",
    "HerdConfig.timestep": "--timestep",
    "HerdConfig.cone": "--cone",
    "HerdConfig.selection_candidates": "--selection-candidates",
    "HerdConfig.sweep_extend_steps": "--sweep-extend",
    "HerdConfig.selection_start_ramps": "--selection-start-ramps",
    "HerdConfig.score_frictions": "--score-frictions",
    "HerdConfig.score_start_ramps": "--score-start-ramps",
    "run_herd.executor": "--executor",
    "run_herd.workers": "--workers",
    "run_herd.address": "--address",
}
EXPERIMENT_FLAGS = {
    "ExperimentConfig.models/approaches": "--models/--approaches",
    "ExperimentConfig.models": "--models",
    "ExperimentConfig.approaches": "--approaches",
    "ExperimentConfig.runs": "--runs",
    "ExperimentConfig.generations": "--generations",
    "ExperimentConfig.population": "--population",
    "ExperimentConfig.cycles": "--cycles",
    "ExperimentConfig.sweep_steps": "--sweep-steps",
    "ExperimentConfig.sweep_extend_steps": "--sweep-extend",
    "ExperimentConfig.base_seed": "--seed",
    "ExperimentConfig.backend": "--backend",
    "ExperimentConfig.cone": "--cone",
    "ExperimentConfig.validation_cycles": "--validation-cycles",
    "ExperimentConfig.timestep": "--timestep",
    "ExperimentConfig.selection_candidates": "--selection-candidates",
    "ExperimentConfig.selection_start_ramps": "--selection-start-ramps",
    "ExperimentConfig.score_frictions": "--score-frictions",
    "ExperimentConfig.score_start_ramps": "--score-start-ramps",
    "run_experiment.runner": "--executor",
    "run_experiment.workers": "--workers",
    "run_experiment.address": "--address",
}
