"""The report's statistics agree with what the CSV and the runs' result.json give when recomputed here."""

from __future__ import annotations

import csv
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from equigait.experiments.claims import mann_whitney, min_possible_p


def _load(experiment: Path) -> tuple[dict, list[dict], dict]:
    summary = json.loads((experiment / "summary.json").read_text())
    with open(experiment / "all_generations.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    results = {p.parent.name: json.loads(p.read_text()) for p in (experiment / "runs").glob("*/result.json")}
    return summary, rows, results


def _by_run(rows: list[dict]) -> dict[tuple[str, str, int], list[dict]]:
    out: dict[tuple[str, str, int], list[dict]] = defaultdict(list)
    for r in rows:
        out[(r["model"], r["approach"], int(r["run"]))].append(r)
    return out


def _check_test(stat: dict, x: list[float], y: list[float], alternative: str) -> None:
    res = mannwhitneyu(x, y, alternative=alternative)
    assert stat["n_x"] == len(x) and stat["n_y"] == len(y)
    assert stat["U"] == pytest.approx(float(res.statistic))
    assert stat["p"] == pytest.approx(float(res.pvalue))
    assert stat["A"] == pytest.approx(float(res.statistic) / (len(x) * len(y)))
    assert stat["x"]["median"] == pytest.approx(float(np.median(x)))
    assert stat["y"]["mean"] == pytest.approx(float(np.mean(y)))


def test_claim_statistics_match_recomputation(experiment: Path) -> None:
    summary, rows, results = _load(experiment)
    claims = {c["id"]: c for c in summary["claims"]}
    runs = _by_run(rows)

    def gait(model: str, approach: str) -> list[float]:
        return [results[f"{model}_{approach}_{k}"]["gait_fitness"] for k in (1, 2)]

    for m in ("I", "II"):
        _check_test(
            claims["1_sequential_beats_parallel"]["statistics"][f"model {m}"],
            gait(m, "sequential"),
            gait(m, "parallel"),
            "less",
        )

    def average(model: str, approach: str) -> list[float]:
        out = []
        for k in (1, 2):
            rs = runs[(model, approach, k)]
            last = max(int(r["phase_index"]) for r in rs)
            out.append(float(np.mean([float(r["mean"]) for r in rs if int(r["phase_index"]) == last])))
        return out

    for a in ("sequential", "parallel"):
        _check_test(
            claims["2_model_II_worse_average"]["statistics"][a], average("II", a), average("I", a), "greater"
        )

    def total(approach: str, column: str) -> list[float]:
        return [sum(float(r[column]) for r in rs) for (m, a, k), rs in runs.items() if a == approach]

    pooled = claims["3_sequential_twice_compute"]["statistics"]["pooled"]
    ev = np.mean(total("sequential", "evaluations")) / np.mean(total("parallel", "evaluations"))
    wall = np.mean(total("sequential", "wall_s")) / np.mean(total("parallel", "wall_s"))
    assert pooled["evaluation_ratio"] == pytest.approx(ev)
    assert pooled["wall_time_ratio"] == pytest.approx(wall)
    # a design check judged on evaluation counts only; wall time is reported, not judged
    assert claims["3_sequential_twice_compute"]["kind"] == "design check"
    assert claims["3_sequential_twice_compute"]["held"] == (1.5 <= ev <= 2.5)
    assert all(c["kind"] == "finding" for cid, c in claims.items() if not cid.startswith("3_"))

    def sd_best(model: str) -> list[float]:
        return [
            min(float(r["best"]) for r in runs[(model, "sequential", k)] if r["phase"] == "sd")
            for k in (1, 2)
        ]

    _check_test(
        claims["5_sd_model_II_better_best"]["statistics"]["sequential s-d phase"],
        sd_best("II"),
        sd_best("I"),
        "less",
    )
    for k in (1, 2):  # the CSV's s-d best is the phase's recorded best
        assert min(sd_best("I")[k - 1 : k]) == pytest.approx(
            results[f"I_sequential_{k}"]["phases"][0]["best_fitness"]
        )


def test_tables_match_results(experiment: Path) -> None:
    summary, _rows, results = _load(experiment)
    for row in summary["quality"]:
        mine = [r for name, r in results.items() if name.startswith(f"{row['model']}_{row['approach']}_")]
        assert row["runs"] == len(mine) == 2
        for key, get in (
            ("gait_fitness", lambda r: r["gait_fitness"]),
            ("speed_mps", lambda r: r["metrics"]["speed_mps"]),
            ("fallen_rate", lambda r: float(r["validation"]["fallen"])),
        ):
            vals = [get(r) for r in mine]
            assert row[key]["mean"] == pytest.approx(np.mean(vals))
            assert row[key]["sd"] == pytest.approx(np.std(vals, ddof=1))


def test_testability_rule_and_effect_size() -> None:
    assert min_possible_p(3, 3, "less") == pytest.approx(0.05)
    assert min_possible_p(2, 2, "less") == pytest.approx(1 / 6)
    assert min_possible_p(3, 3, "two-sided") == pytest.approx(0.1)
    sep = mann_whitney([1.0, 2.0, 3.0], [4.0, 5.0, 6.0], "less")
    assert sep["testable"] and sep["significant"] and sep["p"] == pytest.approx(0.05)
    assert sep["A"] == 0.0 and sep["rank_biserial"] == -1.0
    assert not mann_whitney([1.0, 2.0, 3.0], [4.0, 5.0, 6.0], "greater")["significant"]
    small = mann_whitney([1.0, 2.0], [4.0, 5.0], "less")
    assert not small["testable"] and not small["significant"]
    rng = np.random.Generator(np.random.PCG64(7))
    x, y = rng.normal(0, 1, 30), rng.normal(1.5, 1, 30)
    big = mann_whitney(list(x), list(y), "less")
    assert big["significant"] and big["p"] < 1e-4 and big["A"] < 0.25
    # a run whose fitness is not a number is the worst run, counted and reported, never dropped
    nan = mann_whitney([1.0, math.nan], [2.0], "less")
    assert nan["n_x"] == 2 and nan["nonfinite_x"] == 1 and nan["nonfinite_y"] == 0
    assert nan["x"]["mean"] == 1.0  # descriptive statistics over the finite runs
    # x = [1, 2, 3, nan, nan, nan] vs y = [4, 5, 6]: dropping the NaNs would make x significantly
    # better (p = 0.05); as the worst runs they make it not so
    worst = mann_whitney([1.0, 2.0, 3.0, math.nan, math.inf, math.nan], [4.0, 5.0, 6.0], "less")
    assert worst["nonfinite_x"] == 3 and not worst["significant"]
    ref = mannwhitneyu([1.0, 2.0, 3.0, 1e300, 1e300, 1e300], [4.0, 5.0, 6.0], alternative="less")
    assert worst["U"] == pytest.approx(float(ref.statistic)) and worst["p"] == pytest.approx(
        float(ref.pvalue)
    )
