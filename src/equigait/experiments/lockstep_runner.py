"""`--executor lockstep`: an experiment's runs in threads of this process, advanced together.

`workers` runs at a time (default: every unfinished run) each run its own `Pipeline` in a thread,
and their searches meet in one `optimise.lockstep.Lockstep`: each round, the generations of every
run of a horse are simulated as one batch on all the CPUs here (`Pipeline(nthread=...)`). A thread
that finishes a run takes the next unfinished one and stays in the lockstep; it leaves once none is
left. A run's result is bit for bit the one it has under any other executor (tested), a run that
raises is reported as under the others (its thread goes on to the next run), and a killed
experiment resumes as under the others: state lives in the run folders only.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from equigait.experiments.design import RunSpec
from equigait.jobs import Failure, available_cpus, failure_of
from equigait.optimise.lockstep import Lockstep


def run_lockstep(
    specs: Sequence[tuple[RunSpec, Path]],
    *,
    workers: int | None = None,
    nthread: int | None = None,
    on_done: Callable[[str, dict[str, Any]], None] | None = None,
) -> list[Failure]:
    """Run every (spec, run folder); the failures, in the order they happened. `nthread`: rollout threads of the shared simulations (default: the CPUs here)."""
    from equigait.optimise.pipeline import Pipeline

    threads = max(1, min(len(specs), workers or len(specs)))
    todo: queue.SimpleQueue[tuple[RunSpec, Path]] = queue.SimpleQueue()
    for item in specs:
        todo.put(item)
    meeting = Lockstep(threads)
    failures: list[Failure] = []
    done_lock = threading.Lock()
    cores = nthread or available_cpus()

    def worker() -> None:
        try:
            while True:
                try:
                    spec, folder = todo.get_nowait()
                except queue.Empty:
                    return
                try:
                    result = Pipeline(
                        spec.optimise_config(), folder, executor=meeting.client(), nthread=cores
                    ).run()
                except Exception as err:  # noqa: BLE001 - reported, and the others go on
                    with done_lock:
                        failures.append(failure_of(spec.run_id, err))
                    continue
                if on_done is not None:
                    with done_lock:
                        on_done(spec.run_id, result)
        finally:
            meeting.leave()

    pool = [threading.Thread(target=worker, name=f"lockstep-{i}", daemon=True) for i in range(threads)]
    for t in pool:
        t.start()
    for t in pool:
        t.join()
    return failures
