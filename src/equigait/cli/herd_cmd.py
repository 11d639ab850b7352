"""`equigait herd`: a herd of distinct horses, each optimised and exported; herd.json for the viewer."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from equigait.cli.options import (
    Address,
    Backend,
    CalibrationDir,
    Cycles,
    Executor,
    FitnessFile,
    Growth,
    OldBreed,
    OldBudget,
    RunCone,
    RunTimestep,
    ScoreFrictions,
    ScoreStartRamps,
    SelectionCandidates,
    SelectionStartRamps,
    SelectionStartSameWalk,
    SelectionWalkChecks,
    Sweep,
    SweepExtend,
    ValidationCycles,
    Workers,
    alias,
    generations_option,
    parse_backend,
    parse_frictions,
    parse_start_ramps,
    parse_steps,
    population_option,
    seed_option,
)
from equigait.errors import InputError

QUICK = (8, 20)  # the default search per horse (equigait.herd.budget "quick")


def budget_text(
    generations: int | None, population: int | None, budget: str | None, *, default: tuple[int, int]
) -> str:
    """The herd's budget (GENxPOP) from --generations/--population, or the old --budget spelling."""
    if budget is not None:
        if generations is not None or population is not None:
            raise InputError(
                "is the old spelling of --generations/--population: give one of them", source="--budget"
            )
        return budget
    for name, value in (("--generations", generations), ("--population", population)):
        if value is not None and value < (1 if name == "--generations" else 2):
            raise InputError(f"must be >= {1 if name == '--generations' else 2}, got {value}", source=name)
    return f"{generations or default[0]}x{population or default[1]}"


def herd_config(
    *,
    count: int,
    ages: str | None,
    breed: Path | None,
    variation: Path | None,
    seed: int,
    budget: str,
    cycles: float,
    validation_cycles: float,
    sweep: str,
    formats: str,
    calibration: Path | None = None,
    fitness: Path | None = None,
    backend: str = "mujoco",
    timestep: float = 0.001,
    selection_candidates: int = 24,
    selection_walk_checks: bool = True,
    selection_start_ramps: str = "0.25,1",
    selection_start_same_walk: bool = True,
    score_frictions: str | None = None,
    score_start_ramps: str = "none",
    cone: str = "pyramidal",
    sweep_extend: int = 4,
):  # type: ignore[no-untyped-def]
    """The HerdConfig of the command's options (every check before any simulation)."""
    from equigait.anatomy import load_growth
    from equigait.export.bundle import parse_formats
    from equigait.fitness.config_file import load_fitness
    from equigait.herd import HerdConfig, load_variation, parse_ages
    from equigait.optimise.calibration_data import checked_calibration_files

    if count < 1:
        raise InputError(f"expected a whole number of horses >= 1, got {count}", source="--count")
    growth = load_growth(breed)
    files = checked_calibration_files(calibration, cone)  # made on the herd's cone, its gait readable
    return HerdConfig(
        count=count,
        ages=parse_ages(ages, growth.youngest_age_days),
        variation=load_variation(variation),
        seed=seed,
        budget=budget,
        cycles=cycles,
        validation_cycles=validation_cycles,
        selection_candidates=selection_candidates,
        selection_walk_checks=selection_walk_checks,
        selection_start_ramps=parse_start_ramps(selection_start_ramps),
        selection_start_same_walk=selection_start_same_walk,
        sweep=parse_steps(sweep),
        sweep_extend_steps=sweep_extend,
        formats=parse_formats(formats),
        breed_file=str(breed.resolve()) if breed else None,
        calibration=(str(files[0]), str(files[1])) if files else None,
        fitness=load_fitness(fitness) if fitness is not None else None,
        backend=parse_backend(backend),
        timestep=float(timestep),
        score_frictions=parse_frictions(score_frictions),
        score_start_ramps=parse_start_ramps(score_start_ramps, "--score-start-ramps"),
        cone=cone,
    )


def _report(entry: dict[str, Any], done: int, count: int) -> None:
    cot = entry.get("cost_of_transport")
    typer.echo(
        f"[{done}/{count}] {entry['id']}: {entry['age_days']:g} d, {entry['mass_kg']:.0f} kg, "
        f"{entry['mean_speed_mps']:.2f} m/s, CoT {'-' if cot is None else f'{cot:.3f}'}, "
        f"{'FELL' if entry['fallen'] else 'upright'}",
        err=True,
    )


def herd_command(
    out: Annotated[
        Path, typer.Option("--out", help="Herd folder (created; rerun the same command to resume).")
    ] = Path("herd"),
    count: Annotated[int, typer.Option("--count", help="Number of horses.")] = 12,
    ages: Annotated[
        str | None,
        typer.Option(
            "--ages",
            help="Age range LOW:HIGH in days, drawn uniform in log-age (default 120:2000, from the youngest supported age up).",
        ),
    ] = None,
    growth: Growth = None,
    variation: Annotated[
        Path | None,
        typer.Option(
            "--variation",
            help="Conformation variation TOML: per dimension (mass, height, length, girth, width) a standard "
            "deviation of the factor, or a low-high range as a TOML list (default: sd 0.03-0.05).",
        ),
    ] = None,
    seed: Annotated[int, seed_option("Herd seed: draws the horses and their own seeds.")] = 7,
    generations: Annotated[
        int | None, generations_option("Generations of each search (default 8; Table 1: 50).")
    ] = None,
    population: Annotated[
        int | None, population_option("Population of each search (default 20; Table 1: 75).")
    ] = None,
    cycles: Cycles = 4.0,
    validation_cycles: ValidationCycles = 20.0,
    selection_candidates: SelectionCandidates = 24,
    selection_walk_checks: SelectionWalkChecks = True,
    selection_start_ramps: SelectionStartRamps = "0.25,1",
    selection_start_same_walk: SelectionStartSameWalk = True,
    sweep: Sweep = "8x4",
    sweep_extend: SweepExtend = 4,
    executor: Executor = "inprocess",
    workers: Workers = None,
    address: Address = None,
    formats: Annotated[
        str,
        typer.Option(
            "--formats",
            help="Comma list of glb, usd, bvh, csv, mp4 (usd also writes herd.usda, referencing every horse).",
        ),
    ] = "glb,bvh,csv",
    calibration: CalibrationDir = None,
    fitness: FitnessFile = None,
    backend: Backend = "mujoco",
    timestep: RunTimestep = 0.001,
    score_frictions: ScoreFrictions = None,
    score_start_ramps: ScoreStartRamps = "none",
    cone: RunCone = "pyramidal",
    breed: OldBreed = None,
    budget: OldBudget = None,
) -> None:
    """Optimise a herd of distinct horses of different ages and builds, export each, write herd.json."""
    from equigait.cli.checks import HERD_FLAGS, flag_errors
    from equigait.herd import run_herd

    with flag_errors(HERD_FLAGS):
        cfg = herd_config(
            count=count,
            ages=ages,
            breed=alias(growth, breed, new_name="--growth", old_name="--breed"),
            variation=variation,
            seed=seed,
            budget=budget_text(generations, population, budget, default=QUICK),
            cycles=cycles,
            validation_cycles=validation_cycles,
            selection_candidates=selection_candidates,
            selection_walk_checks=selection_walk_checks,
            selection_start_ramps=selection_start_ramps,
            selection_start_same_walk=selection_start_same_walk,
            sweep=sweep,
            formats=formats,
            calibration=calibration,
            fitness=fitness,
            backend=backend,
            timestep=timestep,
            score_frictions=score_frictions,
            score_start_ramps=score_start_ramps,
            cone=cone,
            sweep_extend=sweep_extend,
        )
    from equigait.cli.checks import check_run_files, check_workers
    from equigait.herd.horse_job import HORSES_DIR

    check_workers(workers)
    check_run_files(out / HORSES_DIR)  # the horses' run folders a resume reads back
    with flag_errors(HERD_FLAGS):
        manifest = run_herd(cfg, out, executor=executor, workers=workers, address=address, on_horse=_report)
    stages = "herd.json, herd.usda" if "usd" in cfg.formats and manifest["done"] else "herd.json"
    typer.echo(f"herd of {manifest['done']} horses in {out}: {stages}; look at it with `equigait view {out}`")
    for line in crab_warnings(manifest["horses"]):
        typer.echo(line, err=True)
    if manifest["failed_horses"]:
        for f in manifest["failed_horses"]:
            typer.echo(f"{f['id']} failed: {f['error']}", err=True)
        typer.echo("the herd is incomplete: rerun the same command to retry the failed horses", err=True)
        raise typer.Exit(1)


def crab_warnings(horses: list[dict]) -> list[str]:  # type: ignore[type-arg]
    """One line per exported horse whose trunk faces more than the walk checks' crab limit off the
    way it walks: the simulated walk steps sideways, which no export rotation can honestly remove."""
    from equigait.fitness.walk_checks import LIMITS

    limit = LIMITS["crab_deg"]
    out = []
    for h in horses:
        err = h.get("trunk_heading_error_deg")
        if isinstance(err, int | float) and abs(err) > limit:
            out.append(
                f"warning: {h['id']}: its trunk faces {err:+.1f} deg off its travel (the walk crabs; "
                f"credible walks keep it within {limit:g} deg): rerun it with a larger --budget"
            )
    return out


def register(app: typer.Typer) -> None:
    app.command("herd")(herd_command)
