"""`equigait demo` end to end with a tiny budget; video rendering made to fail to see it reported."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from equigait.cli.main import main

from .conftest import TINY_BUDGET


def test_demo_runs_exports_and_says_how_to_look(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    args = ["demo", "--out", str(out), *TINY_BUDGET]
    # GLFW without a display: MuJoCo imports, but its renderer cannot make an OpenGL context.
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glfw"
    proc = subprocess.run(
        [sys.executable, "-m", "equigait.cli.main", *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert f"equigait view {out} --port 8000" in proc.stdout
    assert "http://127.0.0.1:8000/" in proc.stdout
    assert "mp4  skipped: offscreen rendering failed (FatalError: " in proc.stdout
    assert "MUJOCO_GL=glfw was set" in proc.stdout
    assert "3-cycle check" in proc.stderr  # the result table
    herd = json.loads((out / "herd.json").read_text())
    assert [h["age_days"] for h in herd["horses"]] == [365.0]
    horse = herd["horses"][0]
    assert set(horse["files"]) == {"glb", "bvh", "bvh_root_motion", "csv"}
    assert all((out / p).is_file() for p in horse["files"].values())
    assert horse["dimensions"]["conformation"] == dict.fromkeys(horse["dimensions"]["conformation"], 1.0)

    # Rerun: the horse is done, nothing is redone, the same instructions are printed.
    assert main(args) == 0
    assert f"equigait view {out} --port 8000" in capsys.readouterr().out
    assert json.loads((out / "herd.json").read_text()) == herd
