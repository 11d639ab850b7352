"""`optimise` gives the same run whatever the executor: in this process or spread over a local
process pool (which splits every generation into chunks, i.e. batches of another size)."""

from __future__ import annotations

import csv
from pathlib import Path

from equigait.cli.main import main


def _stats(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return [
            {k: v for k, v in r.items() if not any(w in k for w in ("wall", "per_s", "elapsed"))}
            for r in csv.DictReader(f)
        ]


def test_inprocess_and_local_give_identical_stats(tmp_path: Path) -> None:
    common = [
        "optimise",
        "--age",
        "300",
        "--generations",
        "2",
        "--population",
        "7",
        "--cycles",
        "2",
        "--validation-cycles",  # the final selection over 3 cycles, not 10: a test-sized run
        "3",
        "--selection-candidates",  # 4 of the best gaits, not 24: a test-sized selection
        "4",
        "--seed",
        "4",
        "--timestep",  # the executors' equality does not depend on the timestep: half the default's steps
        "0.002",
    ]
    assert main([*common, "--out", str(tmp_path / "a"), "--executor", "inprocess"]) == 0
    assert main([*common, "--out", str(tmp_path / "b"), "--executor", "local", "--workers", "2"]) == 0
    a, b = _stats(tmp_path / "a" / "stats.csv"), _stats(tmp_path / "b" / "stats.csv")
    assert len(a) == len(b) > 0
    assert a == b
    assert (tmp_path / "a" / "best_phenotype.txt").read_text() == (
        tmp_path / "b" / "best_phenotype.txt"
    ).read_text()
