"""Shared test setup.

`EQUIGAIT_NO_SKIP=1` (set by `.ci/run`) turns every skip into a failure: in CI a skipped test is a
check that did not run, and a missing optional tool (glTF validator, Chromium, bvhio, Ray) must
fail the build rather than pass it silently. Expected failures (xfail) are left alone.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from typing import Any

import pytest

# Keep MuJoCo's divergence warnings out of the working tree.
os.environ.setdefault("MUJOCO_LOG_DIR", "")
# Hermetic: a calibration in this machine's ~/.local/share/equigait must not change test runs
# (commands use it when it exists); tests that want one set EQUIGAIT_DATA_DIR themselves.
os.environ["EQUIGAIT_DATA_DIR"] = tempfile.mkdtemp(prefix="equigait-test-data-")

NO_SKIP_ENV = "EQUIGAIT_NO_SKIP"


def _no_skip() -> bool:
    return os.environ.get(NO_SKIP_ENV, "") not in ("", "0")


def _fail_skip(report: Any) -> None:
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    report.outcome = "failed"
    report.longrepr = f"skipped with {NO_SKIP_ENV}=1 (a skip is a failure in CI): {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    outcome = yield
    report = outcome.get_result()
    if _no_skip() and report.skipped and not hasattr(report, "wasxfail"):
        _fail_skip(report)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector: pytest.Collector) -> Iterator[None]:
    # A module-level importorskip skips at collection time, before any test report exists.
    outcome = yield
    report = outcome.get_result()
    if _no_skip() and report.skipped:
        _fail_skip(report)


@pytest.fixture(scope="session")
def adult_walk() -> tuple[Any, Any]:
    """(spec, default walk) of the adult base horse on the shipped calibration: the walk several
    test modules replay (the floor switch's, the bench's and the package's)."""
    from equigait.anatomy import build_spec
    from equigait.optimise.default_walk import default_walk

    spec = build_spec(10000.0)
    return spec, default_walk(spec)
