"""The friction cone as a run setting: recorded where the run is, carried from a calibration through
a search to the delivered model, and refused where the calibration was made on another cone."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import pytest

from equigait.cli.main import main
from equigait.errors import InputError
from equigait.ge import GEParams
from equigait.herd import HerdConfig
from equigait.optimise.calibration_data import data_path, load_base_range
from equigait.optimise.config import OptimiseConfig

TINY = ["--generations", "1", "--population", "4", "--cycles", "2", "--validation-cycles", "3"]


def test_the_config_writes_the_cone_only_when_it_is_not_the_old_default() -> None:
    plain = OptimiseConfig(age_days=365.0, params=GEParams())
    elliptic = OptimiseConfig(age_days=365.0, params=GEParams(), cone="elliptic")
    assert "cone" not in plain.to_json()  # run folders made before the setting still match
    assert elliptic.to_json()["cone"] == "elliptic"
    assert OptimiseConfig.from_json(elliptic.to_json()) == elliptic
    assert OptimiseConfig.from_json(plain.to_json()).cone == "pyramidal"
    with pytest.raises(InputError, match="--cone"):
        OptimiseConfig(age_days=365.0, params=GEParams(), cone="round")
    herd = HerdConfig(count=1, ages=(300.0, 300.0), cone="elliptic")
    assert (
        herd.to_json()["cone"] == "elliptic"
        and "cone" not in HerdConfig(count=1, ages=(300.0, 300.0)).to_json()
    )
    assert herd.optimise_config(herd.horses()[0]).cone == "elliptic"


def test_a_calibration_is_used_only_on_the_cone_it_was_made_on(tmp_path: Path) -> None:
    assert load_base_range(cone="pyramidal") == load_base_range()  # the shipped one: pyramidal (no record)
    with pytest.raises(InputError, match=r"sd_base_range.toml: calibration.cone: .* made on the pyramidal"):
        load_base_range(cone="elliptic")
    p = tmp_path / "sd_base_range.toml"
    p.write_text(data_path("sd_base_range.toml").read_text(encoding="utf-8") + 'cone = "elliptic"\n')
    assert load_base_range(p, cone="elliptic") == load_base_range()
    with pytest.raises(InputError, match="made on the elliptic"):
        load_base_range(p, cone="pyramidal")
    p.write_text(data_path("sd_base_range.toml").read_text(encoding="utf-8") + 'cone = "round"\n')
    with pytest.raises(InputError, match="calibration.cone: expected one of pyramidal, elliptic"):
        load_base_range(p)


@pytest.mark.parametrize("command", ["optimise", "herd"])
def test_a_search_on_another_cone_than_its_calibration_is_refused_before_anything_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    out = tmp_path / "run"
    args = ["--age", "365"] if command == "optimise" else ["--count", "1", "--ages", "365"]
    assert main([command, *args, "--cone", "elliptic", "--out", str(out), *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "calibration.cone" in err and "--cone pyramidal" in err, err
    assert not out.exists()
    assert main(["optimise", "--age", "365", "--cone", "round", "--out", str(out)]) == 2
    assert "--cone: expected one of pyramidal, elliptic" in capsys.readouterr().err


def test_an_elliptic_calibration_carries_its_cone_to_the_search_and_the_delivered_model(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cal, run = tmp_path / "cal", tmp_path / "run"
    assert main(["calibrate", "--out", str(cal), "--rounds", "1", "--cone", "elliptic", *TINY]) == 0
    assert 'cone = "elliptic"' in (cal / "sd_base_range.toml").read_text(encoding="utf-8")
    assert json.loads((cal / "calibration.json").read_text())["cone"] == "elliptic"
    assert json.loads((cal / "config.json").read_text())["cone"] == "elliptic"
    argv = ["optimise", "--age", "365", "--calibration", str(cal), "--out", str(run), *TINY]
    assert main([*argv, "--sweep", "2x2", "--selection-candidates", "2"]) == 2  # pyramidal by default
    assert "made on the elliptic" in capsys.readouterr().err
    assert main([*argv, "--sweep", "2x2", "--selection-candidates", "2", "--cone", "elliptic"]) == 0
    assert json.loads((run / "config.json").read_text())["cone"] == "elliptic"
    assert json.loads((run / "result.json").read_text())["cone"] == "elliptic"
    model = mujoco.MjModel.from_xml_path(str(run / "model.xml"))  # the delivered model (herd/deliver.py)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert "--cone elliptic" in capsys.readouterr().err  # the "play it" line replays the run's cone
