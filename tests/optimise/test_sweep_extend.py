"""The s-d sweep grows its grid past the edge its best double sits on (optimise/sweep.py), on the
real simulation: the box's own doubles keep their scores bit for bit, growth follows the grid's
spacing, stops at the spring limit and at `extend_steps`, and the best is interior or pinned."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.ge import load_params
from equigait.optimise.calibration_data import BaseRange, data_path
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.sweep import SweepResult, _grown, sweep
from equigait.physics.model import build_model
from equigait.physics.stability import max_k_multiplier, omega_dt, spring_limit


def _pipeline(tmp_path: Path) -> Pipeline:
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=4, elite_size=1)
    return Pipeline(OptimiseConfig(age_days=365.0, params=params, cycles=2.0), tmp_path / "run")


def _sweep(p: Pipeline, box: BaseRange, **kw: object) -> SweepResult:
    ev = p.evaluator("sd", p.base_gait, [0.0] * 12, [0.0] * 12)
    return sweep(ev, p.base_gait, p.start.base_kp, p.start.base_kv, box, k_steps=2, b_steps=2, **kw)  # type: ignore[arg-type]


def test_one_step_past_either_end() -> None:
    even = np.array([1.0, 1.5, 2.0])
    assert _grown(even, True, False, np.inf) == 0.5
    assert _grown(even, False, False, np.inf) == 2.5
    assert _grown(even, False, False, 2.4) is None  # past the spring limit: no row
    assert _grown(np.array([0.25, 0.7]), True, False, np.inf) == 0.125  # an even step would reach 0
    assert _grown(np.array([1.0, 2.0]), True, True, np.inf) == 0.5  # geometric
    assert _grown(np.array([1.0, 2.0]), False, True, np.inf) == 4.0
    assert _grown(np.array([1.0]), False, False, np.inf) is None  # a one-value axis has no step


def test_the_spring_limit_is_where_omega_dt_reaches_one(tmp_path: Path) -> None:
    p = _pipeline(tmp_path)
    model = build_model(p.spec)
    s = max_k_multiplier(model, p.start.base_kp, 0.001)
    assert s == spring_limit(p.spec, p.start.base_kp, 0.001)
    assert omega_dt(model, p.start.base_kp * s, 0.001).max() == pytest.approx(1.0, rel=1e-12)
    assert max_k_multiplier(model, p.start.base_kp, 0.002) == pytest.approx(s / 4, rel=1e-12)


def test_the_grid_grows_past_the_edge_and_keeps_the_box_scores(tmp_path: Path) -> None:
    p = _pipeline(tmp_path)
    box = BaseRange((1.2, 1.6), (0.4, 0.8))
    alone = _sweep(p, box)
    assert alone.on_edge  # a 2 x 2 grid has no interior
    grown = _sweep(p, box, extend_steps=3)
    km, bm = np.array(grown.k_multipliers), np.array(grown.b_multipliers)
    assert len(km) * len(bm) > 4  # it grew
    assert len(km) <= 2 + 2 * 3 and len(bm) <= 2 + 2 * 3
    assert np.allclose(np.diff(km), 0.4) and np.allclose(np.diff(bm[bm >= 0.4]), 0.4)
    for a, row, fell in zip(alone.k_multipliers, alone.scores, alone.fallen, strict=True):
        i = grown.k_multipliers.index(a)
        for c, score, f in zip(alone.b_multipliers, row, fell, strict=True):
            j = grown.b_multipliers.index(c)
            assert grown.scores[i][j] == score and grown.fallen[i][j] == f  # the same bits
    i, j = grown.k_multipliers.index(grown.best[0]), grown.b_multipliers.index(grown.best[1])
    assert grown.scores[i][j] == min(min(r) for r in grown.scores)
    # interior, or pinned on an edge that grew its 3 steps (b below 0.4 halves: 0.2, 0.1, 0.05)
    if grown.on_edge:
        assert (i in (0, len(km) - 1) and len(km) >= 5) or (j in (0, len(bm) - 1) and len(bm) >= 5)


def test_the_spring_limit_stops_k_and_zero_steps_is_the_box(tmp_path: Path) -> None:
    p = _pipeline(tmp_path)
    box = BaseRange((1.2, 1.6), (0.4, 0.8))
    pinned = _sweep(p, box, extend_steps=3, k_limit=1.7)
    # its best sits on the top k row (1.6): with room it grows a row (the test above), here it cannot
    assert max(pinned.k_multipliers) == 1.6 and pinned.best[0] == 1.6 and pinned.on_edge
    assert _sweep(p, box, extend_steps=0) == _sweep(p, box)


def test_a_bad_step_count_is_named() -> None:
    params = load_params(data_path("table1.toml"))
    with pytest.raises(InputError, match="--sweep-extend"):
        OptimiseConfig(age_days=365.0, params=params, sweep_extend_steps=-1)


def test_every_config_carries_the_steps_and_older_folders_read_back_the_box_alone() -> None:
    import inspect

    from equigait.experiments.design import ExperimentConfig, run_specs
    from equigait.herd.config import HerdConfig
    from equigait.optimise import library
    from equigait.optimise.config import SWEEP_EXTEND_STEPS

    params = load_params(data_path("table1.toml"))
    cfg = OptimiseConfig(age_days=365.0, params=params)
    assert inspect.signature(library.optimise).parameters["sweep_extend_steps"].default == SWEEP_EXTEND_STEPS
    assert cfg.sweep_extend_steps == 4 and cfg.to_json()["sweep_extend_steps"] == 4
    older = {k: v for k, v in cfg.to_json().items() if k != "sweep_extend_steps"}
    assert OptimiseConfig.from_json(older).sweep_extend_steps == 0  # a run folder from before
    assert "sweep_extend_steps" not in replace(cfg, sweep_extend_steps=0).to_json()
    herd = HerdConfig(count=1, ages=(365.0, 365.0), sweep_extend_steps=2)
    assert herd.optimise_config(herd.horses()[0]).sweep_extend_steps == 2
    assert "sweep_extend_steps" not in replace(herd, sweep_extend_steps=0).to_json()
    spec = run_specs(ExperimentConfig(runs=1, models=("I",), approaches=("sequential",)))[0]
    assert spec.optimise_config().sweep_extend_steps == 4
    assert type(spec).from_json({**spec.to_json(), "sweep_extend_steps": 4}) == spec
    legacy = {k: v for k, v in spec.to_json().items() if k != "sweep_extend_steps"}
    assert type(spec).from_json(legacy).sweep_extend_steps == 0  # a manifest from before
    for make, field in (
        (
            lambda: HerdConfig(count=1, ages=(365.0, 365.0), sweep_extend_steps=-1),
            "HerdConfig.sweep_extend_steps",
        ),
        (lambda: ExperimentConfig(sweep_extend_steps=101), "ExperimentConfig.sweep_extend_steps"),
    ):
        with pytest.raises(InputError, match=field):
            make()


def test_the_command_line_names_a_bad_step_count_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from equigait.cli.main import main

    out = tmp_path / "run"
    for argv in (
        ["optimise", "--age", "365", "--sweep-extend", "-1"],
        ["herd", "--count", "2", "--sweep-extend", "-1"],
        ["experiment", "paper", "--sweep-extend", "101"],
    ):
        assert main([*argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("equigait: error: --sweep-extend") and "[0, 100]" in err[0]
        assert not out.exists()
