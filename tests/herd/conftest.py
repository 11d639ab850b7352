"""A real herd of three horses of different ages, optimised with a tiny budget (shared by the tests)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from equigait.cli.main import main

# Tiny budget: one generation of 6 on a 2x2 s-d sweep, 2-cycle evaluations, a 3-cycle recorded walk.
TINY_BUDGET = [
    "--budget",
    "1x6",
    "--cycles",
    "2",
    "--validation-cycles",
    "3",
    "--selection-candidates",
    "4",
    "--sweep",
    "2x2",
]
# ... at 2 ms: the herd mechanics under test do not depend on the timestep (half the steps of the
# 1 ms default; the demo and tests/herd/test_deliver.py run at the default)
TINY = [*TINY_BUDGET, "--timestep", "0.002"]
HERD_ARGS = ["herd", "--count", "3", "--ages", "120:1500", "--seed", "7", *TINY]


def strip_wall_times(manifest: dict) -> dict:
    out = json.loads(json.dumps(manifest))
    for horse in out["horses"]:
        horse.pop("wall_s")
    return out


@pytest.fixture(scope="session")
def herd_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("herd") / "herd"
    assert main([*HERD_ARGS, "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="session")
def manifest(herd_dir: Path) -> dict:
    return json.loads((herd_dir / "herd.json").read_text())
