"""The paper's claims (Sections 6-7), each tested on the finished runs.

Rules (alpha = 0.05, Mann-Whitney U via scipy.stats.mannwhitneyu, exact for small untied samples):
- A comparison is *testable* when each group has >= 2 runs and even complete separation could
  reach p <= alpha (the smallest possible one-sided p is 1 / C(n1 + n2, n1): 3 v 3 runs is the
  least that can); otherwise the claim is reported "not testable" (held = null).
- A comparison is significant when p <= alpha (the exact test's rejection rule).
- A claim tested in several groups (per model, or per approach) holds when it holds in every group;
  it fails when it fails in any testable group; otherwise it is not testable.
- Effect sizes: A = U / (n1 n2), the probability that a run of the first group scores higher than
  one of the second (ties count half), and the rank-biserial correlation r = 2A - 1.
- Lower fitness is better throughout.
- Claim 3 is a design check, not a finding: sequential runs two search phases of the generations
  parallel runs once, so "about twice the computation" holds by construction. It is judged on what
  the design fixes, the ratio of mean evaluations (sequential / parallel, all models pooled) in
  [1.5, 2.5] with >= 2 runs of each approach. Wall time is reported but not judged: runs share the
  machine, and its ratio moved between 1.58 and 1.30 on reruns under load.
- Every claim carries a `kind`: "finding" (a statistical test on measured fitness) or "design check".
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy.stats import mannwhitneyu

from equigait.experiments import measures
from equigait.experiments.collect import RunRecord

ALPHA = 0.05
RATIO_RULE = (1.5, 2.5)
MIN_RUNS = 2


def _describe(v: np.ndarray) -> dict[str, float | None]:
    return {
        "mean": float(v.mean()) if v.size else None,
        "sd": float(v.std(ddof=1)) if v.size > 1 else None,
        "median": float(np.median(v)) if v.size else None,
    }


def min_possible_p(n_x: int, n_y: int, alternative: str) -> float:
    if n_x == 0 or n_y == 0:
        return 1.0
    return min(1.0, (2.0 if alternative == "two-sided" else 1.0) / math.comb(n_x + n_y, n_x))


def _worst_for_nonfinite(v: Sequence[float]) -> tuple[np.ndarray, int]:
    """(values with NaN/inf as +inf, how many there were): a run whose fitness is not a number
    (diverged, lost) is the worst run of its group, not left out of the test (lower is better)."""
    a = np.array(list(v), dtype=float)
    bad = ~np.isfinite(a)
    a[bad] = np.inf
    return a, int(bad.sum())


def mann_whitney(x: Sequence[float], y: Sequence[float], alternative: str) -> dict[str, Any]:
    """U test of x against y ("less": x tends to be lower than y). Non-finite values count as the
    worst (largest) of all, tied with each other, and are reported as `nonfinite_x` / `nonfinite_y`;
    the descriptive statistics cover the finite values."""
    xa, bad_x = _worst_for_nonfinite(x)
    ya, bad_y = _worst_for_nonfinite(y)
    n_x, n_y = int(xa.size), int(ya.size)
    mp = min_possible_p(n_x, n_y, alternative)
    out: dict[str, Any] = {
        "alternative": alternative,
        "n_x": n_x,
        "n_y": n_y,
        "nonfinite_x": bad_x,
        "nonfinite_y": bad_y,
        "x": _describe(xa[np.isfinite(xa)]),
        "y": _describe(ya[np.isfinite(ya)]),
        "min_possible_p": mp,
        "testable": n_x >= MIN_RUNS and n_y >= MIN_RUNS and mp <= ALPHA,
        "U": None,
        "p": None,
        "A": None,
        "rank_biserial": None,
        "significant": False,
    }
    if n_x == 0 or n_y == 0:
        return out
    res = mannwhitneyu(xa, ya, alternative=alternative)
    p = float(res.pvalue)
    a = float(res.statistic) / (n_x * n_y)
    out.update(U=float(res.statistic), p=p if math.isfinite(p) else 1.0, A=a, rank_biserial=2 * a - 1)
    out["significant"] = bool(out["testable"] and out["p"] <= ALPHA)
    return out


def combine(groups: dict[str, dict[str, Any]]) -> bool | None:
    tests = list(groups.values())
    if not tests:
        return None
    if any(t["testable"] and not t["significant"] for t in tests):
        return False
    return True if all(t["testable"] for t in tests) else None


def _values(
    records: Sequence[RunRecord], model: str | None, approach: str, f: Callable[[RunRecord], float]
) -> list[float]:
    return [f(r) for r in records if r.spec.approach == approach and (model is None or r.spec.model == model)]


def _models(records: Sequence[RunRecord]) -> list[str]:
    return sorted({r.spec.model for r in records}, key=lambda m: (len(m), m))


def _claim(
    cid: str,
    text: str,
    rule: str,
    held: bool | None,
    stats: dict[str, Any],
    note: str = "",
    kind: str = "finding",
) -> dict[str, Any]:
    return {
        "id": cid,
        "claim": text,
        "kind": kind,
        "rule": rule,
        "held": held,
        "statistics": stats,
        "note": note,
    }


def _small_note(groups: dict[str, dict[str, Any]]) -> str:
    small = [k for k, g in groups.items() if not g["testable"]]
    if not groups:
        return "the runs this claim needs are not in the design"
    if small:
        return (
            f"too few runs to test in {', '.join(small)} (smallest possible p "
            f"{min(groups[k]['min_possible_p'] for k in small):.3g} > alpha {ALPHA}); use more --runs"
        )
    return ""


def claim_sequential_beats_parallel(records: Sequence[RunRecord]) -> dict[str, Any]:
    groups = {
        f"model {m}": mann_whitney(
            _values(records, m, "sequential", measures.final_gait_fitness),
            _values(records, m, "parallel", measures.final_gait_fitness),
            "less",
        )
        for m in _models(records)
        if _values(records, m, "sequential", measures.final_gait_fitness)
        and _values(records, m, "parallel", measures.final_gait_fitness)
    }
    return _claim(
        "1_sequential_beats_parallel",
        "The sequential approach wins over the parallel approach in best (final gait) fitness (Sect. 7, Fig. 5).",
        "per model, one-sided U test: sequential's final gait fitness < parallel's; held if p <= 0.05 in every model",
        combine(groups),
        groups,
        _small_note(groups),
    )


def claim_model_ii_worse_average(records: Sequence[RunRecord]) -> dict[str, Any]:
    groups = {}
    for a in ("sequential", "parallel"):
        x = _values(records, "II", a, measures.average_fitness)
        y = _values(records, "I", a, measures.average_fitness)
        if x and y:
            groups[a] = mann_whitney(x, y, "greater")
    return _claim(
        "2_model_II_worse_average",
        "Model II scores worse than model I in average fitness, regardless of approach (Sect. 7, Fig. 5).",
        "per approach (sequential, parallel), one-sided U test on each run's average fitness (mean over the "
        "final phase's generations of the population average): model II > model I; held if p <= 0.05 in both",
        combine(groups),
        groups,
        _small_note(groups),
    )


def claim_sequential_twice_compute(records: Sequence[RunRecord]) -> dict[str, Any]:
    stats: dict[str, Any] = {}
    for scope in [None, *_models(records)]:
        key = "pooled" if scope is None else f"model {scope}"
        se = np.array(_values(records, scope, "sequential", lambda r: float(measures.evaluations(r))))
        pe = np.array(_values(records, scope, "parallel", lambda r: float(measures.evaluations(r))))
        sw = np.array(_values(records, scope, "sequential", measures.wall_s))
        pw = np.array(_values(records, scope, "parallel", measures.wall_s))
        if se.size and pe.size:
            stats[key] = {
                "n_sequential": int(se.size),
                "n_parallel": int(pe.size),
                "evaluations_sequential": _describe(se),
                "evaluations_parallel": _describe(pe),
                "wall_s_sequential": _describe(sw),
                "wall_s_parallel": _describe(pw),
                "evaluation_ratio": float(se.mean() / pe.mean()),
                "wall_time_ratio": float(sw.mean() / pw.mean()) if pw.mean() > 0 else None,
            }
    pooled = stats.get("pooled")
    held: bool | None = None
    note = ""
    if pooled is None or min(pooled["n_sequential"], pooled["n_parallel"]) < MIN_RUNS:
        note = f"needs >= {MIN_RUNS} runs of both sequential and parallel"
    else:
        lo, hi = RATIO_RULE
        held = bool(lo <= pooled["evaluation_ratio"] <= hi)
    note = note or (
        "a design check (sequential runs two phases of the generations parallel runs once), not a finding; "
        "wall time (the generations' only, sweep and validation excluded) is shown but not judged: runs ran "
        "side by side, so it carries the machine's load"
    )
    return _claim(
        "3_sequential_twice_compute",
        "The sequential approach takes about twice the computation of the parallel approach (Sect. 7).",
        f"design check: ratio of mean evaluations, sequential / parallel, all models pooled, within "
        f"[{RATIO_RULE[0]}, {RATIO_RULE[1]}]",
        held,
        stats,
        note,
        kind="design check",
    )


def claim_equal_time_no_catch_up(records: Sequence[RunRecord]) -> dict[str, Any]:
    f = measures.final_gait_fitness
    groups = {
        f"model {m}": mann_whitney(
            _values(records, m, "sequential", f), _values(records, m, "parallel_equal_time", f), "less"
        )
        for m in _models(records)
        if _values(records, m, "sequential", f) and _values(records, m, "parallel_equal_time", f)
    }
    improvement = {
        f"model {m}": mann_whitney(
            _values(records, m, "parallel_equal_time", f), _values(records, m, "parallel", f), "two-sided"
        )
        for m in _models(records)
        if _values(records, m, "parallel", f) and _values(records, m, "parallel_equal_time", f)
    }
    budget = {}
    for m in _models(records):
        s = _values(records, m, "sequential", lambda r: float(measures.evaluations(r)))
        p = _values(records, m, "parallel_equal_time", lambda r: float(measures.evaluations(r)))
        if s and p:
            budget[f"model {m}"] = float(np.mean(p) / np.mean(s))
    note = _small_note(groups)
    if not groups:
        note = "needs the parallel_equal_time series (parallel with twice the generations) and sequential"
    return _claim(
        "4_equal_time_no_catch_up",
        "The parallel approach given the sequential approach's computation does not catch up (Sect. 7).",
        "series parallel_equal_time = parallel with twice the generations (about sequential's evaluations); "
        "per model, one-sided U test: sequential's final gait fitness < parallel_equal_time's; held if p <= 0.05 "
        "in every model. Also reported: parallel_equal_time against parallel (two-sided) and the evaluation "
        "ratio parallel_equal_time / sequential",
        combine(groups),
        {
            "against_sequential": groups,
            "improvement_over_parallel": improvement,
            "evaluation_ratio_to_sequential": budget,
        },
        note,
    )


def claim_sd_model_ii_best(records: Sequence[RunRecord]) -> dict[str, Any]:
    x = _values(records, "II", "sequential", measures.sd_best)
    y = _values(records, "I", "sequential", measures.sd_best)
    groups = {"sequential s-d phase": mann_whitney(x, y, "less")} if x and y else {}
    return _claim(
        "5_sd_model_II_better_best",
        "In the s-d search, model II's best fitness ends better than model I's (Sect. 6.1, Fig. 4).",
        "one-sided U test on the best s-d fitness of each sequential run's s-d phase: model II < model I",
        combine(groups),
        groups,
        _small_note(groups),
    )


def _sd_start(rec: RunRecord, column: str) -> float:
    return measures.sd_start(rec, column)


def claim_sd_model_ii_worse_start(records: Sequence[RunRecord]) -> dict[str, Any]:
    groups = {}
    for col in ("best", "mean"):
        start = functools.partial(_sd_start, column=col)
        x = _values(records, "II", "sequential", start)
        y = _values(records, "I", "sequential", start)
        if x and y:
            groups[f"generation 0 {'best' if col == 'best' else 'average'}"] = mann_whitney(x, y, "greater")
    return _claim(
        "6_sd_model_II_worse_start",
        "In the earliest s-d generations both best and average fitness are worse for model II (Sect. 6.1, Fig. 3).",
        "one-sided U tests on generation 0 of each sequential run's s-d phase (best, and average): "
        "model II > model I; held if p <= 0.05 in both",
        combine(groups),
        groups,
        _small_note(groups),
    )


CLAIMS = (
    claim_sequential_beats_parallel,
    claim_model_ii_worse_average,
    claim_sequential_twice_compute,
    claim_equal_time_no_catch_up,
    claim_sd_model_ii_best,
    claim_sd_model_ii_worse_start,
)


def evaluate_claims(records: Sequence[RunRecord]) -> list[dict[str, Any]]:
    return [c(records) for c in CLAIMS]
