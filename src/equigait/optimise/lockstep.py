"""Runs advanced in lockstep: every run's generation is asked, one large batch is simulated, each
run is told (the throughput issue's runner; the shape an accelerator backend wants).

Each run is an ordinary `Pipeline` in a thread of its own, given `Lockstep.client()` as its
executor: its searches post their batch there and wait. Once every run still going has posted (or
finished), the last to post simulates for all of them: batches that share a simulator (the same
horse, `SimConfig` and scoring floors; s-d and gait phases alike, as both only set each candidate's
gait and gains) become one `simulate` call, and each run scores its own slice with its own fitness.
A candidate's metrics depend on its own samples only (`BatchSimulator.schedule`), so every score,
and so every run, is bit for bit what the run computes alone, whatever the runs beside it.
A batch of another kind of fitness is scored by itself, by the thread that simulates.

Everything else a run does (its range sweep, the final selection, writing its folder) runs in its
own thread, one simulation at a time (`evaluate._SIMULATORS`), while the others wait or work.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from equigait.optimise.evaluate import Candidate, PhenotypeFitness
from equigait.physics.metrics_types import slice_metrics

Fitness = Callable[[Sequence[str]], Sequence[float]]


@dataclass
class _Request:
    fitness: Fitness
    phenotypes: list[str]
    result: list[float] | BaseException | None = None


@dataclass
class LockstepStats:
    """What the runner did: simulate calls and the candidates in each (for the throughput figures)."""

    rounds: int = 0
    batch_sizes: list[int] = field(default_factory=list)


class Lockstep:
    """The meeting point of `runs` runs; each run calls `leave()` once it is done (or has failed)."""

    def __init__(self, runs: int) -> None:
        if runs < 1:
            raise ValueError(f"runs must be >= 1, got {runs}")
        self._active = runs
        self._waiting: list[_Request] = []
        self._cond = threading.Condition()
        self.stats = LockstepStats()

    def leave(self) -> None:
        with self._cond:
            self._active -= 1
            if self._waiting and len(self._waiting) >= self._active:
                self._serve()

    def client(self) -> LockstepClient:
        return LockstepClient(self)

    def evaluate(self, fitness: Fitness, phenotypes: Sequence[str]) -> list[float]:
        request = _Request(fitness, list(phenotypes))
        with self._cond:
            self._waiting.append(request)
            if len(self._waiting) >= self._active:
                self._serve()
            while request.result is None:
                self._cond.wait()
        if isinstance(request.result, BaseException):
            raise request.result
        return request.result

    def _serve(self) -> None:
        """Score every waiting request (the lock is held: every other run is waiting or working)."""
        requests, self._waiting = self._waiting, []
        self.stats.rounds += 1
        for group in _groups(requests):
            try:
                _score_group(group, self.stats)
            except Exception as exc:  # noqa: BLE001 - handed to each run of the group, which raises it
                for r in group:
                    if r.result is None:
                        r.result = exc
        self._cond.notify_all()


@dataclass(frozen=True)
class LockstepClient:
    """The executor a run's searches are given (the GE `Executor` protocol)."""

    lockstep: Lockstep

    def evaluate(self, fitness: Fitness, phenotypes: Sequence[str]) -> list[float]:
        return self.lockstep.evaluate(fitness, phenotypes)

    def close(self) -> None:
        """The lockstep belongs to the runner, which closes nothing: runs leave it."""


def _key(fitness: Fitness) -> tuple[Any, ...] | None:
    """Requests with the same key are simulated as one batch; None: scored alone."""
    if type(fitness) is not PhenotypeFitness:
        return None
    return (fitness.horse, fitness.sim, fitness.score_frictions, fitness.score_start_ramps)


def _groups(requests: list[_Request]) -> list[list[_Request]]:
    groups: dict[Any, list[_Request]] = {}
    alone: list[list[_Request]] = []
    for r in requests:
        key = _key(r.fitness)
        if key is None or not r.phenotypes:
            alone.append([r])
        else:
            groups.setdefault(key, []).append(r)
    return list(groups.values()) + alone


def _score_group(group: list[_Request], stats: LockstepStats) -> None:
    """Set each request's result to what its fitness returns for its phenotypes
    (PhenotypeFitness.__call__), from one simulation of all the group's candidates per scored run. A
    request whose phenotypes do not decode gets its own error; the others go on."""
    first = group[0].fitness
    if _key(first) is None or not group[0].phenotypes:
        group[0].result = [float(v) for v in first(group[0].phenotypes)]
        return
    decoded: list[tuple[_Request, PhenotypeFitness, list[Candidate]]] = []
    for r in group:
        f: PhenotypeFitness = r.fitness  # type: ignore[assignment]
        try:
            decoded.append((r, f, [f.candidate(p) for p in r.phenotypes]))
        except Exception as exc:  # noqa: BLE001 - that run raises it, as it would alone
            r.result = exc
    if not decoded:
        return
    candidates = [c for _, _, cs in decoded for c in cs]
    bounds = np.cumsum([0] + [len(cs) for _, _, cs in decoded])
    lead = decoded[0][1]
    per_floor = []
    for sim in lead.scored_sims():  # each floor from each start (one, the nominal, by default)
        metrics = lead.simulate(candidates, sim_config=sim).metrics
        stats.batch_sizes.append(len(candidates))
        per_floor.append(
            [
                f.score(slice_metrics(metrics, int(a), int(b)))
                for (_, f, _), a, b in zip(decoded, bounds, bounds[1:], strict=False)
            ]
        )
    for i, (r, _, _) in enumerate(decoded):
        r.result = [float(v) for v in np.max(np.stack([floor[i] for floor in per_floor]), axis=0)]
