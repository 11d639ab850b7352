"""The layout of an experiment folder, read by the runner (which writes it) and by every reader
(collect, sd_average, report), so readers never import the orchestrator.

    manifest.json        the design and every run's seed
    runs/<run_id>/       one optimisation run directory (`equigait.optimise.rundir`); finished when
                         its result.json exists
    failures.log         tracebacks of runs that raised (they stay unfinished; a rerun retries them)
    .lock                held while an `experiment` command works on the folder
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.experiments.design import RunSpec
from equigait.io import read_json

MANIFEST = "manifest.json"
MANIFEST_FORMAT = 1
FAILURES_LOG = "failures.log"


def run_dir(out: Path, spec: RunSpec) -> Path:
    return out / "runs" / spec.run_id


def is_finished(out: Path, spec: RunSpec) -> bool:
    return (run_dir(out, spec) / "result.json").exists()


def load_manifest(out: Path) -> tuple[dict[str, Any], list[RunSpec]]:
    path = out / MANIFEST
    if not path.exists():
        raise InputError(
            "no experiment here (manifest.json missing); run `equigait experiment paper` first",
            source=str(out),
        )
    doc = read_json(path)
    try:
        return doc["config"], [RunSpec.from_json(d) for d in doc["runs"]]
    except (KeyError, TypeError, ValueError):
        raise InputError("is not an experiment manifest", source=str(path)) from None
