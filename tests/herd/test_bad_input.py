"""Bad herd input: one-line error, exit code 2, before any simulation (no horse folder is made)."""

from __future__ import annotations

from pathlib import Path

import pytest

from equigait.cli.main import main

from .conftest import TINY


def _err(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_bad_herd_options_fail_before_any_simulation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "h"
    herd = ["herd", *TINY, "--out", str(out)]
    assert "--count" in _err(capsys, [*herd, "--count", "0"])
    assert "--count" in _err(capsys, [*herd, "--count", "-2"])
    assert "inverted" in _err(capsys, [*herd, "--ages", "2000:120"])
    assert "youngest_age_days" in _err(capsys, [*herd, "--ages", "5:300"])
    assert "outside the supported ages" in _err(capsys, [*herd, "--ages", "300:50000"])
    assert "--ages" in _err(capsys, [*herd, "--ages", "young:old"])
    assert "--budget" in _err(capsys, [*herd, "--budget", "lots"])
    assert "--formats" in _err(capsys, [*herd, "--formats", "glb,fbx"])
    assert "--executor" in _err(capsys, [*herd, "--executor", "cloud"])
    assert "missing.toml: file not found" in _err(capsys, [*herd, "--breed", str(tmp_path / "missing.toml")])
    assert "distinct" in _err(
        capsys, [*herd, "--count", "2", "--ages", "300:300", "--variation", str(_write(tmp_path, ""))]
    )
    assert not out.exists() or not (out / "horses").exists()


def _write(tmp_path: Path, text: str, name: str = "v.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("mass = 0.05\nheigth = 0.03\n", "unknown dimension 'heigth'"),
        ("mass = -0.1\n", "field 'mass': standard deviation -0.1"),
        ("length = [1.1, 0.9]\n", "field 'length': range [1.1, 0.9]"),
        ("width = [0.9]\n", "field 'width': a range must be [low, high]"),
        ("girth = 'wide'\n", "field 'girth' must be a finite number"),
        ("mass = \n", "not valid TOML"),
    ],
)
def test_bad_variation_file_names_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, expected: str
) -> None:
    path = _write(tmp_path, text)
    err = _err(capsys, ["herd", *TINY, "--variation", str(path), "--out", str(tmp_path / "h")])
    assert str(path) in err and expected in err
    assert not (tmp_path / "h").exists()


def test_missing_variation_and_unwritable_or_changed_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], herd_dir: Path
) -> None:
    assert "file not found" in _err(
        capsys, ["herd", *TINY, "--variation", str(tmp_path / "no.toml"), "--out", str(tmp_path / "h")]
    )
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert "not writable" in _err(capsys, ["herd", *TINY, "--count", "1", "--out", str(blocker / "herd")])
    # the shared herd was made with --count 3 --ages 120:1500 --seed 7
    err = _err(capsys, ["herd", *TINY, "--count", "4", "--ages", "120:1500", "--out", str(herd_dir)])
    assert "another configuration" in err and "count" in err


@pytest.mark.parametrize(
    ("field", "value"), [("score_frictions", (0.6, 0.8)), ("score_start_ramps", (0.5, 1.0))]
)
def test_what_the_searches_score_reaches_every_horse_and_the_herd_config(field: str, value: tuple) -> None:
    """--score-frictions and --score-start-ramps are every horse's search floors and starts;
    herd_config.json records each only when set (herds made before the option resume unchanged)."""
    from equigait.herd import HerdConfig

    plain = HerdConfig(count=2, ages=(200.0, 900.0))
    graded = HerdConfig(count=2, ages=(200.0, 900.0), **{field: value})
    for horse in graded.horses():
        assert getattr(graded.optimise_config(horse), field) == value
        assert getattr(plain.optimise_config(horse), field) == ()
    assert graded.to_json()[field] == list(value)
    assert field not in plain.to_json()


def test_a_horse_started_on_other_default_weights_is_refused(tmp_path: Path) -> None:
    """herd_config.json of a herd without --fitness does not record the weights (the documented
    defaults); each horse's run folder does. Resumed after the defaults changed, the herd would
    score its new horses on other weights than its finished ones: refused in one line naming the
    horse's config.json and the key, before any horse runs."""
    import json
    from dataclasses import replace

    from equigait.errors import InputError
    from equigait.herd import HerdConfig
    from equigait.herd.run import herd_jobs, run_herd

    cfg = HerdConfig(count=2, ages=(200.0, 900.0))
    out = tmp_path / "herd"
    first, second = herd_jobs(cfg, out, nthread=1)
    first.horse_dir.mkdir(parents=True)
    old = replace(first.optimise, gait_fitness=replace(first.optimise.gait_fitness, w_planted=1.0))
    (first.horse_dir / "config.json").write_text(json.dumps(old.to_json()))
    with pytest.raises(
        InputError, match=r"gait_fitness\.w_planted: this run was started with 1\.0, this herd gives 3\.0"
    ) as err:
        run_herd(cfg, out)
    assert str(first.horse_dir / "config.json") in str(err.value)
    assert not second.horse_dir.exists() and not (out / "herd.json").exists()  # no horse went on
