"""`equigait optimise`: the paper's Fig. 2 pipeline for one horse, with progress bars; resumable."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from equigait import limits
from equigait.cli.checks import (
    AGE_FLAGS,
    check_age,
    check_cycles,
    check_run_files,
    check_workers,
    flag_errors,
    writable_dir,
)
from equigait.cli.model_cmd import parse_conformation
from equigait.cli.options import (
    Address,
    Age,
    Backend,
    CalibrationDir,
    Cycles,
    Executor,
    FitnessFile,
    Generations,
    Growth,
    Params,
    Population,
    RunCone,
    RunTimestep,
    ScoreFrictions,
    ScoreStartRamps,
    Seed,
    SelectionCandidates,
    SelectionStartRamps,
    SelectionStartSameWalk,
    SelectionWalkChecks,
    SimCycles,
    Sweep,
    SweepExtend,
    ValidationCycles,
    Workers,
    parse_age,
    parse_backend,
    parse_frictions,
    parse_start_ramps,
    parse_steps,
)
from equigait.errors import InputError
from equigait.limits import check_count


def load_run_params(params: Path | None, generations: int | None, population: int | None):  # type: ignore[no-untyped-def]
    from equigait.ge import load_params
    from equigait.optimise.calibration_data import data_path

    p = load_params(params or data_path("table1.toml"))
    if generations is not None:
        check_count(generations, 1, limits.MAX_GENERATIONS, field="--generations")
        p = replace(p, generations=generations)
    if population is not None:
        check_count(population, 2, limits.MAX_POPULATION, field="--population")
        p = replace(p, population_size=population, elite_size=min(p.elite_size, population - 1))
    return p


def calibration_fields(directory: Path | None, cone: str) -> dict[str, Any]:
    """OptimiseConfig's base_range_file / base_gait_file ({}: shipped), made on the run's cone, its base gait readable (checked)."""
    from equigait.optimise.calibration_data import checked_calibration_files

    files = checked_calibration_files(directory, cone)
    return {} if files is None else {"base_range_file": str(files[0]), "base_gait_file": str(files[1])}


class RichProgress:
    """One bar per phase: generation, best and mean fitness, evaluations per second, ETA."""

    def __init__(self) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.bars = Progress(
            TextColumn("[bold]{task.description:<9}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn(
                "best {task.fields[best]:.4g}  mean {task.fields[mean]:.4g}  {task.fields[rate]:.1f} eval/s"
            ),
            TimeRemainingColumn(),
        )
        self.tasks: dict[str, Any] = {}

    def __enter__(self) -> RichProgress:
        self.bars.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.bars.stop()

    def __call__(self, p) -> None:  # type: ignore[no-untyped-def]
        key = f"{p.phase_index}_{p.phase}"
        if key not in self.tasks:
            self.tasks[key] = self.bars.add_task(
                p.phase, total=p.generations + 1, best=p.best, mean=p.mean, rate=0.0
            )
        self.bars.update(
            self.tasks[key], completed=p.generation + 1, best=p.best, mean=p.mean, rate=p.evaluations_per_s
        )


def optimise_command(
    age: Age,
    out: Annotated[
        Path, typer.Option("--out", help="Run directory (created; rerun the same command to resume).")
    ],
    approach: Annotated[
        str, typer.Option("--approach", help="sequential (s-d then gait), parallel (both at once) or hybrid.")
    ] = "sequential",
    optimiser: Annotated[
        str, typer.Option("--optimiser", help="ge (Grammatical Evolution) or cmaes (baseline).")
    ] = "ge",
    params: Params = None,
    seed: Seed = 1,
    generations: Generations = None,
    population: Population = None,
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
    conformation: Annotated[
        str | None, typer.Option("--conformation", help="Scale factors, e.g. 'height=1.05,mass=0.95'.")
    ] = None,
    growth: Growth = None,
    calibration: CalibrationDir = None,
    fitness: FitnessFile = None,
    backend: Backend = "mujoco",
    score_frictions: ScoreFrictions = None,
    score_start_ramps: ScoreStartRamps = "none",
    timestep: RunTimestep = 0.001,
    cone: RunCone = "pyramidal",
) -> None:
    """Find spring-damper constants and a gait that walk a horse of this age (paper Fig. 2)."""
    from rich.console import Console

    from equigait.fitness.config_file import load_fitness
    from equigait.herd.deliver import prepare_run
    from equigait.optimise.config import OptimiseConfig
    from equigait.optimise.pipeline import Pipeline
    from equigait.optimise.search import open_executor

    check_cycles(cycles, timestep=timestep)
    # the delivery records the last whole validation cycle after the start-up one (herd/deliver.py)
    limits.check_range(validation_cycles, 2.0, limits.MAX_CYCLES, field="--validation-cycles")
    backend = parse_backend(backend)
    k_steps, b_steps = parse_steps(sweep)
    weights = load_fitness(fitness)
    cfg = OptimiseConfig(
        age_days=check_age(parse_age(age)),
        gait_fitness=weights.gait,
        sd_fitness=weights.sd,
        params=load_run_params(params, generations, population),
        approach=approach,
        optimiser=optimiser,
        seed=seed,
        cycles=cycles,
        validation_cycles=validation_cycles,
        selection_candidates=selection_candidates,
        selection_walk_checks=selection_walk_checks,
        selection_start_ramps=parse_start_ramps(selection_start_ramps),
        selection_start_same_walk=selection_start_same_walk,
        sweep_k_steps=k_steps,
        sweep_b_steps=b_steps,
        sweep_extend_steps=sweep_extend,
        conformation=tuple(sorted(parse_conformation(conformation).items())),
        breed_file=str(growth) if growth else None,
        backend=backend,
        score_frictions=parse_frictions(score_frictions),
        score_start_ramps=parse_start_ramps(score_start_ramps, "--score-start-ramps"),
        timestep=float(timestep),
        cone=cone,
        **calibration_fields(calibration, cone),
    )
    with flag_errors(AGE_FLAGS):
        cfg.horse.spec()  # a horse too young for the growth file is named before anything is written
    writable_dir(out)
    check_run_files(out)  # a resume reads them back: a damaged one is named now, not a traceback later
    check_workers(workers)
    with flag_errors({"workers": "--workers", "address": "--address"}):
        ex, nthread = open_executor(executor, workers=workers, address=address)
    console = Console(stderr=True)
    try:
        with RichProgress() as bars:
            pipe = Pipeline(cfg, out, executor=ex, nthread=nthread, progress=bars)
            result = pipe.run()
            prepare_run(out)  # model.xml + motion.npz, so `equigait export/render` read the run dir
    finally:
        if ex is not None:
            ex.close()
    print_result(console, result, out)


def _num(x: float | None) -> str:
    """A figure of result.json, '-' where it is None (not measured: a fallen walk has no cost of transport)."""
    return "-" if x is None else f"{x:.3f}"


def print_result(console, result: dict, out: Path) -> None:  # type: ignore[no-untyped-def]
    from rich.table import Table

    from equigait.optimise.config import LEGACY_TIMESTEP_S

    m, v = result["metrics"], result["validation"]
    t = Table("", "optimised run", f"{result['validation_cycles']:g}-cycle check", "Froude target")
    target = result["froude_target"]
    t.add_row("speed (m/s)", f"{m['speed_mps']:.2f}", f"{v['speed_mps']:.2f}", f"{target['speed_mps']:.2f}")
    t.add_row(
        "duty factor", f"{m['duty_factor']:.2f}", f"{v['duty_factor']:.2f}", f"{target['duty_factor']:.2f}"
    )
    t.add_row(
        "relative stride",
        f"{m['relative_stride_length']:.2f}",
        f"{v['relative_stride_length']:.2f}",
        f"{target['relative_stride_length']:.2f}",
    )
    t.add_row("footfall", ",".join(m["footfall_order"]), ",".join(v["footfall_order"]), "LH,LF,RH,RF")
    t.add_row("cost of transport", _num(m["cost_of_transport"]), _num(v["cost_of_transport"]), "")
    t.add_row("fallen", str(m["fallen"]), str(v["fallen"]), "False")
    console.print(t)
    console.print(
        f"best fitness {result['best_fitness']:.4g} (gait fitness {result['gait_fitness']:.4g}; "
        f"unoptimised base gait {result['base_gait_fitness']:.4g}); {result['evaluations']} evaluations, "
        f"{result['cache_hits']} saved by the cache, {result['wall_s']:.0f} s"
    )
    console.print(
        f"results in {out}: best_gait.toml, best_sd.toml, result.json, stats.csv, fitness.png, grammars/, "
        "model.xml + motion.npz"
    )
    engine = "" if result.get("backend", "mujoco") == "mujoco" else f" --backend {result['backend']}"
    engine += f" --timestep {result.get('timestep', LEGACY_TIMESTEP_S):g}"  # the run's own, and its cone:
    engine += f" --cone {result['cone']}" if result.get("cone", "pyramidal") != "pyramidal" else ""
    console.print(
        f"play it: equigait simulate --age {result['age_days']:g} --gait {out / 'best_gait.toml'} "
        f"--sd {out / 'best_sd.toml'}{engine}; deliver it: equigait export {out}, equigait render {out} --out walk.mp4"
    )


def play_command(
    run: Annotated[Path, typer.Argument(help="A run directory of `equigait optimise`.")],
    phenotype: Annotated[
        Path, typer.Argument(help="A phenotype text file (e.g. an edited best_phenotype.txt).")
    ],
    cycles: SimCycles = 10.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the metrics as JSON.")] = False,
) -> None:
    """Check a hand-written phenotype against the run's grammar bounds, then simulate it on the run's horse."""
    from equigait.cli.simulate_cmd import print_metrics
    from equigait.optimise.pipeline import Pipeline
    from equigait.optimise.rundir import RunDir

    check_cycles(cycles)
    check_run_files(run)
    cfg = RunDir(run).config()
    parse_backend(cfg.backend)  # a run made on MJX plays on MJX: one line if the extra is missing here
    try:
        text = phenotype.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", source=str(phenotype)) from None
    except UnicodeDecodeError as exc:
        raise InputError(
            f"phenotype file is not UTF-8 text (byte {exc.start})", source=str(phenotype)
        ) from None
    pipe = Pipeline(cfg, run)
    cand = pipe.load_phenotype(text, source=str(phenotype))
    from dataclasses import replace as _replace

    ev = pipe.evaluator("combined", cand.gait, cand.k, cand.b, sim=_replace(pipe.sim, cycles=cycles))
    metrics = ev.simulate([cand]).metrics
    print_metrics(metrics.candidate(0), as_json=as_json, title=f"{phenotype.name} on the horse of {run}")


def register(app: typer.Typer) -> None:
    app.command("optimise")(optimise_command)
    app.command("play")(play_command)
