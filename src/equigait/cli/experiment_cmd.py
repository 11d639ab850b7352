"""`equigait experiment ...`: the paper's experiments (Sections 6-7) with statistics and a report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from equigait.cli.checks import EXPERIMENT_FLAGS, flag_errors
from equigait.cli.options import (
    Backend,
    CalibrationDir,
    FitnessFile,
    OldSweepSteps,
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
    address_option,
    alias,
    cycles_option,
    executor_option,
    generations_option,
    parse_backend,
    parse_frictions,
    parse_start_ramps,
    parse_steps,
    population_option,
    seed_option,
    workers_option,
)
from equigait.errors import InputError

experiment_app = typer.Typer(
    help="Reproduce the paper's experiments: many resumable runs, figures, statistics, report.html.",
    no_args_is_help=True,
)

SCALE_HELP = (
    "quick: 3 runs, 6 generations x 12, 2 cycles (minutes on 2 cores); "
    "paper: 30 runs, Table 1's 50 generations x 75, 4 cycles (measured: about 80 core-hours for all five "
    "series, i.e. ~40 h on 2 cores, ~5 h on 16; see `equigait experiment estimate` and "
    "src/equigait/experiments/README.md). "
    "--runs/--generations/--population/--cycles override the scale."
)


def _design(
    scale: str,
    models: str,
    approaches: str,
    runs: int | None,
    generations: int | None,
    population: int | None,
    cycles: float | None,
    seed: int,
    sweep: str = "8x4",
    sweep_source: str = "--sweep",
    fitness: Path | None = None,
    backend: str = "mujoco",
    validation_cycles: float = 20.0,
    timestep: float = 0.001,
    selection_candidates: int = 24,
    selection_walk_checks: bool = True,
    calibration: Path | None = None,
    cone: str = "pyramidal",
    selection_start_ramps: str = "0.25,1",
    selection_start_same_walk: bool = True,
    score_frictions: str | None = None,
    score_start_ramps: str = "none",
    sweep_extend: int = 4,
) -> Any:
    from equigait.experiments.design import SCALES, SERIES, ExperimentConfig
    from equigait.experiments.models import parse_models
    from equigait.fitness.config_file import load_fitness

    if scale not in SCALES:
        raise InputError(f"expected one of {', '.join(SCALES)}, got {scale!r}", source="--scale")
    s = SCALES[scale]
    names = tuple(a.strip() for a in approaches.split(",") if a.strip())
    bad = [a for a in names if a not in SERIES]
    if not names or bad or len(set(names)) != len(names):
        raise InputError(
            f"expected distinct names among {', '.join(SERIES)}, got {approaches!r}", source="--approaches"
        )
    from equigait import limits
    from equigait.cli.checks import check_cycles

    if runs is not None:
        limits.check_count(runs, 1, limits.MAX_RUNS, field="--runs")
    if generations is not None:
        limits.check_count(generations, 1, limits.MAX_GENERATIONS, field="--generations")
    if population is not None:
        limits.check_count(population, 2, limits.MAX_POPULATION, field="--population")
    if cycles is not None:
        check_cycles(cycles)
    limits.check_range(validation_cycles, 2.0, limits.MAX_CYCLES, field="--validation-cycles")
    limits.check_timestep(timestep, field="--timestep")
    from equigait.optimise.calibration_data import checked_calibration_files

    # made on the experiment's cone, its base gait readable; recorded in the manifest only when
    # --calibration is given: without it each run picks up the user data folder's calibration or
    # the shipped one itself, as experiments always did
    files = checked_calibration_files(calibration, cone)
    steps = parse_steps(sweep, sweep_source)
    for n in steps:
        limits.check_count(n, 2, limits.MAX_SWEEP_STEPS, field=sweep_source)
    return ExperimentConfig(
        models=parse_models(models),
        approaches=names,
        runs=s.runs if runs is None else runs,
        generations=s.generations if generations is None else generations,
        population=s.population if population is None else population,
        cycles=s.cycles if cycles is None else cycles,
        base_seed=seed,
        sweep_steps=steps,
        sweep_extend_steps=sweep_extend,
        fitness=load_fitness(fitness) if fitness is not None else None,
        backend=parse_backend(backend),
        validation_cycles=validation_cycles,
        timestep=float(timestep),
        selection_candidates=selection_candidates,
        selection_walk_checks=selection_walk_checks,
        selection_start_ramps=parse_start_ramps(selection_start_ramps),
        selection_start_same_walk=selection_start_same_walk,
        score_frictions=parse_frictions(score_frictions),
        score_start_ramps=parse_start_ramps(score_start_ramps, "--score-start-ramps"),
        calibration=(str(files[0]), str(files[1])) if calibration is not None and files else None,
        cone=cone,
    )


Scale = Annotated[str, typer.Option("--scale", help=SCALE_HELP)]
Models = Annotated[
    str, typer.Option("--models", help="Models, comma-separated: I (540 d) and/or II (180 d).")
]
Approaches = Annotated[
    str,
    typer.Option(
        "--approaches",
        help="Series, comma-separated: sequential, parallel, hybrid, cmaes (sequential approach searched by "
        "CMA-ES), parallel_equal_time (parallel with twice the generations: sequential's budget).",
    ),
]
DEFAULT_APPROACHES = "sequential,parallel,hybrid,cmaes,parallel_equal_time"
# paper and estimate describe the same design (default: the --scale's)
GenerationsPerPhase = Annotated[int | None, generations_option("Generations per search phase.")]
PopulationSize = Annotated[int | None, population_option("Population size.")]
DesignCycles = Annotated[float | None, cycles_option("Gait cycles simulated per evaluation.")]


@experiment_app.command("paper")
def paper_cmd(
    out: Annotated[
        Path, typer.Option("--out", help="Experiment directory (rerun the same command to resume).")
    ] = Path("results/paper"),
    scale: Scale = "quick",
    runs: Annotated[int | None, typer.Option("--runs", help="Runs per (model, approach).")] = None,
    models: Models = "I,II",
    approaches: Approaches = DEFAULT_APPROACHES,
    generations: GenerationsPerPhase = None,
    population: PopulationSize = None,
    cycles: DesignCycles = None,
    sweep: Sweep = "8x4",
    sweep_extend: SweepExtend = 4,
    seed: Annotated[
        int, seed_option("Base seed; each run's seed derives from it, its model, approach and index.")
    ] = 1,
    executor: Annotated[
        str,
        executor_option(
            "inprocess (one run after another), local (one process per run, all cores), ray, or lockstep "
            "(the runs as threads here, advanced together: each round, the batches of every run of a horse "
            "simulated as one on all cores; --workers: runs at a time, default all)."
        ),
    ] = "local",
    workers: Annotated[
        int | None, workers_option("Parallel runs (default: the CPUs here; Ray: local CPUs).")
    ] = None,
    sweep_steps: OldSweepSteps = None,
    address: Annotated[
        str | None,
        address_option(
            "Ray cluster address (after `ray start --head`); the --out directory must be on storage every node shares."
        ),
    ] = None,
    fitness: FitnessFile = None,
    backend: Backend = "mujoco",
    validation_cycles: ValidationCycles = 20.0,
    selection_candidates: SelectionCandidates = 24,
    selection_walk_checks: SelectionWalkChecks = True,
    selection_start_ramps: SelectionStartRamps = "0.25,1",
    selection_start_same_walk: SelectionStartSameWalk = True,
    score_frictions: ScoreFrictions = None,
    score_start_ramps: ScoreStartRamps = "none",
    timestep: RunTimestep = 0.001,
    calibration: CalibrationDir = None,
    cone: RunCone = "pyramidal",
) -> None:
    """Run models x approaches x runs of the paper's experiment, then write all_generations.csv, the
    figures (Figs. 3-5 and a series comparison), summary.json and a self-contained report.html.

    Killed at any moment, the same command continues: finished runs are kept, unfinished ones resume
    from their last generation. Another configuration on the same --out is refused."""
    from rich.console import Console

    from equigait.experiments.runner import run_experiment

    old = alias(None, sweep_steps, new_name="--sweep", old_name="--sweep-steps")
    sweep_text, source = (sweep, "--sweep") if old is None else (old, "--sweep-steps")
    with flag_errors(EXPERIMENT_FLAGS):
        cfg = _design(
            scale, models, approaches, runs, generations, population, cycles, seed, sweep_text, source,
            fitness=fitness, backend=backend, validation_cycles=validation_cycles, timestep=timestep,
            selection_candidates=selection_candidates,
            selection_walk_checks=selection_walk_checks, calibration=calibration, cone=cone,
            selection_start_ramps=selection_start_ramps, selection_start_same_walk=selection_start_same_walk,
            score_frictions=score_frictions, score_start_ramps=score_start_ramps, sweep_extend=sweep_extend,
        )  # fmt: skip
    console = Console(stderr=True)

    def done(spec: Any, result: dict[str, Any], k: int, n: int) -> None:
        console.print(
            f"[{k}/{n}] {spec.run_id}: best {result['best_fitness']:.4g}, gait fitness "
            f"{result['gait_fitness']:.4g}, {result['evaluations']} evaluations"
        )

    from equigait.cli.checks import check_workers

    check_workers(workers)
    with flag_errors(EXPERIMENT_FLAGS):
        summary = run_experiment(cfg, out, runner=executor, workers=workers, address=address, on_done=done)
    _print_claims(console, summary, out)
    if summary["failed_runs"]:
        for f in summary["failed_runs"]:
            console.print(f"run {f['run_id']} failed: {f['error']}")
        console.print(
            f"{len(summary['failed_runs'])} run(s) failed (tracebacks in {out / 'failures.log'}); "
            "the report covers the finished runs; rerun the same command to retry them"
        )
        raise typer.Exit(1)


@experiment_app.command("report")
def report_cmd(
    out: Annotated[Path, typer.Option("--out", help="Experiment directory.")] = Path("results/paper"),
) -> None:
    """Rewrite all_generations.csv, the figures, summary.json and report.html from the finished runs."""
    from rich.console import Console

    from equigait.experiments.report import write_outputs

    _print_claims(Console(stderr=True), write_outputs(out), out)


@experiment_app.command("estimate")
def estimate_cmd(
    scale: Scale = "paper",
    runs: Annotated[int | None, typer.Option("--runs", help="Runs per (model, approach).")] = None,
    models: Models = "I,II",
    approaches: Approaches = DEFAULT_APPROACHES,
    generations: GenerationsPerPhase = None,
    population: PopulationSize = None,
    cycles: DesignCycles = None,
    cores: Annotated[
        int | None, typer.Option("--cores", help="Cores to spread the runs over (default: here).")
    ] = None,
    timestep: RunTimestep = 0.001,
    calibration: CalibrationDir = None,
    cone: RunCone = "pyramidal",
    score_frictions: ScoreFrictions = None,
    score_start_ramps: ScoreStartRamps = "none",
) -> None:
    """Time one generation per model and search mode here and extrapolate the design's wall time."""
    import json

    from equigait.experiments.estimate import estimate
    from equigait.experiments.runner import available_cpus

    with flag_errors(EXPERIMENT_FLAGS):
        cfg = _design(
            scale, models, approaches, runs, generations, population, cycles, 1, timestep=timestep,
            calibration=calibration, cone=cone, score_frictions=score_frictions,
            score_start_ramps=score_start_ramps,
        )  # fmt: skip
    if cores is not None and cores < 1:
        raise InputError(f"expected a whole number >= 1, got {cores}", source="--cores")
    typer.echo(json.dumps(estimate(cfg, cores or available_cpus()), indent=2))


def _print_claims(console: Any, summary: dict[str, Any], out: Path) -> None:
    from rich.table import Table

    t = Table("claim", "verdict")
    for c in summary["claims"]:
        kind = c.get("kind", "finding")
        t.add_row(
            c["id"] + ("" if kind == "finding" else f" ({kind})"),
            {True: "held", False: "not held", None: "not testable"}[c["held"]],
        )
    console.print(t)
    console.print(f"{summary['runs_finished']}/{summary['runs_total']} runs; report in {out / 'report.html'}")


def register(app: typer.Typer) -> None:
    app.add_typer(experiment_app, name="experiment")
