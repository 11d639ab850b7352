"""Run the Khronos glTF validator (npm gltf-validator, via node) on files; skip when it is absent."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = Path(__file__).with_name("validate_gltf.mjs")


def validate(*paths: Path) -> list[dict]:
    if shutil.which("node") is None or not (REPO / "node_modules" / "gltf-validator").is_dir():
        pytest.skip("glTF validator not installed: run `npm install` in the repository root")
    out = subprocess.run(
        ["node", str(SCRIPT), *map(str, paths)], capture_output=True, text=True, check=True, timeout=60
    )
    return json.loads(out.stdout)
