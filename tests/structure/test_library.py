"""The public API: the README's "Use as a library" snippet runs, and its horse walks 10 cycles."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}


def _snippet() -> str:
    section = README.read_text(encoding="utf-8").split("## Use as a library", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "README: no python block under 'Use as a library'"
    return match.group(1)


def test_the_readme_snippet_runs_and_its_horse_walks(tmp_path: Path) -> None:
    checks = (
        "\nimport json\n"
        "print(json.dumps({'m': m, 'm2': m2, 'cycles': run.result['validation_cycles'],"
        " 'evaluations': run.result['evaluations']}))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", _snippet() + checks], cwd=tmp_path, capture_output=True, text=True, env=ENV
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    for m in (out["m"], out["m2"]):  # both walks: 10 cycles, up, moving forward
        assert not m["fallen"] and not m["diverged"] and m["speed_mps"] > 0.5
    assert (tmp_path / "runs" / "y" / "result.json").is_file() and out["evaluations"] > 0


def test_import_equigait_is_cheap_and_names_load_on_use() -> None:
    code = (
        "import sys, equigait as eg\n"
        "heavy = [m for m in ('numpy', 'mujoco', 'typer', 'equigait.api') if m in sys.modules]\n"
        "assert heavy == [], heavy\n"
        "assert eg.ge.run_ge and eg.Horse and eg.optimise\n"
        "assert 'equigait.api' in sys.modules\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert proc.returncode == 0, proc.stderr


def test_a_horse_takes_conformation_and_another_breed(tmp_path: Path) -> None:
    import equigait as eg
    from equigait.io import data_path

    base = eg.Horse(age_days=365)
    tall = eg.Horse(age_days=365, conformation={"height": 1.1})
    assert tall.spec.hip_height_m > base.spec.hip_height_m
    assert tall.gait.period_s > base.gait.period_s  # dynamic similarity: longer legs, slower stride
    assert tall.model.nu == base.model.nu == len(base.gains[0])
    breed = tmp_path / "breed.toml"
    breed.write_text(data_path("growth_thoroughbred.toml").read_text(encoding="utf-8"), encoding="utf-8")
    other = eg.Horse(age_days=365, breed=breed).spec  # the same curves under another name
    assert (other.mass_kg, other.hip_height_m) == (base.spec.mass_kg, base.spec.hip_height_m)
    assert str(breed) in str(other.sources)


def test_a_bad_horse_fails_at_once_with_one_line() -> None:
    import equigait as eg
    from equigait.errors import InputError

    with pytest.raises(InputError, match="youngest supported age"):
        eg.Horse(age_days=-3)
    with pytest.raises(AttributeError, match="no attribute 'Hrse'"):
        _ = eg.Hrse  # type: ignore[attr-defined]
