"""`equigait simulate`: walk one horse with one gait and one set of spring-dampers; print its metrics."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import typer

from equigait import limits
from equigait.cli.checks import AGE_FLAGS, check_age, check_cycles, flag_errors
from equigait.cli.options import Age, Backend, SimCycles, parse_age, parse_backend
from equigait.errors import InputError
from equigait.io import dumps_json


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_cmd)


def _perturbation(text: str | None, flag: str, unit: str, limit: float) -> tuple[float, float]:
    """'VALUE@CYCLE' -> (value, cycle)."""
    if text is None:
        return 0.0, 2.0
    value, sep, cycle = text.partition("@")
    try:
        v, c = float(value), float(cycle) if sep else 2.0
    except ValueError:
        raise InputError(f"{flag}: expected {unit}@CYCLE, e.g. {flag} 0.1@2, got {text!r}") from None
    if not (math.isfinite(v) and abs(v) <= limit and math.isfinite(c) and c >= 0):
        raise InputError(f"{flag}: expected |{unit}| <= {limit:g} and a cycle >= 0, got {text!r}")
    return v, c


def simulate_cmd(
    age: Age,
    gait: Annotated[
        Path | None,
        typer.Option(
            "--gait",
            help="Gait TOML file (default: the shipped base gait, moved to this horse by dynamic similarity).",
        ),
    ] = None,
    kp: Annotated[
        float | None, typer.Option("--kp", help="Uniform joint stiffness k for every joint, N m/rad.")
    ] = None,
    kv: Annotated[
        float | None, typer.Option("--kv", help="Uniform joint damping b for every joint, N m s/rad.")
    ] = None,
    sd: Annotated[
        Path | None,
        typer.Option(
            "--sd",
            help="Spring-damper TOML with per-joint k and b (\\[joints.<name>] k=.. b=..); default: the horse's "
            "own mass-scaled gains times the calibrated multipliers.",
        ),
    ] = None,
    cycles: SimCycles = 4.0,
    warmup: Annotated[
        float,
        typer.Option(
            "--warmup",
            help="Start-up cycles left out of the metrics (default 1, as every run measures; at least the "
            "0.5-cycle ramp into the gait). A walk from standing settles in about 5: --warmup 5 measures "
            "the steady walk.",
        ),
    ] = 1.0,
    timestep: Annotated[
        float,
        typer.Option(
            "--timestep",
            help="Physics timestep in seconds (default: the 1 ms every run, herd and the base gait's "
            "calibration use).",
        ),
    ] = 0.001,  # optimise.config.TIMESTEP_S; before 2026-12-20 simulate alone defaulted to 2 ms
    friction: Annotated[
        float | None,
        typer.Option(
            "--friction", help="Hoof-floor sliding friction coefficient (default 0.8, an estimate)."
        ),
    ] = None,
    cone: Annotated[
        str,
        typer.Option(
            "--cone",
            help="Friction cone: pyramidal (the default, every run's) or elliptic (Coulomb's circle; "
            "needs a base gait calibrated on it, `equigait calibrate --cone elliptic`).",
        ),
    ] = "pyramidal",
    kick: Annotated[
        str | None,
        typer.Option("--kick", help="DV@CYCLE: change the horse's lateral velocity by DV m/s at that cycle."),
    ] = None,
    push: Annotated[
        str | None,
        typer.Option("--push", help="NEWTONS@CYCLE: push the trunk sideways for 0.2 s from that cycle."),
    ] = None,
    record: Annotated[
        Path | None,
        typer.Option(
            "--record",
            help="Write DIR/model.xml (the exact model simulated) and DIR/trajectory.npz "
            "(time, qpos, qvel, ctrl, hoof_force).",
        ),
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the metrics as JSON instead of a table.")
    ] = False,
    backend: Backend = "mujoco",
) -> None:
    """Simulate a gait on a horse of the given age and print its gait metrics."""
    import numpy as np

    from equigait.anatomy import build_spec
    from equigait.gait import load_gait
    from equigait.optimise.default_walk import default_walk
    from equigait.physics.model import default_gains
    from equigait.physics.sd_io import load_sd
    from equigait.physics.sim_config import DEFAULT_FRICTION, MAX_KICK_MPS, MAX_PUSH_N, SimConfig

    if sd is not None and (kp is not None or kv is not None):
        raise InputError("--sd gives per-joint k and b; do not combine it with --kp/--kv")
    for flag, value in (("--kp", kp), ("--kv", kv)):
        if value is not None and not (math.isfinite(value) and value >= 0 and (flag == "--kv" or value > 0)):
            raise InputError(
                f"{flag}: expected a finite number {'> 0' if flag == '--kp' else '>= 0'}, got {value}"
            )
    backend = parse_backend(backend)
    age_days = check_age(parse_age(age))
    if age_days <= 0:
        raise InputError(f"--age: expected a positive number of days, got {age}")
    check_cycles(cycles, timestep=timestep)
    check_warmup(warmup, cycles)
    kick_v, kick_c = _perturbation(kick, "--kick", "DV", MAX_KICK_MPS)
    push_v, push_c = _perturbation(push, "--push", "NEWTONS", MAX_PUSH_N)
    flags = {
        "SimConfig.cycles": "--cycles",
        "SimConfig.timestep": "--timestep",
        "SimConfig.friction": "--friction",
        "SimConfig.cone": "--cone",
        "SimConfig.kick_cycle": "--kick",
        "SimConfig.push_cycle": "--push",
        "SimConfig.backend": "--backend",
    }
    with flag_errors(flags):
        config = SimConfig(
            cycles=cycles,
            warmup_cycles=warmup,
            timestep=timestep,
            friction=DEFAULT_FRICTION if friction is None else friction,
            cone=cone,
            kick_mps=kick_v,
            kick_cycle=kick_c,
            push_n=push_v,
            push_cycle=push_c,
            backend=backend,
        )

    with flag_errors(AGE_FLAGS):
        spec = build_spec(age_days)
    walk = default_walk(spec)
    g = load_gait(gait) if gait is not None else walk.gait
    k0, b0 = walk.kp, walk.kv
    if sd is not None:
        k, b = load_sd(sd)
    else:
        k = np.full_like(k0, kp) if kp is not None else k0
        b = np.full_like(b0, kv) if kv is not None else b0
    d0, e0 = (np.asarray(a, dtype=np.float64) for a in default_gains(spec))
    check_gains(k, b, d0, e0, source=str(sd) if sd is not None else None)
    from equigait.physics.mjx_backend import make_simulator  # jax itself is imported only for mjx

    try:
        with make_simulator(None, spec, config) as sim:  # the backend is config.backend
            result = sim.run([g], k[None, :], b[None, :], record_trajectory=record is not None)
    except (ImportError, ValueError) as exc:
        if backend != "mjx":
            raise
        raise InputError(f"--backend mjx: {exc}") from None
    if record is not None:
        from equigait.physics.record import write_recording

        write_recording(record, spec, k, b, config, result)
    print_metrics(
        result.metrics.candidate(0), as_json=as_json, title=f"{g.name} on a {age_days:g}-day-old horse"
    )


def check_warmup(warmup: float, cycles: float) -> None:
    """--warmup: the ramp into the gait (SimConfig.ramp_cycles) is start-up, and a window must remain."""
    from equigait.physics.sim_config import SimConfig

    ramp = SimConfig().ramp_cycles
    if not (math.isfinite(warmup) and ramp <= warmup < cycles):
        raise InputError(
            f"--warmup: expected a number of cycles >= {ramp:g} (the ramp into the gait) and below --cycles "
            f"({cycles:g}), got {warmup}"
        )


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
        typer.echo(dumps_json(payload), nl=False)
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
