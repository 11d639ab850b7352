"""`--backend mujoco|mjx` on optimise, experiment and herd: real MJX on CPU JAX, real run folders.

The MJX run is the smallest the pipeline allows (a 2x2 sweep, 1 generation of 2 per phase, 3-cycle
evaluations and selection, the selection's harder conditions and finer timesteps off, so every
simulation shares one compiled program); the configuration tests simulate nothing. CPU MJX is ~25x slower than C MuJoCo: these runs show that the backend is wired through,
not how fast it is (bench/mjx.py).
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from equigait.anatomy import build_spec
from equigait.cli.main import main
from equigait.errors import InputError
from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
from equigait.experiments.runner import prepare
from equigait.ge import load_params
from equigait.herd import HerdConfig
from equigait.herd.config import check_out_dir
from equigait.herd.deliver import prepare_run
from equigait.herd.run import herd_jobs
from equigait.io import data_path
from equigait.optimise.calibration_data import calibration_fingerprint, load_base_gait, load_base_range
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.default_walk import default_walk
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.rundir import RunDir
from equigait.physics.mjx_backend import CPU_MAX_CHUNK, make_simulator
from equigait.physics.sim_config import SimConfig

CAL = calibration_fingerprint(load_base_range(), load_base_gait())  # the shipped calibration's

TINY = ["--age", "365", "--generations", "1", "--population", "2", "--sweep", "2x2"]
CYCLES = ["--cycles", "3", "--validation-cycles", "3", "--selection-candidates", "4"]


def _config(**kw: object) -> OptimiseConfig:
    kw.setdefault("params", load_params(data_path("table1.toml")))
    return OptimiseConfig(age_days=365.0, **kw)  # type: ignore[arg-type]


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def test_optimise_with_mjx_writes_its_backend_and_resumes_only_on_it(
    tmp_path: Path, capsys, monkeypatch
) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "run"
    # The run of `optimise --age 365 --generations 1 --population 2 --sweep 2x2 --cycles 3
    # --validation-cycles 3 --backend mjx`, less the final selection's harder conditions and finer
    # timesteps (each finer timestep is another step count, i.e. another XLA compile and 2-4x the
    # steps: they cost more than the rest of the run on CPU JAX); every simulation then has the same
    # step count and runs one compiled program. At 2 ms, half the steps of the 1 ms default: the
    # engine's plumbing under test does not depend on the timestep. The sweep keeps to its box (each
    # grown row is more padded chunks of CPU JAX's slow program; its growth is tested on C MuJoCo).
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=2, elite_size=1)
    cfg = _config(
        params=params, cycles=3.0, validation_cycles=3.0, selection_candidates=4, sweep_k_steps=2, sweep_b_steps=2, backend="mjx",
        selection_friction=0.0, selection_kick_mps=0.0, selection_push_n=0.0, selection_timesteps=(),
        selection_start_ramps=(), timestep=0.002, sweep_extend_steps=0,
    )  # fmt: skip
    assert cfg.selection_conditions() == []
    result = Pipeline(cfg, out, nthread=1).run()
    prepare_run(out)  # model.xml + motion.npz, as `optimise` delivers them
    assert json.loads((out / "result.json").read_text())["backend"] == result["backend"] == "mjx"
    assert json.loads((out / "config.json").read_text())["backend"] == "mjx"
    assert RunDir(out).config() == cfg
    assert result["evaluations_by_kind"]["sweep"] == 4 and result["evaluations_by_kind"]["search"] > 0
    assert result["evaluations_by_kind"]["selection"] > 0  # the nominal re-check still ran, on MJX
    assert math.isfinite(result["best_fitness"]) and math.isfinite(result["metrics"]["speed_mps"])
    assert result["metrics"]["speed_mps"] > 0  # the optimised walk walks forward on MJX
    assert (out / "motion.npz").is_file()  # delivered (by C MuJoCo, the engine of model.xml)
    # the same folder on the C engine is another run: refused before anything is simulated, the
    # engine alone making the difference ...
    with pytest.raises(InputError, match=r"another configuration \(backend differ\)"):
        Pipeline(replace(cfg, backend="mujoco"), out, nthread=1)
    RunDir(out).prepare(cfg, calibration=CAL)  # ... while the run's own configuration resumes it
    # ... and from the command line, in one line
    capsys.readouterr()
    argv = ["optimise", *TINY, *CYCLES, "--out", str(out), "--backend", "mujoco", "--timestep", "0.002"]
    assert main(argv) == 2
    assert "another configuration (backend, " in _one_line(capsys.readouterr().err)  # the engine first
    # `play` replays on the run's engine (the search's cycles: the program compiled above)
    phenotype = str(out / "best_phenotype.txt")
    assert main(["play", str(out), phenotype, "--cycles", "3", "--json"]) == 0
    played = json.loads(capsys.readouterr().out)
    assert math.isfinite(played["speed_mps"]) and played["speed_mps"] > 0
    monkeypatch.setitem(sys.modules, "jax", None)  # a machine without the [mjx] extra
    assert main(["play", str(out), phenotype, "--cycles", "3"]) == 2
    assert "pip install '.[mjx]'" in _one_line(capsys.readouterr().err)


def test_a_run_folder_from_before_the_option_still_matches_its_command(tmp_path: Path) -> None:
    cfg = _config(cycles=3.0, validation_cycles=3.0)
    old = cfg.to_json()
    assert "backend" not in old  # what config.json held before the option: the C engine, unnamed
    (tmp_path / "config.json").write_text(json.dumps(old))
    RunDir(tmp_path).prepare(cfg, calibration=CAL)  # the same command resumes it
    assert RunDir(tmp_path).config().backend == "mujoco"
    (tmp_path / "config.json").write_text(json.dumps({**old, "backend": "mujoco"}))  # spelt out: the same
    RunDir(tmp_path).prepare(cfg, calibration=CAL)
    with pytest.raises(InputError, match="another configuration"):
        RunDir(tmp_path).prepare(replace(cfg, backend="mjx"), calibration=CAL)
    mjx = replace(cfg, backend="mjx")
    assert mjx.to_json()["backend"] == "mjx"
    assert OptimiseConfig.from_json(json.loads(json.dumps(mjx.to_json()))) == mjx
    with pytest.raises(InputError, match="--backend: expected one of mujoco, mjx"):
        _config(backend="cuda")


@pytest.mark.parametrize(
    "argv",
    [
        ["optimise", "--age", "365", "--out", "{tmp}/o"],
        ["experiment", "paper", "--out", "{tmp}/e"],
        ["herd", "--out", "{tmp}/h", "--count", "1"],
        ["simulate", "--age", "365", "--cycles", "2"],
    ],
)
def test_an_unknown_backend_is_one_line_and_exit_2(argv: list[str], tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main([*args, "--backend", "cuda"]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "--backend" in line and "'cuda'" in line and "mujoco, mjx" in line
    assert not any(tmp_path.iterdir())  # refused before any folder was made


def test_mjx_without_the_extra_says_how_to_install_it(tmp_path: Path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # None in sys.modules is Python's own "not importable": `import jax` raises ImportError
    monkeypatch.setitem(sys.modules, "jax", None)
    monkeypatch.setitem(sys.modules, "mujoco.mjx", None)
    for argv in (
        ["optimise", "--age", "365", "--out", str(tmp_path / "o")],
        ["herd", "--out", str(tmp_path / "h"), "--count", "1"],
        ["experiment", "paper", "--out", str(tmp_path / "e")],
    ):
        assert main([*argv, "--backend", "mjx"]) == 2
        line = _one_line(capsys.readouterr().err)
        assert line == "equigait: error: --backend mjx needs `pip install '.[mjx]'` (no module 'jax' here)"


def test_herd_and_experiment_hand_the_backend_to_every_job(tmp_path: Path) -> None:
    herd = HerdConfig(count=2, ages=(300.0, 400.0), backend="mjx")
    assert [j.optimise.backend for j in herd_jobs(herd, tmp_path / "h", nthread=1)] == ["mjx", "mjx"]
    assert herd.to_json()["backend"] == "mjx"
    plain = HerdConfig(count=2, ages=(300.0, 400.0))
    assert "backend" not in plain.to_json()  # herds made before the option resume
    check_out_dir(tmp_path / "h0", plain)
    with pytest.raises(InputError, match="another configuration.*backend"):
        check_out_dir(tmp_path / "h0", herd)

    exp = ExperimentConfig(runs=1, models=("I",), approaches=("sequential", "cmaes"), backend="mjx")
    specs = run_specs(exp)
    assert {s.backend for s in specs} == {"mjx"}
    for s in specs:
        back = RunSpec.from_json(json.loads(json.dumps(s.to_json())))
        assert back == s and back.optimise_config().backend == "mjx"
    # what runner.run_one builds from a spec: a pipeline whose simulations all run on MJX
    pipe = Pipeline(specs[0].optimise_config(), tmp_path / "run", nthread=1)
    assert pipe.sim.backend == pipe.sim_validation.backend == "mjx"
    assert prepare(exp, tmp_path / "exp")[0].backend == "mjx"
    manifest = json.loads((tmp_path / "exp" / "manifest.json").read_text())
    assert manifest["config"]["backend"] == "mjx" and manifest["runs"][0]["backend"] == "mjx"
    default = ExperimentConfig(runs=1, models=("I",), approaches=("sequential",))
    assert "backend" not in default.to_json() and "backend" not in run_specs(default)[0].to_json()
    assert RunSpec.from_json(run_specs(default)[0].to_json()).backend == "mujoco"  # older manifests


def test_experiment_paper_reads_its_fitness_file(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """--fitness reaches the design (it was dropped on the way before): a missing file is named."""
    small = [
        "--runs",
        "1",
        "--models",
        "I",
        "--approaches",
        "sequential",
        "--generations",
        "1",
        "--population",
        "2",
    ]
    out = str(tmp_path / "e")
    code = main(["experiment", "paper", "--out", out, *small, "--cycles", "2", "--sweep", "2x2",
                 "--fitness", str(tmp_path / "none.toml")])  # fmt: skip
    assert code == 2
    assert "none.toml" in _one_line(capsys.readouterr().err)


def test_mjx_simulator_of_the_pipeline_gives_a_candidate_the_same_bits_in_any_batch() -> None:
    """make_simulator's mjx runs fixed chunks (CPU_MAX_CHUNK lanes on a CPU, below the batch where
    jaxlib's CPU LAPACK deadlocked): a candidate alone and at position 9 of 10 gets the same rows,
    so GE's executors, which split generations, cannot change a fitness. The optimise run's horse
    and cycles: after that test, its compiled program serves this one."""
    spec = build_spec(365.0)
    walk = default_walk(spec)
    rng = np.random.default_rng(3)
    n = 10
    gaits = [replace(walk.gait, period_s=walk.gait.period_s * f) for f in rng.uniform(0.97, 1.0, n)]
    kp = walk.kp[None, :] * rng.uniform(0.9, 1.1, (n, 1))
    kv = walk.kv[None, :] * rng.uniform(0.9, 1.1, (n, 1))
    gaits[0] = walk.gait  # the longest period sets the step count of both calls
    with make_simulator(None, spec, SimConfig(cycles=3.0, backend="mjx")) as sim:
        assert sim.batch_chunk == CPU_MAX_CHUNK  # this suite runs on CPU JAX
        sd_all, state_all, _, _ = sim.simulate_rows(gaits, kp, kv)
        pick = [0, 9]
        sd_two, state_two, _, _ = sim.simulate_rows([gaits[i] for i in pick], kp[pick], kv[pick])
    assert np.array_equal(sd_two, sd_all[pick]) and np.array_equal(state_two, state_all[pick])
    assert np.all(np.isfinite(sd_all))
