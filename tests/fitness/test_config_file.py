"""`--fitness FILE`: weights a user can edit, validated, recorded in the run's configuration."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from equigait.cli.main import main
from equigait.errors import InputError
from equigait.experiments.design import ExperimentConfig, run_specs
from equigait.fitness import GaitFitnessConfig
from equigait.fitness.config_file import FitnessConfigs, load_fitness
from equigait.herd.config import HerdConfig


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "fitness.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_file_overrides_defaults_and_round_trips(tmp_path: Path) -> None:
    f = load_fitness(
        _write(
            tmp_path,
            "[gait]\nw_slip = 2.0\nfootfall_phases = { LF = 0.3, RF = 0.8, LH = 0.0, RH = 0.5 }\n[sd]\nw_energy = 0.05\n",
        )
    )
    assert f.gait.w_slip == 2.0 and f.gait.footfall_phases == (0.3, 0.8, 0.0, 0.5)
    assert f.gait.w_planted == GaitFitnessConfig().w_planted  # untouched keys keep their defaults
    assert f.sd.w_energy == 0.05
    assert FitnessConfigs.from_json(json.loads(json.dumps(f.to_json())), source="x") == f
    assert load_fitness(None) == FitnessConfigs()


def test_duty_factor_froude_reads_and_round_trips(tmp_path: Path) -> None:
    f = load_fitness(_write(tmp_path, '[gait]\nduty_factor = "froude"\nw_duty = 1.0\n'))
    assert f.gait.duty_factor is None and f.gait.w_duty == 1.0  # the paper's weights, Froude target
    record = json.loads(json.dumps(f.to_json()))
    assert "duty_factor" not in record["gait"]  # as recorded before 2026-12-23: old herds resume
    assert FitnessConfigs.from_json(record, source="x") == f
    assert FitnessConfigs.from_json(record, source="x", recorded=False).gait.duty_factor == 0.62
    assert load_fitness(_write(tmp_path, "[gait]\nduty_factor = 0.6\n")).gait.duty_factor == 0.6
    with pytest.raises(InputError, match=r'gait.duty_factor: expected a number in \(0, 1\) or "froude"'):
        load_fitness(_write(tmp_path, '[gait]\nduty_factor = "walk"\n'))


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[gait]\nw_slipp = 1\n", "gait.w_slipp: unknown key"),
        ("[gait]\nw_slip = -1\n", "gait.w_slip"),
        ("[walk]\nx = 1\n", "walk: unknown table"),
        ("[gait\n", "not valid TOML"),
    ],
)
def test_bad_files_name_the_key(tmp_path: Path, text: str, needle: str) -> None:
    with pytest.raises(InputError, match=needle.split(":")[0]) as err:
        load_fitness(_write(tmp_path, text))
    assert needle in str(err.value) and "fitness.toml" in str(err.value)


def test_herd_and_experiment_carry_the_weights(tmp_path: Path) -> None:
    f = load_fitness(_write(tmp_path, "[gait]\nw_straight = 3.0\n"))
    herd = HerdConfig(count=2, ages=(200.0, 400.0), fitness=f)
    cfg = herd.optimise_config(herd.horses()[0])
    assert cfg.gait_fitness.w_straight == 3.0
    assert herd.to_json()["fitness"]["gait"]["w_straight"] == 3.0
    assert "fitness" not in HerdConfig(count=2, ages=(200.0, 400.0)).to_json()  # old herds resume
    exp = ExperimentConfig(runs=1, fitness=f)
    spec = run_specs(exp)[0]
    assert spec.optimise_config().gait_fitness.w_straight == 3.0
    assert type(spec).from_json(json.loads(json.dumps(spec.to_json()))) == spec
    assert "fitness" not in run_specs(ExperimentConfig(runs=1))[0].to_json()


def test_optimise_records_the_weights_in_config_json(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    f = _write(tmp_path, "[gait]\nw_load = 2.5\n")
    out = tmp_path / "run"
    code = main(
        ["optimise", "--age", "300", "--out", str(out), "--generations", "1", "--population", "4",
         "--cycles", "2", "--validation-cycles", "3", "--selection-candidates", "4", "--fitness", str(f)]
    )  # fmt: skip
    assert code == 0, capsys.readouterr().err
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["gait_fitness"]["w_load"] == 2.5
    assert (
        main(
            [
                "optimise",
                "--age",
                "300",
                "--out",
                str(tmp_path / "r2"),
                "--fitness",
                str(tmp_path / "none.toml"),
            ]
        )
        == 2
    )
