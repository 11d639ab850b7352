"""`optimise` prints its result table for any result.json, a fallen validation run included."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

from equigait.cli.optimise_cmd import print_result


def _figures(fallen: bool) -> dict:  # type: ignore[type-arg]
    return {
        "speed_mps": 0.0 if fallen else 1.2,
        "duty_factor": 0.0 if fallen else 0.6,
        "relative_stride_length": 0.0 if fallen else 1.1,
        "footfall_order": [] if fallen else ["LH", "LF", "RH", "RF"],
        "cost_of_transport": None if fallen else 0.381,  # result.json writes an infinite CoT as null
        "fallen": fallen,
    }


def test_a_validation_run_that_fell_prints_a_dash_for_its_cost_of_transport(tmp_path: Path) -> None:
    result = {
        "metrics": _figures(False),
        "validation": _figures(True),
        "validation_cycles": 20.0,
        "froude_target": {"speed_mps": 1.46, "duty_factor": 0.65, "relative_stride_length": 1.42},
        "best_fitness": 1.437,
        "gait_fitness": 1.437,
        "base_gait_fitness": 2.687,
        "evaluations": 5495,
        "cache_hits": 2239,
        "wall_s": 611.0,
        "age_days": 120.0,
    }
    console = Console(record=True, width=120)
    print_result(console, result, tmp_path)
    text = console.export_text()
    row = next(line for line in text.splitlines() if "cost of transport" in line)
    assert "0.381" in row and "-" in row.split("0.381", 1)[1]
    assert "20-cycle check" in text
