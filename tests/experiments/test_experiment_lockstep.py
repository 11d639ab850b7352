"""`--executor lockstep`: the experiment's runs advanced together in threads, each round's batches
of one horse simulated as one; the results are those of the process-per-run executor, bit for bit."""

from __future__ import annotations

import json
import threading
from dataclasses import replace
from pathlib import Path

import pytest
from test_experiment_resume import _rows

from conftest import SMALL
from equigait.cli.main import main
from equigait.ge import Engine, load_params, parse_grammar
from equigait.optimise.calibration_data import data_path
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.default_walk import default_walk
from equigait.optimise.grammar_writer import gait_grammar
from equigait.optimise.lockstep import Lockstep
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.reporting import without_wall_times
from equigait.optimise.space import gait_space, joint_gains_to_channels

# the small design's model-I runs (as the resume test: run seeds depend only on model, approach and
# index, so they are the shared experiment's model-I runs), all four in the lockstep at once (SMALL
# says --workers 2)
LOCKSTEP = [a if a != "I,II" else "I" for a in SMALL]
LOCKSTEP = [*LOCKSTEP[: LOCKSTEP.index("--workers")], *LOCKSTEP[LOCKSTEP.index("--workers") + 2 :]]


def test_lockstep_experiment_equals_the_process_per_run_one(experiment: Path, tmp_path: Path) -> None:
    out = tmp_path / "lockstep"
    assert main(["experiment", "paper", "--out", str(out), *LOCKSTEP, "--executor", "lockstep"]) == 0
    assert _rows(out / "all_generations.csv") == _rows(experiment / "all_generations.csv", model="I")
    runs = sorted(p.name for p in (out / "runs").iterdir())
    assert len(runs) == 4 and set(runs) <= {p.name for p in (experiment / "runs").iterdir()}
    for name in runs:
        ours = json.loads((out / "runs" / name / "result.json").read_text())
        theirs = json.loads((experiment / "runs" / name / "result.json").read_text())
        assert without_wall_times(ours) == without_wall_times(theirs), name


def test_lockstep_simulates_the_runs_batches_as_one_and_scores_each_alone(tmp_path: Path) -> None:
    """Two runs of one horse (different fixed gains, so different fitness functions) post their
    generations; one simulation of both batches gives each the scores its fitness gives alone."""
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=8)
    pipe = Pipeline(
        OptimiseConfig(age_days=365.0, params=params, cycles=2.0, timestep=0.002), tmp_path / "run"
    )
    walk = default_walk(pipe.spec)
    k, b = joint_gains_to_channels(walk.kp, walk.kv)
    fits = [pipe.evaluator("gait", pipe.base_gait, k, b), pipe.evaluator("gait", pipe.base_gait, 0.9 * k, b)]
    grammar = parse_grammar(gait_grammar(gait_space(pipe.base_gait)))
    batches = [Engine(grammar, params, seed=s).ask()[:n] for s, n in ((3, 5), (4, 7))]
    alone = [f(p) for f, p in zip(fits, batches, strict=True)]

    meeting = Lockstep(2)
    got: dict[int, list[float]] = {}

    def run(i: int) -> None:
        got[i] = meeting.client().evaluate(fits[i], batches[i])
        meeting.leave()

    threads = [threading.Thread(target=run, args=(i,)) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert got[0] == alone[0] and got[1] == alone[1]  # bit for bit
    assert meeting.stats.rounds == 1 and meeting.stats.batch_sizes == [12]  # one simulation of 5 + 7
    assert fits[1](batches[0]) != alone[0]  # the two fitness functions differ


def test_a_run_whose_batch_fails_raises_alone() -> None:
    meeting = Lockstep(1)

    def broken(phenotypes: list[str]) -> list[float]:
        raise ValueError("no such gait")

    with pytest.raises(ValueError, match="no such gait"):
        meeting.evaluate(broken, ["x"])
    assert meeting.evaluate(lambda ps: [float(len(p)) for p in ps], ["ab", "c"]) == [2.0, 1.0]
