"""Base-model calibration regenerates loadable calibration files (tiny budget, real simulation)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from equigait.cli.main import main
from equigait.cli.optimise_cmd import calibration_fields, load_run_params
from equigait.errors import InputError
from equigait.optimise.calibration_data import (
    calibration_files,
    data_path,
    load_base_gait,
    load_base_range,
    load_sd_multipliers,
)
from equigait.optimise.phenotype import gait_of, parse_phenotype
from equigait.optimise.pipeline import OptimiseConfig, Pipeline

# a test-sized calibration: each round's final selection over 3 cycles, and at 2 ms (the
# calibration's files and rounds do not depend on the timestep)
TINY = [
    "--generations",
    "1",
    "--population",
    "4",
    "--cycles",
    "2",
    "--validation-cycles",
    "3",
    "--timestep",
    "0.002",
]


def test_calibrate_writes_a_base_range_and_gait_the_pipeline_can_load(tmp_path: Path) -> None:
    out = tmp_path / "cal"
    argv = ["calibrate", "--out", str(out), "--rounds", "2", *TINY]
    assert main(argv) == 0
    base_range = load_base_range(out / "sd_base_range.toml")
    lo, hi = base_range.k_multiplier
    assert 0.25 <= lo < hi <= 8.0
    gait = load_base_gait(out / "base_gait.toml")
    assert gait.name == "base_gait" and gait.period_s > 0
    assert (out / "calibration.json").is_file()
    assert (out / "grammars" / "gait_1.bnf").is_file() and (out / "grammars" / "gait_2.bnf").is_file()
    # each round's answer is its final selection's, and the base gait is the best round's
    doc = json.loads((out / "calibration.json").read_text())
    answers = []
    for r in doc["round_selections"]:
        sel = json.loads(
            (out / "phases" / f"{r['round'] - 1}_gait_{r['round']}" / "selection.json").read_text()
        )
        assert (
            sel["validation_cycles"] == 3.0 and len(sel["conditions"]) == 9
        )  # 0.6, 2 kicks, 2 pushes, 2 starts, 1 and 0.5 ms
        pick = sel["candidates"][sel["chosen_rank"]]
        assert r["walks"] == pick["walks_validation"]
        assert r["conditions_passed"] == sum(bool(x) for x in pick["conditions_passed"])
        assert r["fitness"] == pick["fitness"] == sel["outcome"]["best_fitness"]
        answers.append(
            (0 if r["walks"] else 1, -r["conditions_passed"], r["fitness"], sel["outcome"]["best_phenotype"])
        )
    assert [r["round"] for r in doc["round_selections"]] == [1, 2]
    best = min(answers)
    assert doc["best_fitness"] == best[2]
    assert gait.curves == gait_of(parse_phenotype(best[3]), limb_phases=gait.limb_phases).curves
    # rerun: finished phases are not redone, files are the same
    before = (out / "base_gait.toml").read_text()
    assert main(argv) == 0
    assert (out / "base_gait.toml").read_text() == before


def test_write_data_goes_to_the_user_folder_and_optimise_uses_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """--write-data never touches the installed package; optimise records the user calibration."""
    shipped = {n: data_path(n).read_bytes() for n in ("sd_base_range.toml", "base_gait.toml")}
    user = tmp_path / "user-data"
    monkeypatch.setenv("EQUIGAIT_DATA_DIR", str(user))
    weights = tmp_path / "kin2.toml"  # the rounds' fitness comes from --fitness, as optimise's does
    weights.write_text("[gait]\nw_distance = 2.0\n")
    argv = ["calibrate", "--out", str(tmp_path / "cal"), "--rounds", "1", *TINY, "--write-data"]
    # ... and the floors and starts it scores from --score-frictions and --score-start-ramps, as optimise's
    assert (
        main(
            [
                *argv,
                "--fitness",
                str(weights),
                "--score-frictions",
                "0.6,0.8",
                "--score-start-ramps",
                "0.5,1",
                "--no-selection-start-same-walk",
            ]  # fmt: skip
        )
        == 0
    )
    cal_config = json.loads((tmp_path / "cal" / "config.json").read_text())
    assert cal_config["gait_fitness"]["w_distance"] == 2.0 and cal_config["gait_fitness"]["w_stride"] == 1.0
    assert cal_config["score_frictions"] == [0.6, 0.8] and cal_config["score_start_ramps"] == [0.5, 1.0]
    written = (user / "base_gait.toml").read_text()
    assert f"--fitness {weights}" in written and "--score-frictions 0.6,0.8" in written
    assert "--score-start-ramps 0.5,1" in written
    # its rounds' final selections pass a start that stands, as before 2026-12-25, when asked
    assert "selection_start_same_walk" not in cal_config and "--no-selection-start-same-walk" in written
    assert {n: data_path(n).read_bytes() for n in shipped} == shipped
    assert calibration_files() == (
        (user / "sd_base_range.toml").resolve(),
        (user / "base_gait.toml").resolve(),
    )
    assert load_base_gait(user / "base_gait.toml").name == "base_gait"
    # optimise picks the user calibration (no s-d sweep or search needed to see it: config.json is
    # written first, and a bad --calibration folder is refused before it)
    run = tmp_path / "run"
    argv = ["optimise", "--age", "365", "--out", str(run), "--generations", "1", "--population", "2"]
    assert main([*argv, "--calibration", str(tmp_path / "nowhere")]) == 2
    assert not (run / "config.json").exists()
    Pipeline(
        OptimiseConfig(
            age_days=365.0, params=load_run_params(None, 1, 2), **calibration_fields(None, "pyramidal")
        ),
        run,
    )
    config = json.loads((run / "config.json").read_text())
    assert config["base_range_file"] == str(user / "sd_base_range.toml")
    assert config["base_gait_file"] == str(user / "base_gait.toml")
    monkeypatch.setenv("EQUIGAIT_DATA_DIR", str(tmp_path / "empty"))
    assert calibration_files() is None  # the shipped one


def test_sd_multipliers_are_required_not_defaulted(tmp_path: Path) -> None:
    p = tmp_path / "r.toml"
    p.write_text("[base_range]\nk_multiplier = [1.0, 8.0]\nb_multiplier = [0.5, 4.0]\n")
    with pytest.raises(InputError, match=r"r.toml: missing calibration.sd_multipliers"):
        load_sd_multipliers(p)
    p.write_bytes(b"[calibration]\nsd_multipliers = [8.0, \xff]\n")
    with pytest.raises(InputError, match="r.toml: not valid TOML"):
        load_sd_multipliers(p)
    import tomllib

    from equigait.optimise.calibration_data import data_path

    shipped = tomllib.loads(data_path("sd_base_range.toml").read_text(encoding="utf-8"))
    assert load_sd_multipliers() == tuple(shipped["calibration"]["sd_multipliers"])  # it has one


def test_a_herd_carries_the_user_calibration_into_each_horse(tmp_path: Path) -> None:
    from equigait.herd import HerdConfig

    files = (str(tmp_path / "sd_base_range.toml"), str(tmp_path / "base_gait.toml"))
    plain = HerdConfig(count=1, ages=(300.0, 300.0))
    mine = HerdConfig(count=1, ages=(300.0, 300.0), calibration=files)
    assert "calibration" not in plain.to_json()  # herds made before the option resume unchanged
    assert mine.to_json()["calibration"] == list(files)
    opt = mine.optimise_config(mine.horses()[0])
    assert (opt.base_range_file, opt.base_gait_file) == files
    assert plain.optimise_config(plain.horses()[0]).base_range_file is None


def test_a_run_refuses_to_resume_on_another_calibration(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """config.json names a user calibration by its files (the shipped one not at all), so a base gait
    recalibrated in place (`calibrate --write-data`, or a new release's) would go unseen: the run
    folder records the fingerprint of what it began from, and a resume on anything else is refused
    before anything is simulated."""
    import dataclasses

    from equigait.gait.io import save_gait
    from equigait.optimise.calibration_data import calibration_fingerprint
    from equigait.optimise.rundir import CALIBRATION_FILE

    shipped_range, shipped_gait = load_base_range(), load_base_gait()
    fp = calibration_fingerprint(shipped_range, shipped_gait)
    assert fp == calibration_fingerprint(load_base_range(), load_base_gait()) and len(fp) == 64
    one_ulp = dataclasses.replace(shipped_gait, period_s=float(np.nextafter(shipped_gait.period_s, 2.0)))
    assert calibration_fingerprint(shipped_range, one_ulp) != fp
    wider = dataclasses.replace(shipped_range, k_multiplier=(shipped_range.k_multiplier[0], 9.0))
    assert calibration_fingerprint(wider, shipped_gait) != fp

    user = tmp_path / "user-data"
    user.mkdir()
    for name in ("sd_base_range.toml", "base_gait.toml"):
        (user / name).write_bytes(data_path(name).read_bytes())
    monkeypatch.setenv("EQUIGAIT_DATA_DIR", str(user))
    run = tmp_path / "run"
    cfg = OptimiseConfig(
        age_days=365.0, params=load_run_params(None, 1, 2), **calibration_fields(None, "pyramidal")
    )
    Pipeline(cfg, run)  # writes config.json and the calibration's fingerprint, simulates nothing
    assert json.loads((run / CALIBRATION_FILE).read_text()) == {"sha256": fp}
    Pipeline(cfg, run)  # the same calibration resumes it
    save_gait(
        dataclasses.replace(shipped_gait, period_s=1.2 * shipped_gait.period_s), user / "base_gait.toml"
    )
    with pytest.raises(InputError, match=r"run: holds a run begun from another calibration"):
        Pipeline(cfg, run)
    argv = ["optimise", "--age", "365", "--out", str(run), "--generations", "1", "--population", "2"]
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "another calibration" in err and str(run) in err
    assert "Traceback" not in err and not (run / "sweep.json").exists()
    (user / "base_gait.toml").write_bytes(data_path("base_gait.toml").read_bytes())
    Pipeline(cfg, run)  # back on the calibration it began from
    # a folder made before folders recorded it resumes on the calibration installed now, and records it
    (run / CALIBRATION_FILE).unlink()
    Pipeline(cfg, run)
    assert json.loads((run / CALIBRATION_FILE).read_text()) == {"sha256": fp}
    (run / CALIBRATION_FILE).write_text("[1]")
    with pytest.raises(InputError, match=r"calibration_sha256.json: expected"):
        Pipeline(cfg, run)


def test_a_calibration_refuses_to_resume_from_another_start_gait(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The first round's centre (`--start-gait`) is part of what a calibration folder pins: rerun
    with another, the finished round would otherwise be mixed with rounds grown from the new one."""
    import dataclasses

    from equigait.gait.io import save_gait

    start = tmp_path / "start.toml"
    start.write_bytes(data_path("base_gait.toml").read_bytes())
    out = tmp_path / "cal"
    argv = ["calibrate", "--out", str(out), "--rounds", "1", *TINY, "--start-gait", str(start)]
    assert main(argv) == 0
    assert main(argv) == 0  # the same start resumes (finished: nothing redone)
    gait = load_base_gait(start)
    save_gait(dataclasses.replace(gait, period_s=1.1 * gait.period_s), start)
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "another calibration" in err and str(out) in err


def test_the_sweep_plays_the_sweep_gait(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`--sweep-gait G`: the s-d range sweep plays G. Given the seed walk's own file it sweeps the
    same grid to the bit as the default; given another gait it does not, the written calibration's
    command says so, and a folder swept with one gait refuses to resume with another."""
    seed_file = data_path("walk_seed.toml")
    base_file = tmp_path / "base.toml"
    base_file.write_bytes(data_path("base_gait.toml").read_bytes())

    def sweep(name: str, *extra: str) -> dict:
        out = tmp_path / name
        assert main(["calibrate", "--out", str(out), "--rounds", "1", *TINY, *extra]) == 0
        return json.loads((out / "range_sweep.json").read_text(encoding="utf-8"))

    default = sweep("default")
    assert sweep("seed", "--sweep-gait", str(seed_file)) == default
    based = sweep("base", "--sweep-gait", str(base_file))
    assert based["scores"] != default["scores"]
    assert f"--sweep-gait {base_file}" in (tmp_path / "base" / "sd_base_range.toml").read_text(
        encoding="utf-8"
    )
    capsys.readouterr()
    argv = [
        "calibrate",
        "--out",
        str(tmp_path / "base"),
        "--rounds",
        "1",
        *TINY,
        "--sweep-gait",
        str(seed_file),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "another calibration" in err


def test_a_sweep_only_calibration_keeps_the_start_gait(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`--rounds 0`: no GE round; the base gait is the start gait as given, its fitness the start
    gait's at the sweep's best double, and a start gait that falls there is refused (one line)."""
    import dataclasses

    from equigait.gait import Curve, Term
    from equigait.gait.io import save_gait

    start = tmp_path / "start.toml"
    start.write_bytes(data_path("base_gait.toml").read_bytes())
    out = tmp_path / "cal"
    argv = ["calibrate", "--out", str(out), "--rounds", "0", *TINY, "--start-gait", str(start)]
    argv += ["--sweep-gait", str(start)]
    assert main(argv) == 0
    given, kept = load_base_gait(start), load_base_gait(out / "base_gait.toml")
    assert kept.curves == given.curves and kept.period_s == given.period_s
    doc = json.loads((out / "calibration.json").read_text(encoding="utf-8"))
    assert doc["rounds"] == 0 and doc["round_selections"] == []
    assert not (out / "phases").exists() and not (out / "grammars" / "gait_1.bnf").exists()
    rng = (out / "sd_base_range.toml").read_text(encoding="utf-8")
    assert f"base_gait_fitness = {doc['best_fitness']!r}" in rng and "--rounds 0" in rng
    assert np.isfinite(doc["best_fitness"]) and "unchanged" in (out / "base_gait.toml").read_text()
    lo, hi = load_base_range(out / "sd_base_range.toml").k_multiplier
    assert lo <= load_sd_multipliers(out / "sd_base_range.toml")[0] <= hi

    # a start gait that cannot walk at the double the sweep found for the sweep gait
    wild = dataclasses.replace(
        given,
        curves={
            ch: Curve(
                c.offset_deg,
                tuple(Term(6 * t.amplitude_deg, t.harmonic, t.phase_rad, t.kind) for t in c.terms),
            )
            for ch, c in given.curves.items()
        },
    )
    save_gait(wild, tmp_path / "wild.toml")
    capsys.readouterr()
    bad = ["calibrate", "--out", str(tmp_path / "bad"), "--rounds", "0", *TINY]
    assert main([*bad, "--start-gait", str(tmp_path / "wild.toml"), "--sweep-gait", str(start)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "falls at the sweep's best" in err
