"""`equigait gait ...`: fit joint-angle curves into a gait file; show a gait file."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from equigait.gait.fourier import FitResult, fit_samples, load_curves_csv
from equigait.gait.io import load_gait, save_gait
from equigait.gait.seed import SEED_PERIOD_S

gait_app = typer.Typer(
    name="gait",
    help="Gait cycles as sums of sinusoids: Fourier-fit sampled curves, inspect gait files.",
    no_args_is_help=True,
)


@gait_app.command("fit")
def fit_cmd(
    curves: Annotated[Path, typer.Argument(help="CSV `phase,<channel>,...`, degrees, phase in [0, 1).")],
    threshold: Annotated[
        float, typer.Option("--threshold", help="Drop sinusoids with amplitude below this (degrees).")
    ],
    out: Annotated[Path, typer.Option("--out", help="Gait TOML file to write.")],
    period: Annotated[
        float,
        typer.Option("--period", help="Gait cycle period in seconds (default: the 1.15 s walk estimate)."),
    ] = SEED_PERIOD_S,
    max_harmonic: Annotated[
        int | None,
        typer.Option("--max-harmonic", help="Highest harmonic kept (default: all the samples resolve)."),
    ] = None,
    name: Annotated[
        str | None, typer.Option("--name", help="Gait name (default: the CSV file stem).")
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the fit report as JSON instead of a table.")
    ] = False,
) -> None:
    """Fourier-analyse joint-angle curves into a minimal sum of sinusoids and write the gait."""
    samples = load_curves_csv(curves)
    result = fit_samples(
        samples, threshold_deg=threshold, max_harmonic=max_harmonic, period_s=period, name=name or curves.stem
    )
    header = (
        f"Fitted by `equigait gait fit` from {curves.name}: amplitude threshold {threshold!r} deg, "
        f"harmonics up to {result.max_harmonic}, period {period!r} s."
    )
    save_gait(result.gait, out, header=header)
    if as_json:
        typer.echo(json.dumps(_report(result, out), indent=2))
    else:
        _print_table(result, out)


@gait_app.command("show")
def show_cmd(gait_file: Annotated[Path, typer.Argument(help="Gait TOML file.")]) -> None:
    """Validate a gait file and print its channels and terms."""
    from rich.console import Console
    from rich.table import Table

    gait = load_gait(gait_file)
    table = Table(title=f"{gait.name}: period {gait.period_s} s")
    table.add_column("channel")
    table.add_column("offset deg", justify="right")
    table.add_column("terms (amplitude deg x harmonic, phase rad)")
    for ch, curve in gait.curves.items():
        terms = "; ".join(
            f"{t.amplitude_deg:.2f} {t.kind} {t.harmonic:g} {t.phase_rad:+.2f}" for t in curve.terms
        )
        table.add_row(ch, f"{curve.offset_deg:.2f}", terms)
    phases = ", ".join(f"{h} {p:g}" for h, p in gait.limb_phases.items())
    Console().print(table)
    typer.echo(f"limb phases: {phases}")


def _report(result: FitResult, out: Path) -> dict[str, object]:
    return {
        "out": str(out),
        "period_s": result.gait.period_s,
        "threshold_deg": result.threshold_deg,
        "max_harmonic": result.max_harmonic,
        "resampled": result.resampled,
        "channels": {
            ch: {
                "terms": result.kept_terms[ch],
                "dropped": result.dropped_terms[ch],
                "rms_error_deg": result.rms_error_deg[ch],
                "max_error_deg": result.max_error_deg[ch],
            }
            for ch in result.rms_error_deg
        },
    }


def _print_table(result: FitResult, out: Path) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Reconstruction error, threshold {result.threshold_deg:g} deg")
    for col in ("channel", "terms", "dropped", "RMS deg", "max deg"):
        table.add_column(col, justify="left" if col == "channel" else "right")
    for ch in result.rms_error_deg:
        table.add_row(
            ch,
            str(result.kept_terms[ch]),
            str(result.dropped_terms[ch]),
            f"{result.rms_error_deg[ch]:.3f}",
            f"{result.max_error_deg[ch]:.3f}",
        )
    console = Console()
    console.print(table)
    note = " (non-uniform phases resampled by periodic cubic spline)" if result.resampled else ""
    console.print(f"wrote {out}{note}")


def register(app: typer.Typer) -> None:
    app.add_typer(gait_app, name="gait")
