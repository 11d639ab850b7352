"""`EQUIGAIT_NO_SKIP=1` (set by .ci/run) turns skips into failures: checked on a real pytest run."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

SAMPLE = """
import pytest

def test_runtime_skip():
    pytest.skip("tool not installed")

@pytest.mark.skipif(True, reason="marked skip")
def test_marked_skip():
    pass

@pytest.mark.xfail(reason="known", strict=True)
def test_expected_failure():
    assert False

def test_passes():
    assert True
"""

MODULE_SKIP = """
import pytest
pytest.importorskip("equigait_no_such_module_anywhere")

def test_never_collected():
    pass
"""


def _run(tmp_path: Path, no_skip: str | None, *tests: str) -> subprocess.CompletedProcess[str]:
    shutil.copy(Path(__file__).parent / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_sample.py").write_text(SAMPLE)
    (tmp_path / "test_module_skip.py").write_text(MODULE_SKIP)
    env = {k: v for k, v in os.environ.items() if k != "EQUIGAIT_NO_SKIP"}
    if no_skip is not None:
        env["EQUIGAIT_NO_SKIP"] = no_skip
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_skips_pass_without_the_variable(tmp_path: Path) -> None:
    r = _run(tmp_path, None)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "1 passed, 3 skipped, 1 xfailed" in r.stdout, r.stdout
    assert _run(tmp_path, "0").returncode == 0


def test_every_skip_fails_with_the_variable(tmp_path: Path) -> None:
    r = _run(tmp_path, "1", "test_sample.py")
    assert r.returncode == 1, r.stdout + r.stderr
    # the runtime skip fails; the skipif mark (a skip at setup) is an error; the xfail stays one
    assert "1 failed, 1 passed, 1 xfailed, 1 error" in r.stdout, r.stdout
    assert r.stdout.count("a skip is a failure in CI") >= 2 and "tool not installed" in r.stdout, r.stdout


def test_a_module_skipped_at_collection_fails_the_run(tmp_path: Path) -> None:
    r = _run(tmp_path, "1", "test_module_skip.py")
    assert r.returncode not in (0, 5), r.stdout + r.stderr  # 5: "no tests collected" would pass silently
    assert "a skip is a failure in CI" in r.stdout and "equigait_no_such_module_anywhere" in r.stdout, (
        r.stdout
    )


def test_ci_script_sets_the_variable() -> None:
    ci = (Path(__file__).parents[1] / ".ci" / "run").read_text()
    assert "EQUIGAIT_NO_SKIP=1" in ci
