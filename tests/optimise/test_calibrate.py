"""Base-model calibration regenerates loadable calibration files (tiny budget, real simulation)."""

from __future__ import annotations

from pathlib import Path

from equigait.cli.main import main
from equigait.optimise.calibration_data import load_base_gait, load_base_range


def test_calibrate_writes_a_base_range_and_gait_the_pipeline_can_load(tmp_path: Path) -> None:
    out = tmp_path / "cal"
    argv = [
        "calibrate",
        "--out",
        str(out),
        "--rounds",
        "2",
        "--generations",
        "1",
        "--population",
        "4",
        "--cycles",
        "2",
    ]
    assert main(argv) == 0
    base_range = load_base_range(out / "sd_base_range.toml")
    lo, hi = base_range.k_multiplier
    assert 0.25 <= lo < hi <= 8.0
    gait = load_base_gait(out / "base_gait.toml")
    assert gait.name == "base_gait" and gait.period_s > 0
    assert (out / "calibration.json").is_file()
    assert (out / "grammars" / "gait_1.bnf").is_file() and (out / "grammars" / "gait_2.bnf").is_file()
    # rerun: finished phases are not redone, files are the same
    before = (out / "base_gait.toml").read_text()
    assert main(argv) == 0
    assert (out / "base_gait.toml").read_text() == before
