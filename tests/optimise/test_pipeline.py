"""The Fig. 2 pipeline end to end, on real simulations with tiny budgets."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

from equigait.cli.main import main
from equigait.gait.io import load_gait
from equigait.ge import load_params
from equigait.optimise.calibration_data import data_path
from equigait.optimise.config import SELECTION_CANDIDATES
from equigait.optimise.pipeline import OptimiseConfig, Pipeline, phase_plan
from equigait.optimise.reporting import result_field, without_wall_times
from equigait.physics.sd_io import load_sd

REPO = Path(__file__).resolve().parents[2]
AGE = 365.0
# at 2 ms: resuming, locks and errors do not depend on the timestep (half the steps of the 1 ms default)
TINY = [
    "--generations",
    "1",
    "--population",
    "6",
    "--cycles",
    "2",
    "--timestep",
    "0.002",
    "--validation-cycles",
    "3",
    "--selection-candidates",  # 4 of the best gaits, not 24: a test-sized selection
    "4",
]


def tiny_config(**kw: object) -> OptimiseConfig:
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=6, elite_size=1)
    base = dict(
        age_days=AGE,
        params=params,
        cycles=2.0,
        validation_cycles=3.0,
        selection_candidates=4,
        sweep_k_steps=2,
        sweep_b_steps=2,
    )
    base.update(kw)
    return OptimiseConfig(**base)  # type: ignore[arg-type]


def test_sequential_run_writes_every_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    result = Pipeline(tiny_config(), out).run()
    for name in (
        "config.json",
        "sweep.json",
        "grammars/sd.bnf",
        "grammars/gait.bnf",
        "stats.csv",
        "best_phenotype.txt",
        "best_sd.toml",
        "best_gait.toml",
        "result.json",
        "fitness.png",
    ):
        assert (out / name).is_file(), name
    saved = json.loads((out / "result.json").read_text())
    assert saved["best_fitness"] == pytest.approx(result["best_fitness"])
    assert [p["name"] for p in saved["phases"]] == ["sd", "gait"]
    # the final answer is re-checked over the validation cycles among the search's best phenotypes
    sel = saved["selection"]
    assert 1 <= len(sel["candidates"]) <= SELECTION_CANDIDATES and 0 <= sel["chosen_rank"] < len(
        sel["candidates"]
    )
    fits = [c["fitness"] for c in sel["candidates"]]
    assert fits == sorted(fits) and saved["best_fitness"] == fits[sel["chosen_rank"]]
    walks = [c["walks_validation"] for c in sel["candidates"]]
    robust = [c["robust"] for c in sel["candidates"]]
    # of the candidates that walk the validation run, the one passing the most conditions (harder
    # floors, kicks, pushes, the starts over 0.25 and 1 cycle, the same walk at 0.5 ms: the
    # selection's timesteps finer than the run's 1 ms), then with the best validation fitness
    assert sel["conditions"] == [
        {"friction": 0.6},
        {"kick_mps": 0.1},
        {"kick_mps": -0.1},
        {"push_n": 300.0},
        {"push_n": -300.0},
        {"ramp_cycles": 0.25, "same_walk": True},
        {"ramp_cycles": 1.0, "warmup_cycles": 1.5, "same_walk": True},
        {"timestep": 0.0005, "same_walk": True},
    ]
    assert all(w for w, r in zip(walks, robust, strict=True) if r)
    passed = [c["conditions_passed"] for c in sel["candidates"]]
    assert all(len(p) == 8 and None not in p[:7] for p in passed)
    # the finer timesteps are run for the (at most 3) leaders after the harder conditions only
    assert sum(p[7] is not None for p in passed) == min(3, sum(walks))
    # and the walk checks of each nominal validation run count as conditions too (a candidate
    # that falls passes none of them)
    assert len(sel["walk_checks"]) == 10 and "slip per stance <= 3 cm" in sel["walk_checks"]
    failed = [c["walk_checks_failed"] for c in sel["candidates"]]
    assert all(set(f) <= set(sel["walk_checks"]) for f in failed)
    assert all(len(f) == 10 for f, w in zip(failed, walks, strict=True) if not w)
    if any(walks):
        key = [
            (-sum(bool(x) for x in p) - (10 - len(f)), c["validation_fitness"], i)
            for i, (p, f, c) in enumerate(zip(passed, failed, sel["candidates"], strict=True))
            if c["walks_validation"]
        ]
        assert sel["chosen_rank"] == min(key)[2]
    else:
        assert sel["chosen_rank"] == 0
    assert saved["validation"]["fallen"] == (not any(walks))
    rows = (out / "stats.csv").read_text().strip().splitlines()
    assert rows[0].startswith("phase,mode,step,generation,best,mean")
    assert len(rows) == 1 + 2 * 2  # two phases of generation 0 + 1 generation
    # the written files play back with `equigait simulate`
    gait = load_gait(out / "best_gait.toml")
    k, b = load_sd(out / "best_sd.toml")
    assert gait.period_s > 0 and (k > 0).all() and (b > 0).all()
    assert (
        main(
            [
                "simulate",
                "--age",
                str(AGE),
                "--gait",
                str(out / "best_gait.toml"),
                "--sd",
                str(out / "best_sd.toml"),
                "--cycles",
                "2",
                "--json",
            ]
        )
        == 0
    )
    # a phenotype written by hand is checked against the run's grammar bounds, then played
    assert main(["play", str(out), str(out / "best_phenotype.txt"), "--cycles", "2", "--json"]) == 0
    hand = tmp_path / "hand.txt"
    hand.write_text("k_fore_elbow = 1e9;")
    assert "k_fore_elbow = 1e+09 is outside the grammar's bounds" in _err(
        capsys, ["play", str(out), str(hand)]
    )
    hand.write_text("period = 0.01;")
    assert "period = 0.01 is outside the grammar's bounds" in _err(capsys, ["play", str(out), str(hand)])
    # a second run on the finished directory redoes nothing and gives the same result
    again = Pipeline(tiny_config(), out).run()
    assert without_wall_times(again) == without_wall_times(result)


@pytest.mark.parametrize(
    ("approach", "optimiser"), [("parallel", "ge"), ("hybrid", "ge"), ("sequential", "cmaes")]
)
def test_other_approaches_complete_in_the_same_units(tmp_path: Path, approach: str, optimiser: str) -> None:
    params = replace(load_params(data_path("table1.toml")), generations=2, population_size=4, elite_size=1)
    result = Pipeline(
        tiny_config(approach=approach, optimiser=optimiser, params=params, timestep=0.002), tmp_path / "r"
    ).run()
    assert [p["name"] for p in result["phases"]] == [n for n, _, _ in phase_plan(approach, 2)]
    for key in ("gait_fitness", "sd_fitness", "combined_fitness", "base_gait_fitness"):
        assert result[key] >= 0
    assert result["combined_fitness"] == pytest.approx(result["gait_fitness"] + result["sd_fitness"])


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path: Path) -> None:
    args = [
        "optimise",
        "--age",
        str(AGE),
        "--generations",
        "3",
        "--population",
        "6",
        "--cycles",
        "2",
        "--validation-cycles",  # the final selection over 3 cycles, not 10: a test-sized run
        "3",
        "--selection-candidates",  # 4 of the best gaits, not 24: a test-sized selection
        "4",
        "--seed",
        "4",
        "--timestep",  # resuming does not depend on the timestep: half the steps of the 1 ms default
        "0.002",
    ]
    ref = tmp_path / "ref"
    assert main([*args, "--out", str(ref)]) == 0
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-m", "equigait.cli.main", *args, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    marker = out / "phases" / "1_gait" / "checkpoint.json"
    deadline = time.time() + 120
    while not marker.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "result.json").exists()
    assert main([*args, "--out", str(out)]) == 0
    a = json.loads((ref / "result.json").read_text())
    b = json.loads((out / "result.json").read_text())
    assert without_wall_times(a) == without_wall_times(b)


def _err(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def test_bad_input_fails_before_any_simulation(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad_params = tmp_path / "p.toml"
    bad_params.write_text("generations = 5\npopulaton_size = 10\n")
    assert "populaton_size" in _err(
        capsys, ["optimise", "--age", "300", "--params", str(bad_params), "--out", str(tmp_path / "a")]
    )
    assert "youngest supported age" in _err(capsys, ["optimise", "--age", "-3", "--out", str(tmp_path / "b")])
    assert not (tmp_path / "b").exists()
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert "not writable" in _err(capsys, ["optimise", "--age", "300", "--out", str(blocker / "run")])
    run = tmp_path / "edited"
    (run / "grammars").mkdir(parents=True)
    (run / "grammars" / "sd.bnf").write_text("<sd> ::= <k\n")
    assert "sd.bnf:1" in _err(capsys, ["optimise", "--age", "300", *TINY, "--out", str(run)])
    assert not (run / "sweep.json").exists()
    assert "approach" in _err(
        capsys, ["optimise", "--age", "300", "--approach", "zigzag", "--out", str(tmp_path / "c")]
    )


def test_result_json_writes_a_fallen_horse_inf_as_null(tmp_path: Path) -> None:
    import numpy as np

    from equigait.io import write_json

    path = tmp_path / "r.json"
    write_json(path, {"cost_of_transport": float("inf"), "xs": [np.float64("nan"), 1.5], "n": np.int64(3)})
    assert json.loads(path.read_text()) == {"cost_of_transport": None, "xs": [None, 1.5], "n": 3}


def test_result_json_names_the_walk_seed_and_old_runs_still_read(tmp_path: Path) -> None:
    """`walk_seed_fitness` is the walk seed's, apart from the base gait's (the search's start); a
    run folder from before the rename (`seed_gait_fitness`) still reads and still resumes."""
    new = tmp_path / "new" / "run"
    result = Pipeline(tiny_config(), new).run()
    saved = json.loads((new / "result.json").read_text())
    assert "seed_gait_fitness" not in saved
    assert saved["walk_seed_fitness"] == result["walk_seed_fitness"]
    # two different gaits, scored apart (walk seed about 9.4, base gait about 5.0 here)
    assert saved["walk_seed_fitness"] != saved["base_gait_fitness"]
    assert result_field(saved, "walk_seed_fitness") == saved["walk_seed_fitness"]

    old = tmp_path / "old" / "run"
    shutil.copytree(new, old)
    doc = dict(saved)
    doc["seed_gait_fitness"] = doc.pop("walk_seed_fitness")
    (old / "result.json").write_text(json.dumps(doc))
    assert result_field(doc, "walk_seed_fitness") == saved["walk_seed_fitness"]
    with pytest.raises(KeyError, match="walk_seed_fitness"):
        result_field({"base_gait_fitness": 1.0}, "walk_seed_fitness")

    # scripts/compare_runs.py reads either name: the old folder equals the new one, and a changed
    # old value is still seen as a difference
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    compare = [sys.executable, str(REPO / "scripts" / "compare_runs.py"), str(old.parent), str(new.parent)]
    r = subprocess.run(compare, capture_output=True, text=True, env=env, timeout=120)
    assert (r.returncode, r.stdout.strip()) == (0, "identical"), r.stdout + r.stderr
    doc["seed_gait_fitness"] += 1.0
    (old / "result.json").write_text(json.dumps(doc))
    r = subprocess.run(compare, capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 1 and "walk_seed_fitness" in r.stdout, r.stdout + r.stderr

    # the old folder's config.json is unchanged by the rename, so rerunning it resumes (nothing is
    # searched again) and rewrites result.json under the new name
    config, stats = (old / "config.json").read_bytes(), (old / "stats.csv").read_bytes()
    again = Pipeline(tiny_config(), old).run()
    assert (old / "config.json").read_bytes() == config
    assert (old / "stats.csv").read_bytes() == stats  # no generation run again
    assert again["walk_seed_fitness"] == saved["walk_seed_fitness"]
    assert again["best_fitness"] == saved["best_fitness"]
    assert "seed_gait_fitness" not in json.loads((old / "result.json").read_text())
