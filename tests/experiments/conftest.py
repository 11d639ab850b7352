"""One small real experiment (2 models x 2 approaches x 2 runs, real MuJoCo), shared by the tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from equigait.cli.main import main

SMALL_CANDIDATES = 4

# Small enough for the test budget; still every stage of the pipeline, both models, both approaches.
SMALL = [
    "--runs", "2",
    "--models", "I,II",
    "--approaches", "sequential,parallel",
    "--generations", "2",
    "--population", "6",
    "--cycles", "2",
    # the final selection over 3 cycles, not 10: it cost several times the searches here
    "--validation-cycles", "3",
    # and over 4 candidates, not 24 (what the selection does is tested in tests/optimise)
    "--selection-candidates", str(SMALL_CANDIDATES),
    "--sweep-steps", "2,2",
    "--workers", "2",
    "--seed", "1",
    # 2 ms: the experiment's mechanics do not depend on the timestep (half the steps of the default)
    "--timestep", "0.002",
]  # fmt: skip


@pytest.fixture(scope="session")
def experiment(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("experiment") / "paper"
    assert main(["experiment", "paper", "--out", str(out), *SMALL]) == 0
    return out
