"""`equigait demo`: the whole job on the shipped data, for a newcomer, in a few minutes.

A yearling (365 d) on the shipped base model and growth curves: the sequential pipeline (s-d search,
then gait search) with a small budget, the result table, the walk exported as glTF, BVH, CSV and an
MP4 when offscreen rendering works, a one-horse herd.json, and how to look at it. It is a herd of
one (`equigait.herd`), so it resumes like one: rerun the same command to continue.

Default budget: 15 generations of 30, 4 cycles per evaluation (about 800 simulations). Measured on
the project's 2-core machine while it was shared with other jobs (load ~5): 113 s of search,
about 2 min in all; the walk it found stays upright over the 10-cycle check.
"""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer

from equigait.cli.options import (
    Age,
    Cycles,
    OldBudget,
    SelectionCandidates,
    Sweep,
    ValidationCycles,
    generations_option,
    parse_age,
    population_option,
)

DEMO_BUDGET = (15, 30)
DEMO_SEED = 1
VIEW_PORT = 8000


def demo_command(
    out: Annotated[Path, typer.Option("--out", help="Demo folder (created; rerun to resume).")] = Path(
        "equigait-demo"
    ),
    age: Age = "365",
    generations: Annotated[
        int | None, generations_option(f"Generations of each search (default {DEMO_BUDGET[0]}).")
    ] = None,
    population: Annotated[
        int | None, population_option(f"Population of each search (default {DEMO_BUDGET[1]}).")
    ] = None,
    cycles: Cycles = 4.0,
    validation_cycles: ValidationCycles = 10.0,
    selection_candidates: SelectionCandidates = 24,
    sweep: Sweep = "8x4",
    old_budget: OldBudget = None,
) -> None:
    """Optimise and export a yearling on the shipped data, then print how to look at it."""
    from rich.console import Console

    from equigait.cli.checks import HERD_FLAGS, check_age, flag_errors
    from equigait.cli.herd_cmd import budget_text, herd_config
    from equigait.cli.optimise_cmd import RichProgress, print_result
    from equigait.herd import run_herd
    from equigait.herd.horse_job import HORSES_DIR

    budget = budget_text(generations, population, old_budget, default=DEMO_BUDGET)
    age_days = check_age(parse_age(age))  # demo has --age, not a herd's --ages range
    flags = {**HERD_FLAGS, "HerdConfig.ages": "--age"}
    with flag_errors(flags):
        cfg = herd_config(
            count=1,
            ages=f"{age_days!r}",
            breed=None,
            variation=None,
            seed=DEMO_SEED,
            budget=budget,
            cycles=cycles,
            validation_cycles=validation_cycles,
            selection_candidates=selection_candidates,
            sweep=sweep,
            formats="glb,bvh,csv,mp4",
        )
    cfg = replace(cfg, variation={})  # one horse of the shipped build: no conformation variation
    horse = cfg.horses()[0]
    spec = cfg.optimise_config(horse).horse.spec()
    console = Console(stderr=True)
    console.print(
        f"[bold]equigait demo[/]: a {age_days:g}-day horse ({spec.mass_kg:.0f} kg, hip height {spec.hip_height_m:.2f} m); "
        f"searching spring-dampers, then a gait (budget {budget}, {cycles:g} cycles per evaluation)"
    )
    with RichProgress() as bars, flag_errors(flags):
        manifest = run_herd(cfg, out, progress=bars)
    entry = manifest["horses"][0]
    run_dir = out / HORSES_DIR / horse.id
    print_result(console, json.loads((run_dir / "result.json").read_text()), run_dir)

    typer.echo("")
    typer.echo(
        f"Exported {entry['id']} ({entry['speed_mps']:.2f} m/s, loop-closure error "
        f"{entry['loop_closure_error']:.3g}):"
    )
    for fmt, rel in entry["files"].items():
        typer.echo(f"  {fmt:4} {out / rel}")
    skipped = entry.get("skipped", {})
    if "mp4" in skipped:
        typer.echo(f"  mp4  skipped: {skipped['mp4']}")
        gl = os.environ.get("MUJOCO_GL")
        backend = f"MUJOCO_GL={gl} was set; " if gl else ""
        typer.echo(
            f"       ({backend}headless video needs MUJOCO_GL=egl (libegl1) or MUJOCO_GL=osmesa (libosmesa6); "
            f"then `equigait render {run_dir}`)"
        )
    typer.echo("")
    typer.echo("Look at it in a browser:")
    typer.echo(f"  equigait view {out} --port {VIEW_PORT}")
    typer.echo(f"  then open http://127.0.0.1:{VIEW_PORT}/")
    if "mp4" in entry["files"]:
        typer.echo(f"Watch the video: {out / entry['files']['mp4']}")


def register(app: typer.Typer) -> None:
    app.command("demo")(demo_command)
