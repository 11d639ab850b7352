"""Delivery of optimise runs: model.xml + motion.npz, idempotent, remade when the run changes."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from equigait.cli.main import main
from equigait.errors import InputError
from equigait.export.motion_io import load_run
from equigait.gait.io import load_gait, save_gait
from equigait.herd import prepare_run
from equigait.herd.deliver import is_prepared


def test_optimise_run_dirs_export_and_render_directly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = tmp_path / "run"
    args = ["optimise", "--age", "300", "--generations", "1", "--population", "4", "--cycles", "2",
            "--validation-cycles", "3", "--selection-candidates", "4"]  # fmt: skip
    assert main([*args, "--out", str(run)]) == 0
    model, motion = load_run(run)
    result = json.loads((run / "result.json").read_text())
    assert motion.horse_id == "horse_300d" and motion.metadata["age_days"] == 300
    assert motion.metadata["mean_speed_mps"] == result["validation"]["speed_mps"]
    # The clip keeps the gait's period as simulated; its own period is a whole number of frames.
    period = load_gait(run / "best_gait.toml").period_s
    assert motion.metadata["simulated_period_s"] == period
    assert abs(motion.period_s - period) <= 0.5 / motion.fps + 1e-12
    assert motion.period_s * motion.fps == pytest.approx(round(period * motion.fps), abs=1e-9)
    # steady state: the cycle starts after the warm-up cycle, not in the start-up ramp
    assert motion.metadata["cycle_start_s"] >= motion.period_s
    capsys.readouterr()
    assert main(["export", str(run), "--formats", "glb,csv"]) == 0
    assert (run / "horse_300d.glb").is_file() and (run / "horse_300d.csv").is_file()


def test_prepare_run_is_idempotent_and_follows_the_run(
    tmp_path: Path, herd_dir: Path, manifest: dict
) -> None:
    run = tmp_path / "run"
    shutil.copytree(herd_dir / manifest["horses"][0]["run_dir"], run)
    hid = manifest["horses"][0]["id"]
    assert is_prepared(run, hid)
    stamp = (run / "motion.npz").stat().st_mtime_ns
    prepare_run(run, horse_id=hid)
    assert (run / "motion.npz").stat().st_mtime_ns == stamp
    # the run's best gait changes: the motion is made again from it
    gait = load_gait(run / "best_gait.toml")
    save_gait(replace(gait, period_s=gait.period_s * 1.1), run / "best_gait.toml")
    assert not is_prepared(run, hid)
    prepare_run(run, horse_id=hid)
    _, motion = load_run(run)
    assert motion.metadata["simulated_period_s"] == pytest.approx(gait.period_s * 1.1)
    assert is_prepared(run, hid)


def test_an_unfinished_run_is_an_input_error(tmp_path: Path, herd_dir: Path, manifest: dict) -> None:
    run = tmp_path / "run"
    shutil.copytree(herd_dir / manifest["horses"][0]["run_dir"], run)
    (run / "result.json").unlink()
    with pytest.raises(InputError, match="no result.json: not a finished optimise run"):
        prepare_run(run)


def test_two_identical_runs_export_identical_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The same command twice: different wall times in result.json, the same bytes delivered."""
    args = ["optimise", "--age", "400", "--generations", "1", "--population", "4", "--cycles", "2",
            "--validation-cycles", "3", "--selection-candidates", "4"]  # fmt: skip
    runs = [tmp_path / "a", tmp_path / "b"]
    for run in runs:
        assert main([*args, "--out", str(run)]) == 0
        assert main(["export", str(run), "--formats", "glb,csv"]) == 0
    capsys.readouterr()
    walls = [json.loads((run / "result.json").read_text())["wall_s"] for run in runs]
    assert (runs[0] / "result.json").read_bytes() != (runs[1] / "result.json").read_bytes(), walls
    for name in ("motion.npz", "model.xml", "horse_400d.glb", "horse_400d.csv"):
        assert (runs[0] / name).read_bytes() == (runs[1] / name).read_bytes(), name
    # ... and the digest still follows what determines the motion: a changed s-d file remakes it
    digest = load_run(runs[0])[1].metadata["source_digest"]
    sd = runs[0] / "best_sd.toml"
    sd.write_text(sd.read_text().replace("k = ", "k = 1", 1))
    assert not is_prepared(runs[0], "horse_400d")
    prepare_run(runs[0])
    assert load_run(runs[0])[1].metadata["source_digest"] != digest
