"""A local herd's worker processes start with one BLAS/OpenMP thread, set before numpy is imported."""

from __future__ import annotations

import os

# Read when a spawned worker imports this module to unpickle the job function, i.e. before this
# module (or the job) imports numpy: what a BLAS library would see when it is first loaded.
_ENV_AT_IMPORT = {
    k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
}

from typing import Any  # noqa: E402

import pytest  # noqa: E402

from equigait.ge.executors import WORKER_THREAD_ENV  # noqa: E402
from equigait.jobs import run_jobs  # noqa: E402


def _report_env(index: int) -> dict[str, Any]:
    return {"index": index, "pid": os.getpid(), "env": dict(_ENV_AT_IMPORT)}


def test_local_workers_are_spawned_with_the_thread_env(monkeypatch: pytest.MonkeyPatch) -> None:
    # herds and experiments run their local workers through equigait.jobs.run_jobs
    for key in WORKER_THREAD_ENV:
        monkeypatch.delenv(key, raising=False)
    before = dict(os.environ)
    entries: list[dict[str, Any]] = []
    failures = run_jobs(
        _report_env,
        [(f"h{i}", i) for i in range(3)],
        executor="local",
        workers=2,
        on_done=lambda _name, e: entries.append(e),
    )
    assert failures == []
    assert sorted(e["index"] for e in entries) == [0, 1, 2]
    assert all(e["pid"] != os.getpid() for e in entries)
    for e in entries:
        assert e["env"] == {k: "1" for k in e["env"]}, e
    assert dict(os.environ) == before  # the parent's own environment is left as it was
