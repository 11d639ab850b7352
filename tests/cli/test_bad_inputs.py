"""Bad input for every command: one line on stderr naming what is wrong, exit code 2, no traceback.

Table-driven: each row is (argv, expected substring). `{name}` in an argument is replaced by the
path of a fixture file below (`{tmp}` is the test's own temporary folder). Every row must be
rejected before any long work starts (the test has a timeout), so an input that is accepted and
then runs (e.g. a population of 10**12) fails the test instead of hanging CI.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest

from equigait.cli.main import main
from equigait.ge import load_params
from equigait.io import data_path, write_json
from equigait.optimise.config import OptimiseConfig

# A gait file with an unknown channel for `sd_of`-style edits is covered by tests/optimise.
LATIN1 = "# caf\xe9\n".encode("latin-1")  # 0xe9 alone is not UTF-8


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("bad")
    f: dict[str, Path] = {"tmp": d}
    f["file"] = d / "a_file.txt"  # a regular file: nothing can be written "under" it
    f["file"].write_text("x\n")
    f["latin1_toml"] = d / "latin1.toml"
    f["latin1_toml"].write_bytes(LATIN1 + b"[joints]\n")
    f["latin1_txt"] = d / "latin1.txt"
    f["latin1_txt"].write_bytes(LATIN1 + b"gait.period = 1.1\n")
    f["glb_list"] = d / "glb_list"
    f["glb_list"].mkdir()
    doc = b"[]  "
    (f["glb_list"] / "h.glb").write_bytes(
        b"glTF" + struct.pack("<II", 2, 12 + 8 + len(doc)) + struct.pack("<II", len(doc), 0x4E4F534A) + doc
    )
    f["params_big_pop"] = d / "big_pop.toml"
    f["params_big_pop"].write_text("population_size = 1000000000000\n")
    f["params_elite"] = d / "elite.toml"
    f["params_elite"].write_text("population_size = 10\nelite_size = 11\n")
    f["params_gens"] = d / "gens.toml"
    f["params_gens"].write_text("generations = 1000000000\n")
    # run folders whose files were damaged
    for name, content in (
        ("cfg_corrupt", b"{not json"),
        ("cfg_latin1", b'{"age_days": "\xe9"}'),
        ("cfg_list", b"[1, 2]"),
        ("cfg_missing_key", b"{}"),
    ):
        run = d / name
        run.mkdir()
        (run / "config.json").write_bytes(content)
        f[name] = run
    f["sweep_corrupt"] = d / "sweep_corrupt"
    f["sweep_corrupt"].mkdir()
    (f["sweep_corrupt"] / "config.json").write_text("{}")
    (f["sweep_corrupt"] / "sweep.json").write_bytes(b'{"k": [1.0, \xe9')
    f["herd_horse"] = d / "herd_horse"
    (f["herd_horse"] / "horses" / "h0" / "phases" / "0_sd").mkdir(parents=True)
    (f["herd_horse"] / "horses" / "h0" / "phases" / "0_sd" / "phase.json").write_text('{"name": ')
    f["exp_corrupt"] = d / "exp_corrupt"
    f["exp_corrupt"].mkdir()
    (f["exp_corrupt"] / "manifest.json").write_text('{"config": ')
    f["exp_latin1"] = d / "exp_latin1"
    f["exp_latin1"].mkdir()
    (f["exp_latin1"] / "manifest.json").write_bytes(b'{"config": "\xe9"}')
    f["exp_list"] = d / "exp_list"
    f["exp_list"].mkdir()
    (f["exp_list"] / "manifest.json").write_text("[]")
    # a calibration folder whose base gait is not a gait (its range file the shipped one)
    f["cal_bad_gait"] = d / "cal_bad_gait"
    f["cal_bad_gait"].mkdir()
    (f["cal_bad_gait"] / "sd_base_range.toml").write_bytes(data_path("sd_base_range.toml").read_bytes())
    (f["cal_bad_gait"] / "base_gait.toml").write_text("name = 3\n")
    f["herd_cfg"] = d / "herd_cfg"
    f["herd_cfg"].mkdir()
    (f["herd_cfg"] / "herd_config.json").write_bytes(b"\xff\xfe{")
    f["no_ckpt"] = d / "no_ckpt"
    f["no_ckpt"].mkdir()
    # a run folder as `optimise` starts it (its config.json, written the way RunDir writes it), so
    # `play` gets past the folder and reads the phenotype file itself
    f["valid_run"] = d / "valid_run"
    f["valid_run"].mkdir()
    write_json(
        f["valid_run"] / "config.json",
        OptimiseConfig(age_days=365.0, params=load_params(data_path("table1.toml"))).to_json(),
    )
    # ... and as `optimise` started it on 2026-12-24, before selection_start_same_walk
    f["day_before_run"] = d / "day_before_run"
    f["day_before_run"].mkdir()
    doc = OptimiseConfig(age_days=365.0, params=load_params(data_path("table1.toml"))).to_json()
    write_json(
        f["day_before_run"] / "config.json",
        {k: v for k, v in doc.items() if k != "selection_start_same_walk"},
    )
    return f


# (argv, expected substring of the one-line message)
ROWS: list[tuple[list[str], str]] = [
    # model
    (["model", "--age", "1e308"], "--age"),
    (["model", "--age", "-1"], "--age"),
    (["model", "--age", "nan"], "--age"),
    (["model", "--age", "365", "--out", "{file}/m.xml"], "m.xml"),
    (["model", "--age", "365", "--breed", "{latin1_toml}"], "latin1.toml"),
    (["model", "--age", "365", "--growth", "{latin1_toml}"], "latin1.toml"),
    # gait
    (["gait", "show", "{latin1_toml}"], "latin1.toml"),
    (["gait", "show", "{tmp}/missing.toml"], "missing.toml"),
    (["gait", "fit", "{latin1_txt}", "--threshold", "1", "--out", "{tmp}/g.toml"], "latin1.txt"),
    # simulate
    (["simulate", "--age", "365", "--cycles", "1e9"], "SimConfig.cycles"),
    (["simulate", "--age", "365", "--cycles", "0"], "--cycles"),
    (["simulate", "--age", "365", "--cycles", "nan"], "--cycles"),
    (["simulate", "--age", "365", "--timestep", "1e-9"], "--timestep"),
    (["simulate", "--age", "365", "--kv", "1e12"], "--kv"),
    (["simulate", "--age", "365", "--kp", "1e12"], "--kp"),
    (["simulate", "--age", "1e308"], "--age"),
    (["simulate", "--age", "365", "--sd", "{latin1_toml}"], "latin1.toml"),
    (["simulate", "--age", "365", "--gait", "{latin1_toml}"], "latin1.toml"),
    # ge
    (["ge", "run", "--out", "{file}/ge", "--generations", "1", "--population", "4", "--quiet"], "a_file.txt"),
    (["ge", "run", "--out", "{tmp}/ge1", "--population", "1000000000000"], "population_size"),
    (["ge", "run", "--out", "{tmp}/ge2", "--generations", "1000000000"], "generations"),
    (["ge", "run", "--out", "{tmp}/ge3", "--params", "{params_big_pop}"], "population_size"),
    (["ge", "run", "--out", "{tmp}/ge4", "--params", "{params_elite}"], "elite_size"),
    (["ge", "run", "--out", "{no_ckpt}", "--resume"], "checkpoint"),
    (["ge", "run", "--out", "{tmp}/ge5", "--grammar", "{latin1_toml}"], "latin1.toml"),
    (["ge", "map", "--grammar", "{latin1_toml}", "--genome", "1,2"], "latin1.toml"),
    (
        ["ge", "map", "--grammar", "{tmp}/none.bnf", "--genome", "1", "--max-wraps", "1000000000"],
        "--max-wraps",
    ),
    # optimise / calibrate / play
    (
        ["optimise", "--age", "365", "--out", "{tmp}/o11", "--workers", "100000", "--executor", "local"],
        "--workers",
    ),
    (
        ["herd", "--out", "{tmp}/h7", "--count", "1", "--workers", "100000", "--executor", "local"],
        "--workers",
    ),
    (["experiment", "paper", "--out", "{tmp}/e3", "--workers", "100000"], "--workers"),
    (["simulate", "--age", "365", "--timestep", "0.5"], "--timestep"),
    (["optimise", "--age", "365", "--out", "{tmp}/o1", "--cycles", "0"], "--cycles"),
    (["optimise", "--age", "365", "--out", "{tmp}/o2", "--cycles", "-1"], "--cycles"),
    (["optimise", "--age", "365", "--out", "{tmp}/o3", "--cycles", "nan"], "--cycles"),
    (["optimise", "--age", "365", "--out", "{tmp}/o4", "--cycles", "1e9"], "--cycles"),
    (["optimise", "--age", "365", "--out", "{tmp}/o5", "--population", "1000000000000"], "--population"),
    (["optimise", "--age", "365", "--out", "{tmp}/o6", "--generations", "1000000000"], "--generations"),
    (["optimise", "--age", "365", "--out", "{tmp}/o7", "--params", "{params_elite}"], "elite_size"),
    (["optimise", "--age", "365", "--out", "{tmp}/o8", "--params", "{params_gens}"], "generations"),
    (["optimise", "--age", "1e308", "--out", "{tmp}/o9"], "--age"),
    (
        ["optimise", "--age", "365", "--out", "{tmp}/o10", "--workers", "0", "--executor", "local"],
        "--workers",
    ),
    (["optimise", "--age", "365", "--out", "{cfg_corrupt}"], "config.json"),
    # refused before any simulation (resumed with --no-selection-start-same-walk)
    (["optimise", "--age", "365", "--out", "{day_before_run}"], "(selection_start_same_walk differ)"),
    (["optimise", "--age", "365", "--out", "{cfg_latin1}"], "config.json"),
    (["optimise", "--age", "365", "--out", "{cfg_list}"], "config.json"),
    (["optimise", "--age", "365", "--out", "{sweep_corrupt}"], "sweep.json: not UTF-8"),
    (["optimise", "--age", "365", "--out", "{tmp}/o1", "--backend", "gpu"], "--backend"),
    (["optimise", "--age", "365", "--out", "{tmp}/o12", "--timestep", "0"], "--timestep"),
    (["optimise", "--age", "365", "--out", "{tmp}/o13", "--timestep", "nan"], "--timestep"),
    (["herd", "--out", "{tmp}/h12", "--count", "1", "--timestep", "0.5"], "--timestep"),
    (["calibrate", "--out", "{tmp}/c12", "--timestep", "-1"], "--timestep"),
    (["calibrate", "--out", "{tmp}/c13", "--start-gait", "{tmp}/no_gait.toml"], "no_gait.toml"),
    (["calibrate", "--out", "{tmp}/c21", "--sweep-gait", "{tmp}/no_gait.toml"], "no_gait.toml"),
    (["calibrate", "--out", "{tmp}/c22", "--sweep-gait", "{latin1_txt}"], "latin1.txt"),
    (["calibrate", "--out", "{tmp}/c16", "--fitness", "{latin1_toml}"], "latin1.toml"),
    (["calibrate", "--out", "{tmp}/c14", "--start-gait", "{latin1_txt}"], "latin1.txt"),
    (["optimise", "--age", "365", "--out", "{tmp}/o2", "--validation-cycles", "2"], "--validation-cycles"),
    (["optimise", "--age", "365", "--out", "{tmp}/o3", "--sweep", "1x4"], "--sweep"),
    (
        ["optimise", "--age", "365", "--out", "{tmp}/o14", "--selection-candidates", "0"],
        "--selection-candidates",
    ),
    (["calibrate", "--out", "{tmp}/c15", "--selection-candidates", "100000000"], "--selection-candidates"),
    (
        ["herd", "--out", "{tmp}/h13", "--count", "1", "--selection-candidates", "-2"],
        "--selection-candidates",
    ),
    (["experiment", "paper", "--out", "{tmp}/e6", "--selection-candidates", "0"], "--selection-candidates"),
    (["play", "{sweep_corrupt}", "{latin1_txt}"], "sweep.json: not UTF-8"),
    (["herd", "--out", "{herd_horse}", "--count", "1"], "phase.json: line 1"),
    (["calibrate", "--out", "{tmp}/c1", "--cycles", "0"], "--cycles"),
    (["calibrate", "--out", "{tmp}/c2", "--cycles", "nan"], "--cycles"),
    (["calibrate", "--out", "{tmp}/c5", "--cycles", "-1"], "--cycles"),
    (["calibrate", "--out", "{tmp}/c3", "--rounds", "-1"], "--rounds"),
    (["calibrate", "--out", "{tmp}/c4", "--rounds", "1000000"], "--rounds"),
    (["play", "{cfg_corrupt}", "{latin1_txt}"], "config.json"),
    (["play", "{cfg_latin1}", "{latin1_txt}"], "config.json"),
    (["play", "{cfg_list}", "{latin1_txt}"], "config.json"),
    (["play", "{cfg_missing_key}", "{latin1_txt}"], "config.json"),
    (["play", "{cfg_corrupt}", "{latin1_txt}", "--cycles", "0"], "--cycles"),
    (["play", "{cfg_corrupt}", "{latin1_txt}", "--cycles", "-1"], "--cycles"),
    (["play", "{cfg_corrupt}", "{latin1_txt}", "--cycles", "nan"], "--cycles"),
    (["play", "{valid_run}", "{latin1_txt}"], "latin1.txt: phenotype file is not UTF-8"),
    (["play", "{valid_run}", "{tmp}/no_such_phenotype.txt"], "no_such_phenotype.txt: cannot read"),
    # experiment
    (["experiment", "report", "--out", "{exp_corrupt}"], "manifest.json"),
    (["experiment", "report", "--out", "{exp_latin1}"], "manifest.json"),
    (["experiment", "report", "--out", "{exp_list}"], "manifest.json"),
    (["experiment", "paper", "--out", "{exp_corrupt}", "--scale", "quick"], "manifest.json"),
    (["experiment", "paper", "--out", "{tmp}/e1", "--runs", "100000000"], "--runs"),
    (["experiment", "estimate", "--runs", "100000000"], "--runs"),
    (["experiment", "estimate", "--cores", "0"], "--cores"),
    (["experiment", "paper", "--out", "{tmp}/e4", "--executor", "cloud"], "--executor"),
    (["experiment", "paper", "--out", "{tmp}/e2", "--population", "1000000000000"], "--population"),
    (["experiment", "paper", "--out", "{tmp}/e5", "--backend", "gpu"], "--backend"),
    (["experiment", "paper", "--out", "{tmp}/e7", "--calibration", "{tmp}/no_such_dir"], "no_such_dir"),
    (["experiment", "paper", "--out", "{tmp}/e8", "--cone", "elliptic"], "sd_base_range.toml"),
    (["experiment", "paper", "--out", "{tmp}/e9", "--cone", "square"], "--cone"),
    (["experiment", "estimate", "--cone", "elliptic"], "sd_base_range.toml"),
    (["experiment", "paper", "--out", "{tmp}/e10", "--calibration", "{cal_bad_gait}"], "base_gait.toml"),
    (["herd", "--count", "2", "--out", "{tmp}/h10", "--calibration", "{cal_bad_gait}"], "base_gait.toml"),
    # herd / demo
    (["herd", "--out", "{herd_cfg}", "--count", "1"], "herd_config.json"),
    (["herd", "--out", "{tmp}/h1", "--count", "100000000"], "--count"),
    (["herd", "--out", "{tmp}/h2", "--count", "1", "--budget", "1000000x1000000"], "--budget"),
    (["herd", "--out", "{tmp}/h3", "--count", "1", "--cycles", "0"], "--cycles"),
    (["herd", "--out", "{tmp}/h4", "--count", "1", "--validation-cycles", "1e9"], "--validation-cycles"),
    (["herd", "--out", "{tmp}/h5", "--count", "1", "--sweep", "100000x100000"], "--sweep"),
    (["herd", "--out", "{tmp}/h7", "--count", "1", "--backend", "gpu"], "--backend"),
    (["herd", "--out", "{tmp}/h14", "--count", "1", "--score-frictions", "0.6,9"], "--score-frictions"),
    (["herd", "--out", "{tmp}/h15", "--count", "1", "--score-frictions", "0.6,x"], "--score-frictions"),
    (["calibrate", "--out", "{tmp}/c17", "--score-frictions", "-1"], "--score-frictions"),
    (
        ["herd", "--out", "{tmp}/h16", "--count", "1", "--selection-start-ramps", "0.25,x"],
        "--selection-start-ramps",
    ),
    (
        ["herd", "--out", "{tmp}/h17", "--count", "1", "--selection-start-ramps", "-1"],
        "--selection-start-ramps",
    ),
    (
        ["optimise", "--age", "365", "--out", "{tmp}/o40", "--selection-start-ramps", "30"],
        "--selection-start-ramps",
    ),
    (
        ["experiment", "paper", "--out", "{tmp}/e11", "--selection-start-ramps", "1,2,3,4,5"],
        "--selection-start-ramps",
    ),
    (
        ["optimise", "--age", "365", "--out", "{tmp}/o41", "--score-start-ramps", "0.5,x"],
        "--score-start-ramps",
    ),
    (  # measured from cycle 4, the end of the search's 4 cycles
        ["herd", "--out", "{tmp}/h18", "--count", "1", "--score-start-ramps", "3.5"],
        "--score-start-ramps",
    ),
    (["herd", "--out", "{file}/h6", "--count", "1"], "a_file.txt"),
    (["demo", "--out", "{tmp}/d1", "--age", "-1"], "--age"),
    (["demo", "--out", "{tmp}/d2", "--age", "1e308"], "--age"),
    (["demo", "--out", "{tmp}/d3", "--cycles", "0"], "--cycles"),
    # export / view / render
    (["export", "{tmp}/missing"], "missing"),
    (["export", "{run}", "--out", "{file}/x"], "a_file.txt"),
    (["export", "{run}", "--formats", "fbx"], "--formats"),
    (["view", "{run}", "--port", "99999"], "--port"),
    (["view", "{run}", "--port", "-1"], "--port"),
    (["view", "{glb_list}"], "h.glb"),
    (["render", "{run}", "--out", "{file}/w.mp4"], "w.mp4"),
    (["render", "{run}", "--width", "100000"], "--width"),
    (["render", "{run}", "--height", "100000"], "--height"),
    (["render", "{run}", "--width", "15"], "--width"),
    (["render", "{run}", "--fps", "0"], "--fps"),
    (["render", "{run}", "--seconds", "1e9"], "--seconds"),
]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A deliverable run folder (model.xml + motion.npz) of a real model and a scripted walk."""
    from equigait.anatomy.build import build_spec
    from equigait.export.motion_io import save_run
    from equigait.physics.model import build_mjcf, build_model
    from export.horse_fixture import scripted_motion

    spec = build_spec(365)
    d = tmp_path_factory.mktemp("run")
    save_run(d, build_mjcf(spec), scripted_motion(build_model(spec)))
    return d


def _argv(row: list[str], files: dict[str, Path], run_dir: Path) -> list[str]:
    paths = {**{k: str(v) for k, v in files.items()}, "run": str(run_dir)}
    return [arg.format(**paths) for arg in row]


@pytest.mark.timeout(20)
@pytest.mark.parametrize(("argv", "expected"), ROWS, ids=[" ".join(r[0])[:70] for r in ROWS])
def test_bad_input_is_one_line_exit_2(
    argv: list[str],
    expected: str,
    files: dict[str, Path],
    run_dir: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    code = main(_argv(argv, files, run_dir))
    captured = capsys.readouterr()
    err = captured.err
    assert code == 2, f"exit {code}; stderr: {err!r}"
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("equigait: error: "), err
    assert expected in err, err


def test_utf8_bom_csv_is_accepted(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Spreadsheets write a byte-order mark at the start of a CSV: it is not part of `phase`."""
    csv = tmp_path / "bom.csv"
    rows = "\n".join(f"{i / 8},{10 * (i % 4)},{5 - i % 3}" for i in range(8))
    csv.write_bytes(b"\xef\xbb\xbfphase,fore_elbow,fore_carpus\n" + rows.encode())
    out = tmp_path / "g.toml"
    assert main(["gait", "fit", str(csv), "--threshold", "0.1", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["channels"]) == {"fore_elbow", "fore_carpus"}


def test_sd_of_names_a_missing_channel() -> None:
    """A hand-edited grammar that leaves a channel out: an InputError naming it, not a KeyError."""
    from equigait.anatomy.names import gait_channels
    from equigait.errors import InputError
    from equigait.optimise.phenotype import parse_phenotype, sd_of

    channels = gait_channels()
    text = "; ".join(f"k_{c} = 1000; b_{c} = 50" for c in channels if c != "hind_hock")
    with pytest.raises(InputError, match="no k value for channel\\(s\\) hind_hock"):
        sd_of(parse_phenotype(text, source="edited"), channels)


def test_rigid_sd_file_is_refused(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    from equigait.anatomy import build_spec
    from equigait.physics.model import default_gains
    from equigait.physics.sd_io import save_sd

    k, b = default_gains(build_spec(365))
    b = [*b[:-1], 1e12]
    sd = files["tmp"] / "rigid_sd.toml"
    save_sd(sd, k, b)
    assert main(["simulate", "--age", "365", "--sd", str(sd)]) == 2
    err = capsys.readouterr().err
    assert "rigid_sd.toml: joints." in err and ".b: 1e+12 is over 1000x" in err, err


def test_library_errors_name_fields_and_the_cli_names_flags(
    files: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    from equigait.errors import InputError
    from equigait.experiments.design import ExperimentConfig
    from equigait.herd import HerdConfig

    with pytest.raises(InputError, match=r"^HerdConfig.count: ") as herd_err:
        HerdConfig(count=0, ages=(300.0, 400.0))
    with pytest.raises(InputError, match=r"^ExperimentConfig.runs: ") as exp_err:
        ExperimentConfig(runs=0)
    assert "--" not in str(herd_err.value) and "--" not in str(exp_err.value)
    # demo has --age (one horse), not the herd's --ages
    assert main(["demo", "--out", str(files["tmp"] / "d9"), "--age", "5"]) == 2
    err = capsys.readouterr().err
    assert "--age: " in err and "--ages" not in err, err


def test_a_command_module_that_fails_to_import_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    """Not silently dropped from the CLI: the error names the module."""
    import equigait.cli.main as cli_main

    monkeypatch.setattr(cli_main, "_COMMANDS", (("equigait.cli.no_such_cmd", "register"),))
    with pytest.raises(ImportError, match=r"command module equigait.cli.no_such_cmd failed to import"):
        cli_main._register_all()
