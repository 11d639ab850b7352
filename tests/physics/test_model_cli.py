"""`equigait model`: MJCF file, table, JSON, and one-line errors with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import pytest

from equigait.anatomy import build_spec, names
from equigait.cli.main import main


def test_json_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["model", "--age", "300", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("mass_kg", "hip_height_m", "withers_height_m", "segments"):
        assert key in out
    spec = build_spec(300)
    assert out["mass_kg"] == pytest.approx(spec.mass_kg)
    assert [s["name"] for s in out["segments"]] == list(names.body_names())


def test_writes_mjcf_and_prints_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "horse.xml"
    assert main(["model", "--age", "300", "--out", str(path), "--conformation", "height=1.05,mass=0.95"]) == 0
    text = capsys.readouterr().out
    assert "hip height" in text and "left_hind_thigh" in text
    model = mujoco.MjModel.from_xml_path(str(path))
    spec = build_spec(300, conformation={"height": 1.05, "mass": 0.95})
    assert model.body_subtreemass[0] == pytest.approx(spec.mass_kg, rel=1e-9)
    assert model.nu == len(names.joint_names())


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--age", "5"], "youngest"),
        (["--age", "-3"], "youngest"),
        (["--age", "nan"], "finite"),
        (["--age", "old"], "number of days"),
        (["--age", "300", "--conformation", "legs=1.1"], "unknown dimension"),
        (["--age", "300", "--conformation", "height"], "NAME=FACTOR"),
        (["--age", "300", "--conformation", "mass=heavy"], "must be a number"),
        (["--age", "300", "--breed", "/no/such/breed.toml"], "file not found"),
    ],
)
def test_bad_input_is_one_line_exit_2(
    args: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["model", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("equigait: error:")
    assert needle in err and "Traceback" not in err


def test_bad_breed_file_names_file_and_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "breed.toml"
    bad.write_text('format_version = 1\nbreed = "X"\nmass_kg = 500\n', encoding="utf-8")
    assert main(["model", "--age", "300", "--breed", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "missing field 'trunk'" in err


def test_subprocess_has_no_traceback(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "equigait.cli.main", "model", "--age", "-1"],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "youngest" in proc.stderr
