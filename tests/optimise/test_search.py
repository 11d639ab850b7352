"""The one search interface: GE and CMA-ES start from the same evaluated point, leave an archive that
the same final selection reads, and are counted the same way in result.json."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from test_pipeline import tiny_config

from equigait.ge import load_params
from equigait.io import data_path
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.search import ARCHIVE_NAME, ArchiveRecorder

KINDS = {"sweep", "search", "selection", "report"}


def _config(**kw: object) -> OptimiseConfig:
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=4, elite_size=1)
    return tiny_config(params=params, **kw)


def _check_accounting(result: dict, out: Path) -> None:
    by_kind = result["evaluations_by_kind"]
    assert set(by_kind) == KINDS and result["evaluations"] == sum(by_kind.values())
    sweep = json.loads((out / "sweep.json").read_text())  # 2 x 2, and any rows it grew
    assert by_kind["sweep"] == len(sweep["k_multipliers"]) * len(sweep["b_multipliers"]) >= 4
    assert by_kind["report"] == 4
    assert by_kind["search"] == sum(p["evaluations"] for p in result["phases"]) > 0
    sel = result["selection"]
    assert sel is not None and len(sel["candidates"]) > 0
    # each candidate is simulated nominally and under each harder condition; the leaders also at
    # each finer timestep (compared with their nominal runs above)
    # (the finer timesteps; the other starts ask the same walk too, of every candidate)
    fine = [i for i, c in enumerate(sel["conditions"]) if "timestep" in c]
    leaders = sum(c["conditions_passed"][fine[0]] is not None for c in sel["candidates"]) if fine else 0
    n_harder = len(sel["conditions"]) - len(fine)
    expected = len(sel["candidates"]) * (1 + n_harder) + leaders * len(fine)
    assert by_kind["selection"] == sel["evaluations"] == expected
    last = out / "phases" / f"{len(result['phases']) - 1}_{result['phases'][-1]['name']}"
    archive = ArchiveRecorder(last / ARCHIVE_NAME, None).archive()
    # the candidates are the archive's best, and the chosen one is the run's answer
    assert [c["fitness"] for c in sel["candidates"]] == [f for _, f in archive.best(len(sel["candidates"]))]
    assert result["best_fitness"] == sel["candidates"][sel["chosen_rank"]]["fitness"]


def test_ge_without_fitness_cache_runs_end_to_end(tmp_path: Path) -> None:
    cfg = _config()
    cfg = replace(cfg, params=replace(cfg.params, fitness_cache=False))
    result = Pipeline(cfg, tmp_path / "r").run()
    _check_accounting(result, tmp_path / "r")
    # without the cache a phenotype met twice is simulated twice: the archive holds it once
    archive = ArchiveRecorder(tmp_path / "r" / "phases" / "1_gait" / ARCHIVE_NAME, None).archive()
    assert result["phases"][1]["evaluations"] >= len(archive) > 0


def test_cmaes_gets_the_start_point_the_selection_and_the_accounting_of_ge(tmp_path: Path) -> None:
    results = {}
    for optimiser in ("ge", "cmaes"):
        out = tmp_path / optimiser
        results[optimiser] = Pipeline(_config(optimiser=optimiser), out).run()
        _check_accounting(results[optimiser], out)
        archive = ArchiveRecorder(out / "phases" / "0_sd" / ARCHIVE_NAME, None).archive()
        first = json.loads((out / "phases" / "0_sd" / ARCHIVE_NAME).read_text().splitlines()[0])
        results[optimiser]["start"] = (first["phenotypes"][0], first["fitness"][0], len(archive))
    ge, cm = results["ge"]["start"], results["cmaes"]["start"]
    # generation 0 of both searches evaluated the grammar's centre first, with the same fitness
    assert ge[:2] == cm[:2]
    assert set(results["ge"]["evaluations_by_kind"]) == set(results["cmaes"]["evaluations_by_kind"])
    for r in results.values():
        assert r["phases"][0]["best_fitness"] <= ge[1]  # no search ends worse than its start


def test_archive_keeps_the_first_value_and_skips_a_batch_cut_short(tmp_path: Path) -> None:
    path = tmp_path / ARCHIVE_NAME
    rec = ArchiveRecorder(path, None)
    assert rec.evaluate(lambda ps: [float(len(p)) for p in ps], ["a", "bb"]) == [1.0, 2.0]
    rec.evaluate(lambda ps: [float("nan") for _ in ps], ["bb", "ccc"])
    with path.open("a") as fh:
        fh.write('{"phenotypes": ["dddd"], "fitn')  # a kill in the middle of a write
    again = ArchiveRecorder(path, None).archive()
    assert dict(again.entries) == {"a": 1.0, "bb": 2.0, "ccc": 1e8}
    assert again.best(2) == [("a", 1.0), ("bb", 2.0)]
    path.write_text('{"phenotypes": ["a"], "fit\n{"phenotypes": ["b"], "fitness": [1.0]}\n')
    with pytest.raises(Exception, match="line 1 is damaged"):
        ArchiveRecorder(path, None)
