"""`equigait calibrate`: the adult base model's s-d base range and base gait (paper Fig. 2); resumable."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equigait import limits
from equigait.cli.checks import check_cycles, check_run_files, check_workers, flag_errors, writable_dir
from equigait.cli.optimise_cmd import RichProgress, load_run_params
from equigait.cli.options import (
    Address,
    Cycles,
    Executor,
    FitnessFile,
    Generations,
    Params,
    Population,
    RunCone,
    RunTimestep,
    ScoreFrictions,
    ScoreStartRamps,
    Seed,
    SelectionCandidates,
    SelectionStartSameWalk,
    SelectionWalkChecks,
    ValidationCycles,
    Workers,
    parse_frictions,
    parse_start_ramps,
)
from equigait.errors import InputError
from equigait.limits import check_count


def calibrate_command(
    out: Annotated[Path, typer.Option("--out", help="Calibration run directory (resumable).")] = Path(
        "runs/calibration"
    ),
    rounds: Annotated[
        int,
        typer.Option(
            "--rounds",
            help="Successive GE gait runs, each re-centred; 0: sweep only, the base gait is the --start-gait "
            "unchanged (e.g. a gait changed by hand, given its own range).",
        ),
    ] = 3,
    params: Params = None,
    generations: Generations = None,
    population: Population = None,
    seed: Seed = 1,
    cycles: Cycles = 6.0,
    validation_cycles: ValidationCycles = 20.0,
    selection_candidates: SelectionCandidates = 24,
    selection_walk_checks: SelectionWalkChecks = True,
    selection_start_same_walk: SelectionStartSameWalk = True,
    write_data: Annotated[
        bool,
        typer.Option(
            "--write-data",
            help="Also write sd_base_range.toml and base_gait.toml to the user data folder ($EQUIGAIT_DATA_DIR, "
            "default ~/.local/share/equigait), where `optimise` picks them up instead of the shipped ones.",
        ),
    ] = False,
    executor: Executor = "inprocess",
    workers: Workers = None,
    address: Address = None,
    timestep: RunTimestep = 0.001,
    cone: RunCone = "pyramidal",
    start_gait: Annotated[
        Path | None,
        typer.Option(
            "--start-gait",
            help="Gait TOML the first round starts from (default: the gait the s-d sweep plays, the reconstructed "
            "walk seed unless --sweep-gait is given); e.g. a base_gait.toml, to go on from an earlier calibration.",
        ),
    ] = None,
    sweep_gait: Annotated[
        Path | None,
        typer.Option(
            "--sweep-gait",
            help="Gait TOML the s-d range sweep plays (default: the reconstructed walk seed); the base range "
            "is where the adult walks with this gait, so give the gait the searches will start from (e.g. the "
            "--start-gait) when it walks at gains the seed walk does not.",
        ),
    ] = None,
    fitness: FitnessFile = None,
    score_frictions: ScoreFrictions = None,
    score_start_ramps: ScoreStartRamps = "none",
) -> None:
    """Calibrate the adult base model: the s-d base range and the base-model gait (paper Fig. 2)."""
    from rich.console import Console

    from equigait.fitness.config_file import load_fitness
    from equigait.gait.io import load_gait
    from equigait.optimise.calibrate import calibrate, write_calibration
    from equigait.optimise.calibration_data import user_data_dir
    from equigait.optimise.search import open_executor

    p = load_run_params(params, generations, population)
    check_count(rounds, 0, limits.MAX_ROUNDS, field="--rounds")
    check_cycles(cycles, timestep=timestep)
    limits.check_range(validation_cycles, 2.0, limits.MAX_CYCLES, field="--validation-cycles")
    limits.check_count(
        selection_candidates, 1, limits.MAX_SELECTION_CANDIDATES, field="--selection-candidates"
    )
    writable_dir(out)
    check_run_files(out)
    check_workers(workers)
    start = load_gait(start_gait) if start_gait is not None else None
    swept = load_gait(sweep_gait) if sweep_gait is not None else None
    weights = load_fitness(fitness)
    frictions = parse_frictions(score_frictions)
    starts = parse_start_ramps(score_start_ramps, "--score-start-ramps")
    with flag_errors({"workers": "--workers", "address": "--address"}):
        ex, nthread = open_executor(executor, workers=workers, address=address)
    try:
        with RichProgress() as bars:
            c = calibrate(
                out,
                p,
                rounds=rounds,
                seed=seed,
                cycles=cycles,
                executor=ex,
                nthread=nthread,
                progress=bars,
                timestep=float(timestep),
                cone=cone,
                start_gait=start,
                seed_walk=swept,
                validation_cycles=float(validation_cycles),
                selection_candidates=selection_candidates,
                selection_walk_checks=selection_walk_checks,
                selection_start_same_walk=selection_start_same_walk,
                gait_fitness=weights.gait,
                sd_fitness=weights.sd,
                score_frictions=frictions,
                score_start_ramps=starts,
            )
    finally:
        if ex is not None:
            ex.close()
    console = Console(stderr=True)
    command = f"equigait calibrate --rounds {rounds} --seed {seed} --cycles {cycles:g} --write-data"
    command += f" --timestep {timestep:g}" + (f" --cone {cone}" if cone != "pyramidal" else "")
    if validation_cycles != 20.0:
        command += f" --validation-cycles {validation_cycles:g}"
    if selection_candidates != 24:
        command += f" --selection-candidates {selection_candidates}"
    if not selection_walk_checks:
        command += " --no-selection-walk-checks"
    if not selection_start_same_walk:
        command += " --no-selection-start-same-walk"
    if start_gait is not None:
        command += f" --start-gait {start_gait}"
    if sweep_gait is not None:
        command += f" --sweep-gait {sweep_gait}"
    if fitness is not None:
        command += f" --fitness {fitness}"
    if frictions:
        command += " --score-frictions " + ",".join(f"{mu:g}" for mu in frictions)
    if starts:
        command += " --score-start-ramps " + ",".join(f"{r:g}" for r in starts)
    paths = list(write_calibration(c, out, command=command))
    if write_data:
        try:
            paths += list(write_calibration(c, user_data_dir(), command=command))
        except OSError as exc:
            raise InputError(
                f"cannot write the calibration ({exc.strerror}); set $EQUIGAIT_DATA_DIR to a writable folder",
                source=str(user_data_dir()),
            ) from None
    console.print(
        f"base range: k x{c.base_range.k_multiplier[0]:.3g}-{c.base_range.k_multiplier[1]:.3g}, "
        f"b x{c.base_range.b_multiplier[0]:.3g}-{c.base_range.b_multiplier[1]:.3g} of the adult's default gains; "
        f"base gait fitness {c.best_fitness:.4g}"
    )
    console.print("written: " + ", ".join(str(x) for x in paths))


def register(app: typer.Typer) -> None:
    app.command("calibrate")(calibrate_command)
