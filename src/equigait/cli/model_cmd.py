"""`equigait model`: build the horse of one age, write its MJCF and print its dimensions."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from equigait.cli.options import Growth, OldBreed, age_option, alias, parse_age
from equigait.errors import InputError

__all__ = ["model_command", "parse_age", "parse_conformation"]


def parse_conformation(text: str | None) -> dict[str, float]:
    """`height=1.05,mass=0.95` -> {"height": 1.05, "mass": 0.95} (checked again by build_spec)."""
    out: dict[str, float] = {}
    if not text:
        return out
    for item in text.split(","):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(
                f"expected NAME=FACTOR items separated by commas, got {item!r}", source="--conformation"
            )
        try:
            out[key] = float(value)
        except ValueError:
            raise InputError(
                f"factor of '{key}' must be a number, got {value.strip()!r}", source="--conformation"
            ) from None
    return out


def model_command(
    age: Annotated[str, age_option("Age in days (youngest supported age is in the growth file, e.g. 14).")],
    out: Annotated[
        Path | None, typer.Option("--out", help="Write the MuJoCo MJCF model to this file.")
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the summary as JSON instead of a table.")
    ] = False,
    base_model: Annotated[
        Path | None,
        typer.Option("--base-model", help="Base (mature) model TOML file; default: Dutch Warmblood 538 kg."),
    ] = None,
    growth: Growth = None,
    breed: OldBreed = None,
    conformation: Annotated[
        str | None,
        typer.Option(
            "--conformation",
            help="Scale factors per body dimension, e.g. 'height=1.05,mass=0.95'. "
            "Dimensions: mass, height, length, girth, width; each in [0.5, 2].",
        ),
    ] = None,
) -> None:
    """Build the horse of one age: print total mass, hip and withers height and the segment table."""
    from equigait.anatomy import build_spec, load_base_model, load_growth
    from equigait.cli.checks import AGE_FLAGS, check_age, flag_errors

    with flag_errors(AGE_FLAGS):
        spec = build_spec(
            check_age(parse_age(age)),
            growth=load_growth(growth),
            base=load_base_model(alias(base_model, breed, new_name="--base-model", old_name="--breed")),
            conformation=parse_conformation(conformation),
        )
    if out is not None:
        from equigait.physics.model import build_mjcf

        try:
            out.write_text(build_mjcf(spec), encoding="utf-8")
        except OSError as exc:
            raise InputError(f"cannot write the model ({exc.strerror})", source=str(out)) from None
    summary = spec.summary()
    if out is not None:
        summary["mjcf"] = str(out)
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    _print_table(summary)


def _print_table(summary: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    console.print(
        f"[bold]{summary['breed']}[/bold], {summary['age_days']:g} days: "
        f"mass {summary['mass_kg']:.1f} kg, hip height {summary['hip_height_m']:.3f} m, "
        f"withers height {summary['withers_height_m']:.3f} m, body length {summary['body_length_m']:.3f} m"
    )
    table = Table("segment", "mass (kg)", "length (m)", "radius (m)")
    for seg in summary["segments"]:
        table.add_row(
            seg["name"], f"{seg['mass_kg']:.2f}", f"{seg['length_m']:.3f}", f"{seg['radius_m']:.3f}"
        )
    console.print(table)
    if "mjcf" in summary:
        console.print(f"MJCF written to {summary['mjcf']}")


def register(app: typer.Typer) -> None:
    app.command("model")(model_command)
