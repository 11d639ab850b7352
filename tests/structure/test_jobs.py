"""equigait.jobs.run_jobs: one failure policy on every executor (a job that raises is reported, the
others finish), against real worker processes and a real local Ray instance."""

from __future__ import annotations

import sys

import pytest

from equigait.errors import InputError
from equigait.jobs import available_cpus, run_jobs


def square(x: int) -> int:
    if x < 0:
        raise ValueError(f"negative: {x}")
    return x * x


@pytest.mark.parametrize("executor", ["inprocess", "local", "ray"])
def test_a_failing_job_is_reported_and_the_others_finish(executor: str) -> None:
    if executor == "ray":
        import ray

        # Ray workers do not see pytest's sys.path: ship this module's functions by value
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    done: dict[str, int] = {}
    failures = run_jobs(
        square,
        [("a", 2), ("b", -1), ("c", 3), ("d", -5)],
        executor=executor,
        workers=2,
        on_done=lambda name, r: done.__setitem__(name, r),
    )
    assert done == {"a": 4, "c": 9}
    assert [f.job for f in failures] == ["b", "d"]
    assert failures[0].error == "ValueError: negative: -1" and "Traceback" in failures[0].detail


def test_bad_executor_settings_are_one_line_input_errors() -> None:
    with pytest.raises(InputError, match="--executor: expected one of inprocess, local, ray"):
        run_jobs(square, [("a", 1)], executor="gpu")
    with pytest.raises(InputError, match="--workers: expected a whole number >= 1"):
        run_jobs(square, [("a", 1)], executor="local", workers=0)
    with pytest.raises(InputError, match="--address: a cluster address is only used by --executor ray"):
        run_jobs(square, [("a", 1)], executor="local", address="127.0.0.1:1")
    with pytest.raises(InputError, match="no Ray cluster answers at '127.0.0.1:1'"):
        run_jobs(square, [("a", 1)], executor="ray", address="127.0.0.1:1")
    assert available_cpus() >= 1
