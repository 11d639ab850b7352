"""An experiment's runs can score their candidates on other floors and starts, as optimise and herd do
(`--score-frictions`, `--score-start-ramps`): recorded in manifest.json and every run's config.json,
said in the report's method paragraph, and absent from manifests made before the settings."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from equigait.cli.main import main
from equigait.errors import InputError
from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
from equigait.experiments.report import accounting

TINY = [
    "--runs", "1",
    "--models", "II",
    "--approaches", "sequential",
    "--generations", "1",
    "--population", "4",
    "--cycles", "2",
    "--validation-cycles", "3",
    "--selection-candidates", "2",
    "--sweep-steps", "2,2",
    "--executor", "inprocess",
    "--seed", "1",
    "--timestep", "0.002",
]  # fmt: skip


def test_the_scored_conditions_reach_every_run_and_old_manifests_read_without_them() -> None:
    plain = ExperimentConfig(runs=1, models=("I",), approaches=("sequential",))
    assert "score_frictions" not in plain.to_json() and "score_start_ramps" not in plain.to_json()
    old = run_specs(plain)[0].to_json()
    assert "score_frictions" not in old
    assert RunSpec.from_json(old).optimise_config().score_frictions == ()

    scored = replace(plain, score_frictions=(0.6,), score_start_ramps=(0.5, 1.0), selection_start_ramps=())
    manifest = json.loads(json.dumps(scored.to_json()))
    assert manifest["score_frictions"] == [0.6] and manifest["score_start_ramps"] == [0.5, 1.0]
    # the scored 1-cycle start is the selection's other start, so its rule is recorded
    assert manifest["selection_start_same_walk"] is True
    spec = run_specs(scored)[0]
    assert RunSpec.from_json(json.loads(json.dumps(spec.to_json()))) == spec
    cfg = spec.optimise_config()
    assert (cfg.score_frictions, cfg.score_start_ramps) == ((0.6,), (0.5, 1.0))
    assert {"friction": 0.6} in cfg.selection_conditions()


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"score_frictions": (0.0,)}, "ExperimentConfig.score_frictions"),
        ({"score_start_ramps": (1.5,)}, "ExperimentConfig.score_start_ramps"),  # 1.5 + 0.5 >= 2 cycles
    ],
)
def test_bad_scored_conditions_name_their_field(change: dict, field: str) -> None:
    with pytest.raises(InputError) as e:
        ExperimentConfig(runs=1, models=("I",), approaches=("sequential",), cycles=2.0, **change)
    assert e.value.source == field


@pytest.mark.parametrize(("flag", "value"), [("--score-frictions", "0.6,x"), ("--score-start-ramps", "1.5")])
def test_bad_scored_conditions_on_the_command_line_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str, value: str
) -> None:
    out = tmp_path / "e"
    assert main(["experiment", "paper", "--out", str(out), *TINY, flag, value]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and flag in err, err
    assert not out.exists()


def test_the_method_paragraph_says_what_the_searches_scored() -> None:
    assert "Every search scored" not in accounting(4)
    text = accounting(4, score_frictions=(0.6, 1.2), score_start_ramps=(1.0,))
    assert "on floors of friction 0.6, 1.2 (the nominal floor: 0.8)" in text
    assert "ramped in over 1 cycles (the nominal start: 0.5)" in text


def test_a_small_experiment_scores_its_runs_on_the_other_floor(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Real MuJoCo, one tiny run: the run's own config.json holds the floor and the start, its final
    selection checks them, and the same folder refuses the design without them."""
    out = tmp_path / "e"
    scored = [*TINY, "--score-frictions", "0.6", "--score-start-ramps", "0.25"]
    assert main(["experiment", "paper", "--out", str(out), *scored]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["score_frictions"] == [0.6]
    (run,) = manifest["runs"]
    config = json.loads((out / "runs" / run["run_id"] / "config.json").read_text())
    assert (config["score_frictions"], config["score_start_ramps"]) == ([0.6], [0.25])
    selection = json.loads(
        (out / "runs" / run["run_id"] / "phases" / "1_gait" / "selection.json").read_text()
    )
    conditions = [c for c in selection["conditions"] if isinstance(c, dict)]
    assert {"friction": 0.6} in conditions
    assert any(c.get("ramp_cycles") == 0.25 for c in conditions)
    assert "on floors of friction 0.6" in (out / "report.html").read_text()
    capsys.readouterr()
    assert main(["experiment", "paper", "--out", str(out), *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "score_frictions" in err, err
