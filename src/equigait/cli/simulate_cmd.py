"""`equigait simulate`: walk one horse with one gait and one set of spring-dampers; print its metrics."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer

from equigait import limits
from equigait.cli.checks import AGE_FLAGS, check_age, check_cycles, flag_errors
from equigait.errors import InputError


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_cmd)


def _json_safe(value: Any) -> Any:
    """Strict JSON has no inf/NaN (cost of transport is inf when the horse made no headway): null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def simulate_cmd(
    age: Annotated[float, typer.Option("--age", help="Age of the horse in days.")],
    gait: Annotated[
        Path | None, typer.Option("--gait", help="Gait TOML file (default: the shipped seed walk).")
    ] = None,
    kp: Annotated[
        float | None, typer.Option("--kp", help="Uniform joint stiffness k for every joint, N m/rad.")
    ] = None,
    kv: Annotated[
        float | None, typer.Option("--kv", help="Uniform joint damping b for every joint, N m s/rad.")
    ] = None,
    sd: Annotated[
        Path | None,
        typer.Option("--sd", help="Spring-damper TOML with per-joint k and b ([joints.<name>] k=.. b=..)."),
    ] = None,
    cycles: Annotated[
        float, typer.Option("--cycles", help="Gait cycles to simulate; the first is start-up, not measured.")
    ] = 4.0,
    timestep: Annotated[float, typer.Option("--timestep", help="Physics timestep in seconds.")] = 0.002,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the metrics as JSON instead of a table.")
    ] = False,
) -> None:
    """Simulate a gait on a horse of the given age (k and b default to its mass-scaled defaults)."""
    import numpy as np

    from equigait.anatomy import build_spec
    from equigait.gait import load_gait, seed_gait
    from equigait.physics.model import default_gains
    from equigait.physics.rollout import simulate
    from equigait.physics.sd_io import load_sd
    from equigait.physics.sim_config import SimConfig

    if sd is not None and (kp is not None or kv is not None):
        raise InputError("--sd gives per-joint k and b; do not combine it with --kp/--kv")
    for flag, value in (("--kp", kp), ("--kv", kv)):
        if value is not None and not (math.isfinite(value) and value >= 0 and (flag == "--kv" or value > 0)):
            raise InputError(
                f"{flag}: expected a finite number {'> 0' if flag == '--kp' else '>= 0'}, got {value}"
            )
    check_age(age)
    check_cycles(cycles, timestep=timestep)
    config = SimConfig(cycles=cycles, timestep=timestep)

    with flag_errors(AGE_FLAGS):
        spec = build_spec(age)
    g = load_gait(gait) if gait is not None else seed_gait()
    k0, b0 = (np.asarray(a, dtype=np.float64) for a in default_gains(spec))
    if sd is not None:
        k, b = load_sd(sd)
    else:
        k = np.full_like(k0, kp) if kp is not None else k0
        b = np.full_like(b0, kv) if kv is not None else b0
    check_gains(k, b, k0, b0, source=str(sd) if sd is not None else None)
    metrics = simulate(spec, [g], k[None, :], b[None, :], config).metrics
    print_metrics(metrics.candidate(0), as_json=as_json, title=f"{g.name} on a {age:g}-day-old horse")


def check_gains(k: Any, b: Any, k0: Any, b0: Any, *, source: str | None) -> None:
    """Gains at most `limits.MAX_GAIN_MULTIPLE` x the horse's defaults, per joint (see limits.py)."""
    import numpy as np

    from equigait.anatomy.names import joint_names

    m = limits.MAX_GAIN_MULTIPLE
    for name, values, default, flag in (("k", k, k0, "--kp"), ("b", b, b0, "--kv")):
        over = np.flatnonzero(np.asarray(values) > m * np.asarray(default))
        if over.size:
            j = int(over[0])
            where = f"joints.{joint_names()[j]}.{name}" if source else flag
            raise InputError(
                f"{where}: {float(values[j]):g} is over {m:g}x this horse's default "
                f"{float(default[j]):.4g} ({m * float(default[j]):.4g}): the horse would be rigid, a walk "
                "neither fallen nor diverged that means nothing",
                source=source,
            )


def print_metrics(payload: dict[str, Any], *, as_json: bool, title: str) -> None:
    """`Metrics.candidate(i)` as JSON (inf as null) or as a rich table."""
    if as_json:
        typer.echo(json.dumps(_json_safe(payload), indent=2))
    else:
        _print_table(payload, title)


def _print_table(payload: dict[str, Any], title: str) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, value in payload.items():
        if key == "tracking_rms_per_joint_deg":
            continue
        if isinstance(value, dict):
            text = "  ".join(f"{h} {v:.3f}" for h, v in value.items())
        elif isinstance(value, list):
            text = ",".join(value) or "-"
        elif isinstance(value, bool):
            text = "yes" if value else "no"
        else:
            text = f"{value:.4g}"
        table.add_row(key, text)
    Console().print(table)
