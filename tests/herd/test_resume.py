"""A herd killed (SIGKILL) after its first horse, rerun with the same command, ends as if never killed
(resumed here on local worker processes, which must give the same herd as the in-process run)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from equigait.cli.main import main

from .conftest import HERD_ARGS, strip_wall_times


def test_killed_herd_resumes_to_the_uninterrupted_herd(tmp_path: Path, manifest: dict) -> None:
    out = tmp_path / "killed"
    args = [*HERD_ARGS, "--out", str(out)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "equigait.cli.main", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    herd_json = out / "herd.json"
    deadline = time.time() + 120
    while not herd_json.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    assert proc.poll() is None, "the herd finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = json.loads(herd_json.read_text())
    assert 1 <= partial["done"] < 3 and partial["complete"] is False
    # The partial herd is a valid manifest already: its horses are the uninterrupted run's.
    assert strip_wall_times(partial)["horses"] == strip_wall_times(manifest)["horses"][: partial["done"]]

    # Resumed on local worker processes (one horse each): the executor is not part of the herd's
    # configuration, and the result must not depend on it.
    assert main([*args, "--executor", "local", "--workers", "2"]) == 0
    assert strip_wall_times(json.loads(herd_json.read_text())) == strip_wall_times(manifest)
