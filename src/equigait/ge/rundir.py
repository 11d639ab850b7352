"""A GE run in a directory: persistence observers, fresh-or-resumed opening, and `run_ge`.

The engine does no I/O; these observers, passed to `Engine.run`, write after every finished
generation (generation 0 included), in this order:

1. `CheckpointObserver`: ``checkpoint.json`` (`Engine.state()`, replaced atomically);
2. `StatsCsvObserver`: one row appended to ``stats.csv`` (and flushed);
3. `BestJsonObserver`: ``best.json`` (best so far, replaced atomically).

The checkpoint comes first, so a kill between two of them leaves a checkpoint one row ahead of
the CSV; `open_run` rewrites the CSV from the checkpoint's statistics when it resumes, so the CSV
always follows the checkpoint. A run killed at any moment and opened again with the same grammar,
parameters and seed continues from its last checkpoint and ends with exactly the result of an
uninterrupted run.

    engine, observers = open_run(grammar, params, seed, "runs/x", resume=True)
    result = engine.run(fitness, executor, observers=observers)
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from equigait.errors import InputError
from equigait.ge.checkpoint import CHECKPOINT_NAME, atomic_write_text, load_checkpoint, save_checkpoint
from equigait.ge.engine import Callback, Engine, FitnessFn, Observer, RunResult
from equigait.ge.executors import Executor
from equigait.ge.grammar import Grammar
from equigait.ge.params import GEParams
from equigait.ge.stats import GenerationStats, append_stats_csv, write_stats_csv

STATS_NAME = "stats.csv"
BEST_NAME = "best.json"


class CheckpointObserver:
    """Replaces `path` with the engine's full state after every generation."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def on_generation(self, engine: Engine, stats: GenerationStats) -> None:
        save_checkpoint(self.path, engine.state())


class StatsCsvObserver:
    """Keeps `path` as a CSV of the generation statistics: (re)written at once with the header
    and `rows` (the statistics so far, for a resumed run), then one row appended per generation."""

    def __init__(self, path: str | Path, rows: Sequence[GenerationStats] = ()) -> None:
        self.path = Path(path)
        write_stats_csv(self.path, rows)

    def on_generation(self, engine: Engine, stats: GenerationStats) -> None:
        append_stats_csv(self.path, stats)


class BestJsonObserver:
    """Replaces `path` with the best individual so far (generation, fitness, phenotype, genome)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def on_generation(self, engine: Engine, stats: GenerationStats) -> None:
        if engine.best is None:
            return
        fitness, phenotype, genome = engine.best
        doc = {
            "generation": engine.generation,
            "fitness": fitness,
            "phenotype": phenotype,
            "genome": list(genome),
        }
        atomic_write_text(self.path, json.dumps(doc, indent=1) + "\n")


def run_directory_observers(out_dir: str | Path, engine: Engine) -> list[Observer]:
    """The three persistence observers for `out_dir`, the CSV started from `engine`'s statistics."""
    d = Path(out_dir)
    return [
        CheckpointObserver(d / CHECKPOINT_NAME),
        StatsCsvObserver(d / STATS_NAME, engine.stats),
        BestJsonObserver(d / BEST_NAME),
    ]


def open_run(
    grammar: Grammar,
    params: GEParams,
    seed: int | None,
    out_dir: str | Path,
    *,
    resume: bool = False,
    seed_genomes: Sequence[Sequence[int]] = (),
) -> tuple[Engine, list[Observer]]:
    """The engine for the run in `out_dir` and the observers that persist it there.

    A directory with a checkpoint is resumed when `resume` is true (InputError if it was made
    with another grammar, parameters, seed or seed genomes) and refused otherwise; any other
    directory gets a fresh run (created if missing).
    """
    d = Path(out_dir)
    ck = d / CHECKPOINT_NAME
    if ck.exists():
        if not resume:
            raise InputError(
                "output directory already holds a GE run; resume it or choose another directory",
                source=str(d),
            )
        engine = Engine.from_state(
            grammar, params, load_checkpoint(ck), seed, seed_genomes=seed_genomes, where=str(ck)
        )
    else:
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(
                f"cannot create the output directory: {exc.strerror or exc}", source=str(d)
            ) from exc
        engine = Engine(grammar, params, seed, seed_genomes=seed_genomes)
    try:
        return engine, run_directory_observers(d, engine)
    except OSError as exc:
        raise InputError(f"cannot write the run's files: {exc.strerror or exc}", source=str(d)) from exc


def run_ge(
    grammar: Grammar,
    params: GEParams,
    fitness: FitnessFn,
    *,
    seed: int | None = None,
    out_dir: str | Path | None = None,
    resume: bool = False,
    executor: Executor | None = None,
    callbacks: Sequence[Callback] = (),
    observers: Sequence[Observer] = (),
    seed_genomes: Sequence[Sequence[int]] = (),
) -> RunResult:
    """One call: a run (persisted in `out_dir` if given, resumed from it if asked) to the end.
    `observers` run after the persistence ones."""
    persist: list[Observer] = []
    if out_dir is None:
        engine = Engine(grammar, params, seed, seed_genomes=seed_genomes)
    else:
        engine, persist = open_run(grammar, params, seed, out_dir, resume=resume, seed_genomes=seed_genomes)
    return engine.run(fitness, executor, callbacks, [*persist, *observers])
