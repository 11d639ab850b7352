"""Subprocess targets of the process tests (run as `python _targets.py WHAT ARGS`)."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path


def scribble(path: str) -> int:
    """A job that never ends: appends a line to `path` every 20 ms."""
    with open(path, "a") as fh:
        while True:
            fh.write(f"{os.getpid()}\n")
            fh.flush()
            time.sleep(0.02)


def main() -> None:
    from equigait.jobs import exclusive_dir, run_jobs

    what = sys.argv[1]
    if what == "hold":  # hold a folder's lock as `command`, then sleep until killed
        with exclusive_dir(Path(sys.argv[2]), sys.argv[3]):
            print("held", flush=True)
            time.sleep(600)
    elif what == "jobs":  # two never-ending jobs in local worker processes
        out = Path(sys.argv[2])
        run_jobs(scribble, [(n, str(out / f"{n}.log")) for n in ("a", "b")], executor="local", workers=2)


if __name__ == "__main__":
    main()
