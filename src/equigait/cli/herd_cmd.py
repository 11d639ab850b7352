"""`equigait herd`: a herd of distinct horses, each optimised and exported; herd.json for the viewer."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from equigait.errors import InputError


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
):  # type: ignore[no-untyped-def]
    """The HerdConfig of the command's options (every check before any simulation)."""
    from equigait.anatomy import load_growth
    from equigait.export.bundle import parse_formats
    from equigait.herd import HerdConfig, load_variation, parse_ages
    from equigait.herd.budget import parse_steps
    from equigait.optimise.calibration_data import calibration_files

    if count < 1:
        raise InputError(f"expected a whole number of horses >= 1, got {count}", source="--count")
    growth = load_growth(breed)
    return HerdConfig(
        count=count,
        ages=parse_ages(ages, growth.youngest_age_days),
        variation=load_variation(variation),
        seed=seed,
        budget=budget,
        cycles=cycles,
        validation_cycles=validation_cycles,
        sweep=parse_steps(sweep, "--sweep"),
        formats=parse_formats(formats),
        breed_file=str(breed.resolve()) if breed else None,
        calibration=(str(files[0]), str(files[1])) if (files := calibration_files(calibration)) else None,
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
    breed: Annotated[Path | None, typer.Option("--breed", help="Growth-curve TOML of another breed.")] = None,
    variation: Annotated[
        Path | None,
        typer.Option(
            "--variation",
            help="Conformation variation TOML: per dimension (mass, height, length, girth, width) a standard "
            "deviation of the factor, or a low-high range as a TOML list (default: sd 0.03-0.05).",
        ),
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Herd seed: draws the horses and their own seeds.")] = 7,
    budget: Annotated[
        str,
        typer.Option(
            "--budget", help="Search per horse: quick (8x20), table1 (50x75) or GENxPOP, e.g. 10x20."
        ),
    ] = "quick",
    cycles: Annotated[float, typer.Option("--cycles", help="Gait cycles simulated per evaluation.")] = 4.0,
    validation_cycles: Annotated[
        float, typer.Option("--validation-cycles", help="Cycles of the final check and the recorded walk.")
    ] = 10.0,
    sweep: Annotated[str, typer.Option("--sweep", help="s-d range sweep grid, k steps x b steps.")] = "8x4",
    executor: Annotated[
        str, typer.Option("--executor", help="inprocess, local (one horse per worker process) or ray.")
    ] = "inprocess",
    workers: Annotated[int | None, typer.Option("--workers", help="Worker processes for local/ray.")] = None,
    address: Annotated[
        str | None, typer.Option("--address", help="Address of an existing Ray cluster.")
    ] = None,
    formats: Annotated[
        str, typer.Option("--formats", help="Comma list of glb, bvh, csv, mp4.")
    ] = "glb,bvh,csv",
    calibration: Annotated[
        Path | None,
        typer.Option(
            "--calibration",
            help="Folder with sd_base_range.toml and base_gait.toml (`equigait calibrate --write-data`); "
            "default: the one in $EQUIGAIT_DATA_DIR or ~/.local/share/equigait if written, else the shipped one.",
        ),
    ] = None,
) -> None:
    """Optimise a herd of distinct horses of different ages and builds, export each, write herd.json."""
    from equigait.cli.checks import HERD_FLAGS, flag_errors
    from equigait.herd import run_herd

    with flag_errors(HERD_FLAGS):
        cfg = herd_config(
            count=count,
            ages=ages,
            breed=breed,
            variation=variation,
            seed=seed,
            budget=budget,
            cycles=cycles,
            validation_cycles=validation_cycles,
            sweep=sweep,
            formats=formats,
            calibration=calibration,
        )
    from equigait.cli.checks import check_run_files, check_workers
    from equigait.herd.horse_job import HORSES_DIR

    check_workers(workers)
    check_run_files(out / HORSES_DIR)  # the horses' run folders a resume reads back
    with flag_errors(HERD_FLAGS):
        manifest = run_herd(cfg, out, executor=executor, workers=workers, address=address, on_horse=_report)
    typer.echo(
        f"herd of {manifest['done']} horses in {out}: herd.json; look at it with `equigait view {out}`"
    )


def register(app: typer.Typer) -> None:
    app.command("herd")(herd_command)
