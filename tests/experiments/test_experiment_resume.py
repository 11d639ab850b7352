"""SIGKILL in the middle of an experiment, then the same command again: the same CSV as never killed.

The reference is the shared uninterrupted experiment: run seeds depend only on (model, approach,
run index), so a design holding only model I reproduces that experiment's model-I rows exactly.
Wall-time columns (`WALL_COLUMNS`) are excluded from the comparison: they measure this machine.
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from conftest import SMALL
from equigait.cli.main import main
from equigait.experiments.collect import WALL_COLUMNS

MODEL_I = [a if a != "I,II" else "I" for a in SMALL]


def _rows(path: Path, model: str | None = None) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if model is None or r["model"] == model]
    return [{k: v for k, v in r.items() if k not in WALL_COLUMNS} for r in rows]


def _state(out: Path) -> tuple[list[Path], list[Path]]:
    runs = sorted((out / "runs").glob("*")) if (out / "runs").exists() else []
    finished = [r for r in runs if (r / "result.json").exists()]
    midway = [r for r in runs if r not in finished and any((r / "phases").glob("*/checkpoint.json"))]
    return finished, midway


def _inside_a_phase(out: Path) -> bool:
    """Some unfinished run is inside a GE phase (a checkpoint whose phase has not written
    `phase.json`): it has that phase's remaining generations and the final selection still to go,
    so it cannot finish in the moment between this look and the kill (a run seen only in its last
    instants, e.g. writing `result.json`, could, and then nothing is left midway)."""
    runs = sorted((out / "runs").glob("*")) if (out / "runs").exists() else []
    return any(
        not (r / "result.json").exists() and not (c.parent / "phase.json").exists()
        for r in runs
        for c in (r / "phases").glob("*/checkpoint.json")
    )


def _wait_gone(pgid: int, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    os.killpg(pgid, signal.SIGKILL)
    raise AssertionError("worker processes outlived the killed command")


def test_kill_and_rerun_gives_the_uninterrupted_csv(experiment: Path, tmp_path: Path) -> None:
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "equigait.cli.main", "experiment", "paper", "--out", str(out), *MODEL_I]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 180
    try:
        while True:
            finished, _ = _state(out)
            if finished and _inside_a_phase(out):
                break
            assert proc.poll() is None, (
                f"the experiment ended before it could be killed: {proc.stderr.read()!r}"
            )  # type: ignore[union-attr]
            assert time.monotonic() < deadline
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)  # only the command; its workers must notice and stop by themselves
        proc.wait(timeout=30)
        _wait_gone(proc.pid, timeout=15)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    finished, midway = _state(out)
    assert midway and len(finished) < 4
    assert not (out / "all_generations.csv").exists()
    stamps = {p: (p / "result.json").stat().st_mtime_ns for p in finished}

    assert main(["experiment", "paper", "--out", str(out), *MODEL_I]) == 0

    assert {p: (p / "result.json").stat().st_mtime_ns for p in finished} == stamps  # finished runs not redone
    assert len(_state(out)[0]) == 4
    resumed = _rows(out / "all_generations.csv")
    reference = _rows(experiment / "all_generations.csv", model="I")
    assert len(resumed) == len(reference) == 2 * (2 * 3 + 1 * 3)
    assert resumed == reference
