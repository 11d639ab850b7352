"""Gathering finished runs: their result.json and the tidy per-generation table `all_generations.csv`.

Per-generation rows come from each phase's own `phases/<i>_<name>/stats.csv` (written by the GE
engine or CMA-ES, checkpoint-consistent after a resume), not from the run's `stats.csv`, which the
pipeline writes after `result.json`. Two cumulative columns are added: `run_evaluations` (fitness
evaluations of the run's phases so far, the s-d range sweep excluded: every approach pays the same
sweep) and `run_wall_s`. Wall-time columns are `WALL_COLUMNS`; everything else is a deterministic
function of the design.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from equigait.experiments.design import RunSpec
from equigait.experiments.layout import is_finished, run_dir
from equigait.ge.stats import STATS_COLUMNS
from equigait.io import atomic_write_text

CSV_NAME = "all_generations.csv"
ID_COLUMNS = ("model", "age_days", "approach", "optimiser", "pipeline_approach", "run", "seed")
PHASE_COLUMNS = ("phase", "phase_index", "mode", "step")
EXTRA_COLUMNS = ("run_evaluations", "run_wall_s")
COLUMNS = (*ID_COLUMNS, *PHASE_COLUMNS, *STATS_COLUMNS, *EXTRA_COLUMNS)
WALL_COLUMNS = ("wall_s", "run_wall_s")
INT_COLUMNS = frozenset(
    {
        "run",
        "seed",
        "phase_index",
        "step",
        "generation",
        "invalids",
        "unique_phenotypes",
        "evaluations",
        "total_evaluations",
        "cache_hits",
        "run_evaluations",
    }
)
STR_COLUMNS = frozenset({"model", "approach", "optimiser", "pipeline_approach", "phase", "mode"})


@dataclass(frozen=True)
class RunRecord:
    spec: RunSpec
    result: dict[str, Any]
    rows: tuple[dict[str, Any], ...]  # this run's rows of all_generations.csv

    @property
    def total_evaluations(self) -> int:
        return int(self.rows[-1]["run_evaluations"]) if self.rows else 0

    @property
    def total_wall_s(self) -> float:
        return float(self.rows[-1]["run_wall_s"]) if self.rows else 0.0


def _typed(col: str, value: str) -> Any:
    if col in STR_COLUMNS:
        return value
    if col in INT_COLUMNS:
        return int(float(value))
    return float(value)


def generation_rows(out: Path, spec: RunSpec, result: dict[str, Any]) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    step, evals, wall = 0, 0, 0.0
    for index, phase in enumerate(result["phases"]):
        path = run_dir(out, spec) / "phases" / f"{index}_{phase['name']}" / "stats.csv"
        with open(path, newline="", encoding="utf-8") as f:
            for r in csv.DictReader(f):
                evals += int(r["evaluations"])
                wall += float(r["wall_s"])
                row: dict[str, Any] = {
                    "model": spec.model,
                    "age_days": spec.age_days,
                    "approach": spec.approach,
                    "optimiser": spec.series.optimiser,
                    "pipeline_approach": spec.series.pipeline_approach,
                    "run": spec.run,
                    "seed": spec.seed,
                    "phase": phase["name"],
                    "phase_index": index,
                    "mode": phase["mode"],
                    "step": step,
                }
                row.update({c: _typed(c, r[c]) for c in STATS_COLUMNS})
                row["run_evaluations"] = evals
                row["run_wall_s"] = wall
                rows.append(row)
                step += 1
    return rows


def load_records(out: Path, specs: list[RunSpec]) -> list[RunRecord]:
    """Every finished run, in manifest order."""
    records = []
    for s in specs:
        if is_finished(out, s):
            result = json.loads((run_dir(out, s) / "result.json").read_text(encoding="utf-8"))
            records.append(RunRecord(s, result, tuple(generation_rows(out, s, result))))
    return records


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else repr(v))
    return str(v)


def write_csv(path: Path, records: list[RunRecord]) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for rec in records:
        for row in rec.rows:
            w.writerow([_cell(row[c]) for c in COLUMNS])
    atomic_write_text(path, buf.getvalue())


def read_csv(path: Path) -> list[dict[str, Any]]:
    with open(path, newline="", encoding="utf-8") as f:
        return [{c: _typed(c, v) for c, v in r.items()} for r in csv.DictReader(f)]
