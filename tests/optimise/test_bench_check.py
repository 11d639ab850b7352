"""bench/pipeline.py's improvement check can fail: with no generations there is no search, and the
final phase's best equals its own generation-0 start, so the check must say so."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.timeout(300)
def test_improvement_check_fails_without_generations(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    cmd = [sys.executable, str(REPO / "bench" / "pipeline.py"), "--generations", "0", "--population", "4",
           "--validation-cycles", "3"]  # fmt: skip
    r = subprocess.run(
        [*cmd, "--out", str(tmp_path / "run")], capture_output=True, text=True, env=env, timeout=280
    )
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if "below its start point" in x)
    assert line.lstrip().startswith("[ ]"), r.stdout  # not improved: the check fails
    assert "walks=False" in r.stdout.splitlines()[-1]
