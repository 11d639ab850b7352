"""A small real experiment writes the tidy CSV, the figures, summary.json and a self-contained report."""

from __future__ import annotations

import base64
import csv
import html
import json
import re
from dataclasses import replace
from pathlib import Path

import pytest

from conftest import SMALL, SMALL_CANDIDATES
from equigait.cli.main import main
from equigait.errors import InputError
from equigait.experiments.collect import COLUMNS
from equigait.experiments.design import ExperimentConfig, RunSpec, run_seed, run_specs
from equigait.experiments.figures import FIGURES
from equigait.experiments.report import accounting
from equigait.experiments.runner import prepare
from equigait.optimise.config import (
    LEGACY_SELECTION_CANDIDATES,
    LEGACY_VALIDATION_CYCLES,
    VALIDATION_CYCLES,
    phase_seed,
)
from equigait.optimise.selection import FINE_CHECKED


def test_csv_has_one_row_per_generation_of_every_phase(experiment: Path) -> None:
    manifest = json.loads((experiment / "manifest.json").read_text())
    with open(experiment / "all_generations.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames or ()) == COLUMNS
        rows = list(reader)
    assert len(manifest["runs"]) == 8
    for run in manifest["runs"]:
        mine = [
            r
            for r in rows
            if (r["model"], r["approach"], r["run"]) == (run["model"], run["approach"], str(run["run"]))
        ]
        assert {r["seed"] for r in mine} == {str(run["seed"])}
        phases = 2 if run["approach"] == "sequential" else 1
        assert len(mine) == phases * 3  # generations 0, 1, 2 of each phase
        assert [int(r["step"]) for r in mine] == list(range(len(mine)))
        evals = [int(r["run_evaluations"]) for r in mine]
        assert evals == sorted(evals) and evals[-1] == sum(int(r["evaluations"]) for r in mine)
        result = json.loads((experiment / "runs" / run["run_id"] / "result.json").read_text())
        assert result["seed"] == run["seed"]
        assert [p["name"] for p in result["phases"]] == list(dict.fromkeys(r["phase"] for r in mine))


def test_report_is_self_contained_with_figures_and_claims(experiment: Path) -> None:
    text = (experiment / "report.html").read_text()
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(images) == len(FIGURES)
    for data in images:
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    assert not re.search(r"<(script|link)\b", text)
    assert not re.search(r"(src|href)=\"(https?:)?//", text)
    summary = json.loads((experiment / "summary.json").read_text())
    assert len(summary["claims"]) == 6
    for claim in summary["claims"]:
        assert claim["held"] in (True, False, None)
        assert claim["claim"].replace("'", "&#x27;") in text
    for name in FIGURES:
        assert (experiment / name).read_bytes()[:4] == b"\x89PNG"
    assert summary["runs_finished"] == summary["runs_total"] == 8
    assert set(summary["averaged_sd"]) == {"I", "II"}
    # The method section states the final selection the runs went through, and how it is counted.
    assert html.escape(accounting(SMALL_CANDIDATES)) in text
    for words in (
        f"{SMALL_CANDIDATES} best distinct phenotypes",
        "friction 0.6",
        "kicks of ±0.1 m/s",
        "pushes of ±300 N",
        f"The {FINE_CHECKED} leaders are then re-run at those of the timesteps 1 ms and 0.5 ms that are "
        "finer than the run's own (0.5 ms at the 1 ms default)",
        "the one passing the most conditions is kept, ties going to the best validation fitness",
        "the selection's validation runs",
        "Each walk check the nominal validation run passes",
        "started from standing over 0.25 and over 1 cycles instead of 0.5",
    ):
        assert words in accounting(SMALL_CANDIDATES), words


def test_claims_with_two_runs_are_not_testable(experiment: Path) -> None:
    # 2 v 2 runs: the smallest possible one-sided U-test p is 1/6 > 0.05, so no claim can be decided.
    summary = json.loads((experiment / "summary.json").read_text())
    by_id = {c["id"]: c for c in summary["claims"]}
    assert by_id["1_sequential_beats_parallel"]["held"] is None
    assert by_id["1_sequential_beats_parallel"]["statistics"]["model I"]["min_possible_p"] == 1 / 6
    assert "too few runs" in by_id["1_sequential_beats_parallel"]["note"]
    assert by_id["4_equal_time_no_catch_up"]["held"] is None  # the series is not in this design


def test_changed_configuration_is_refused(experiment: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    before = (experiment / "manifest.json").read_text()
    args = [a if a != "2" or i != SMALL.index("--generations") + 1 else "3" for i, a in enumerate(SMALL)]
    capsys.readouterr()
    assert main(["experiment", "paper", "--out", str(experiment), *args]) == 2
    err = capsys.readouterr().err
    assert "another configuration" in err and "generations" in err and str(experiment) in err
    assert (experiment / "manifest.json").read_text() == before


def test_run_seeds_are_recorded_distinct_and_independent_of_the_design() -> None:
    big = run_specs(ExperimentConfig(runs=3))
    small = run_specs(ExperimentConfig(models=("II",), approaches=("parallel",), runs=2))
    assert len({s.seed for s in big}) == len(big)
    seeds = {s.run_id: s.seed for s in big}
    assert all(seeds[s.run_id] == s.seed == run_seed(1, "II", "parallel", s.run) for s in small)
    assert run_seed(2, "I", "sequential", 1) != run_seed(1, "I", "sequential", 1)
    # every phase seed the pipeline derives from a run seed is one pycma (numpy legacy seeding) takes
    assert all(
        phase_seed(s.seed, i) < 2**32 - 1 for s in run_specs(ExperimentConfig(runs=30)) for i in range(4)
    )


def test_bad_options_are_one_line_errors_before_anything_is_written(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "x"
    for bad, field in (
        (["--approaches", "sequential,serial"], "--approaches"),
        (["--models", "III"], "--models"),
        (["--executor", "slurm"], "--executor"),
        (["--sweep-steps", "8"], "--sweep-steps"),
        (["--address", "localhost:1"], "--address"),
        (["--validation-cycles", "2"], "--validation-cycles"),  # the selection kicks at cycle 2
        (["--validation-cycles", "1e9"], "--validation-cycles"),
    ):
        capsys.readouterr()
        assert main(["experiment", "paper", "--out", str(out), *bad]) == 2
        err = capsys.readouterr().err
        assert field in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_failing_run_does_not_stop_the_others(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "exp"
    broken = out / "runs" / "II_parallel_1"
    broken.mkdir(parents=True)
    (broken / "config.json").write_text("{}")  # another run's directory: the pipeline refuses it
    args = ["--runs", "2", "--models", "II", "--approaches", "parallel", "--generations", "1", "--population", "4",
            "--cycles", "2", "--validation-cycles", "3", "--sweep-steps", "2,2", "--executor", "inprocess",
            "--seed", "2"]  # fmt: skip
    capsys.readouterr()
    assert main(["experiment", "paper", "--out", str(out), *args]) == 1
    err = capsys.readouterr().err
    assert "II_parallel_1 failed" in err and "another configuration" in err
    assert "II_parallel_1" in (out / "failures.log").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["runs_finished"], summary["runs_total"]) == (1, 2)
    assert [r["run_id"] for r in summary["runs"]] == ["II_parallel_2"]


def test_validation_cycles_reach_every_run(experiment: Path) -> None:
    # SMALL gives --validation-cycles 3: the manifest records it and every run's pipeline used it
    manifest = json.loads((experiment / "manifest.json").read_text())
    assert manifest["config"]["validation_cycles"] == 3.0
    for run in manifest["runs"]:
        assert run["validation_cycles"] == 3.0
        folder = experiment / "runs" / run["run_id"]
        assert json.loads((folder / "config.json").read_text())["validation_cycles"] == 3.0
        assert json.loads((folder / "result.json").read_text())["validation_cycles"] == 3.0


def test_a_manifest_from_before_validation_cycles_still_resumes(tmp_path: Path) -> None:
    # experiments made before the options ran the then defaults, 10 cycles and 8 candidates, and
    # did not name them
    old = ExperimentConfig(
        runs=1,
        models=("I",),
        approaches=("sequential",),
        validation_cycles=LEGACY_VALIDATION_CYCLES,
        selection_candidates=LEGACY_SELECTION_CANDIDATES,
    )
    specs = prepare(old, tmp_path / "exp")
    manifest = json.loads((tmp_path / "exp" / "manifest.json").read_text())
    for key in ("validation_cycles", "selection_candidates"):
        assert key not in manifest["config"]
        assert all(key not in r for r in manifest["runs"])
    assert prepare(old, tmp_path / "exp") == specs  # the same command resumes it
    old_spec = RunSpec.from_json(manifest["runs"][0])
    assert old_spec.optimise_config().validation_cycles == LEGACY_VALIDATION_CYCLES == 10.0
    assert old_spec.optimise_config().selection_candidates == LEGACY_SELECTION_CANDIDATES == 8
    with pytest.raises(InputError, match="another configuration.*selection_candidates"):
        prepare(replace(old, selection_candidates=24), tmp_path / "exp")
    # today's default (20 cycles) is written, and is another configuration for the old folder
    default = replace(old, validation_cycles=VALIDATION_CYCLES)
    assert VALIDATION_CYCLES == 20.0
    with pytest.raises(InputError, match="another configuration.*validation_cycles"):
        prepare(default, tmp_path / "exp")
    shorter = replace(old, validation_cycles=3.0)
    with pytest.raises(InputError, match="another configuration.*validation_cycles"):
        prepare(shorter, tmp_path / "exp")
    for spec in run_specs(default) + run_specs(shorter):
        back = RunSpec.from_json(json.loads(json.dumps(spec.to_json())))
        assert back == spec and back.optimise_config().validation_cycles == spec.validation_cycles


def test_a_run_started_on_other_default_weights_is_refused(tmp_path: Path) -> None:
    """The manifest of a design without --fitness does not record the weights (the documented
    defaults); a run folder does. Resumed after the defaults changed, the experiment would score
    its new runs on other weights than its finished ones: refused, naming the run and the key."""
    from equigait.experiments.runner import _check_started_fitness, run_experiment
    from equigait.fitness.gait_fitness import GaitFitnessConfig

    config = ExperimentConfig(runs=1, models=("II",), approaches=("parallel",))
    out = tmp_path / "exp"
    specs = prepare(config, out)
    folder = out / "runs" / specs[0].run_id
    folder.mkdir(parents=True)
    same = specs[0].optimise_config()
    (folder / "config.json").write_text(json.dumps(same.to_json()))
    _check_started_fitness(out, specs)  # started on the weights this design gives: resumes
    other = replace(same, gait_fitness=replace(GaitFitnessConfig(), w_distance=2.5))
    (folder / "config.json").write_text(json.dumps(other.to_json()))
    with pytest.raises(InputError, match=r"gait_fitness\.w_distance: this run was started with 2\.5") as err:
        run_experiment(config, out, runner="inprocess")
    assert str(folder / "config.json") in str(err.value)
    assert not (out / "summary.json").exists()  # refused before any run went on
