"""Run folders are locked, workers die with their parent, a rerun resumes: real processes, SIGKILL."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from equigait.cli.main import main

TARGETS = Path(__file__).with_name("_targets.py")
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
OPTIMISE = [
    "optimise",
    "--age",
    "365",
    "--generations",
    "3",
    "--population",
    "6",
    "--cycles",
    "2",
    "--validation-cycles",  # the final selection over 3 cycles, not 10: a test-sized run
    "3",
    "--selection-candidates",  # 4 of the best gaits, not 24: a test-sized selection
    "4",
    "--seed",
    "4",
    "--timestep",  # processes and locks do not depend on the timestep: half the steps of the default
    "0.002",
]

HERD = [
    "herd",
    "--count",
    "1",
    "--budget",
    "1x4",
    "--cycles",
    "2",
    "--validation-cycles",
    "3",
    "--selection-candidates",  # 4 of the best gaits, not 24: a test-sized selection
    "4",
    "--sweep",
    "2x2",
]


def _wait_for(cond, timeout: float = 120.0) -> None:  # type: ignore[no-untyped-def]
    deadline = time.time() + timeout
    while not cond():
        assert time.time() < deadline, "timed out"
        time.sleep(0.05)


def _children(pid: int) -> set[int]:
    kids: set[int] = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        kids.update(int(k) for k in text)
    return kids


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has exited


def _hold(folder: Path, command: str) -> subprocess.Popen[str]:
    proc = subprocess.Popen(
        [sys.executable, str(TARGETS), "hold", str(folder), command],
        stdout=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    return proc


@pytest.mark.parametrize(
    ("argv", "holder"),
    [
        (OPTIMISE, "equigait optimise"),
        (HERD, "equigait herd"),
        (["ge", "run", "--generations", "1", "--population", "10", "--quiet"], "equigait ge run"),
    ],
)
def test_a_second_command_on_a_locked_folder_exits_2_naming_the_holder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], holder: str
) -> None:
    folder = tmp_path / "run"
    proc = _hold(folder, holder)
    try:
        assert main([*argv, "--out", str(folder)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert f"`{holder}` (pid {proc.pid} on {os.uname().nodename})" in err and str(folder) in err
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    # the killed holder's lock is stale: it does not block the rerun
    assert main([*argv, "--out", str(folder)]) == 0


def test_two_optimise_commands_on_one_folder_and_a_rerun_after_kill(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    first = subprocess.Popen(
        [sys.executable, "-m", "equigait.cli.main", *OPTIMISE, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )
    _wait_for(lambda: (out / "phases" / "0_sd" / "checkpoint.json").exists() or first.poll() is not None)
    assert first.poll() is None, "the run finished before the second command started"
    capsys.readouterr()
    assert main([*OPTIMISE, "--out", str(out)]) == 2  # the same command, while the first runs
    assert f"`equigait optimise` (pid {first.pid} on " in capsys.readouterr().err
    _wait_for(lambda: (out / "phases" / "1_gait" / "checkpoint.json").exists() or first.poll() is not None)
    assert first.poll() is None, "the run finished before it could be killed"
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    assert main([*OPTIMISE, "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    rows = (out / "stats.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 2 * 4  # every generation once, whatever the two commands did
    # wall time counts every segment: each phase's is the sum of its generations, the killed part included
    for index, phase in enumerate(result["phases"]):
        stats = (out / "phases" / f"{index}_{phase['name']}" / "stats.csv").read_text().splitlines()
        col = stats[0].split(",").index("wall_s")
        assert phase["wall_s"] == pytest.approx(sum(float(r.split(",")[col]) for r in stats[1:]))
    assert result["wall_s"] >= result["wall_s_by_kind"]["search"] > 0


def test_local_workers_exit_when_the_optimise_command_is_killed(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "equigait.cli.main", *OPTIMISE, "--executor", "local", "--workers", "2",
         "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )  # fmt: skip
    _wait_for(lambda: (out / "phases" / "0_sd" / "checkpoint.json").exists() or proc.poll() is not None)
    assert proc.poll() is None, "the run finished before it could be killed"
    workers = _children(proc.pid)
    assert len(workers) >= 2
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    _wait_for(lambda: not any(_alive(w) for w in workers), timeout=5.0)


def test_job_workers_stop_writing_when_their_parent_is_killed(tmp_path: Path) -> None:
    proc = subprocess.Popen([sys.executable, str(TARGETS), "jobs", str(tmp_path)], env=ENV)
    logs = [tmp_path / "a.log", tmp_path / "b.log"]
    _wait_for(lambda: all(p.exists() and p.stat().st_size > 0 for p in logs))
    workers = _children(proc.pid)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    _wait_for(lambda: not any(_alive(w) for w in workers), timeout=5.0)
    sizes = [p.stat().st_size for p in logs]
    time.sleep(0.3)
    assert [p.stat().st_size for p in logs] == sizes
