"""The paper's figures from `all_generations.csv` rows (matplotlib Agg, PNG).

fig3_sd_runs.png   best and average s-d fitness of every sequential run's s-d phase, per model (Fig. 3)
fig4_sd_mean.png   their mean ± sd over runs, per model, and the averaged s-d constants' score (Fig. 4)
fig5_gait.png      sequential (gait phase) vs parallel (combined search) best and average fitness per
                   generation, averaged over runs, per model (Fig. 5)
fig6_series.png    every series' best gait-scored fitness against the run's evaluations so far,
                   averaged over runs, per model: hybrid, CMA-ES and parallel_equal_time beside Fig. 5's
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from equigait.experiments.measures import GAIT_MODES  # noqa: E402

Row = Mapping[str, Any]
MODEL_COLOURS = {"I": "C0", "II": "C3"}
SERIES_COLOURS = {
    "sequential": "C0",
    "parallel": "C1",
    "hybrid": "C2",
    "cmaes": "C4",
    "parallel_equal_time": "C5",
}


def _models(rows: Sequence[Row]) -> list[str]:
    return sorted({str(r["model"]) for r in rows}, key=lambda m: (len(m), m))


def _first_sd_phase(rows: Sequence[Row], model: str) -> dict[int, list[Row]]:
    """run -> rows of the first s-d phase of the sequential runs of `model`."""
    out: dict[int, list[Row]] = {}
    for r in rows:
        if (
            r["model"] == model
            and r["approach"] == "sequential"
            and r["mode"] == "sd"
            and int(r["phase_index"]) == 0
        ):
            out.setdefault(int(r["run"]), []).append(r)
    return out


def _curve(
    rows_by_run: Mapping[int, Sequence[Row]], column: str, x: str = "generation"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean x, mean and sd of `column` over runs at each position (runs of a series have equal lengths)."""
    n = min(len(v) for v in rows_by_run.values())
    xs = np.array([[float(rs[i][x]) for i in range(n)] for rs in rows_by_run.values()])
    ys = np.array([[float(rs[i][column]) for i in range(n)] for rs in rows_by_run.values()])
    return xs.mean(axis=0), np.nanmean(ys, axis=0), np.nanstd(ys, axis=0)


def _log_if_positive(ax: Any) -> None:
    ys = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
    ys = [y[np.isfinite(y)] for y in ys if len(y)]
    lo = min((float(y.min()) for y in ys if y.size), default=1.0)
    if lo > 0:
        ax.set_yscale("log")


def _legend(ax: Any) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)


def _save(fig: Any, path: Path) -> None:
    fig.tight_layout()
    tmp = path.with_name(path.name + ".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(path)


def _empty(ax: Any, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="grey")


def fig3(rows: Sequence[Row], path: Path) -> None:
    models = _models(rows)
    fig, axes = plt.subplots(1, len(models), figsize=(5.5 * len(models), 4), dpi=100, squeeze=False)
    for ax, m in zip(axes[0], models, strict=True):
        runs = _first_sd_phase(rows, m)
        for run, rs in sorted(runs.items()):
            g = [int(r["generation"]) for r in rs]
            ax.plot(
                g,
                [float(r["best"]) for r in rs],
                color=MODEL_COLOURS.get(m, "k"),
                lw=1.2,
                alpha=0.8,
                label="best" if run == min(runs) else None,
            )
            ax.plot(
                g,
                [float(r["mean"]) for r in rs],
                color="grey",
                lw=0.8,
                ls="--",
                alpha=0.8,
                label="average" if run == min(runs) else None,
            )
        if not runs:
            _empty(ax, "no sequential runs")
        _log_if_positive(ax)
        ax.set(
            title=f"model {m}: s-d search, {len(runs)} runs",
            xlabel="generation",
            ylabel="s-d fitness (lower is better)",
        )
        ax.grid(alpha=0.3)
        _legend(ax)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    _save(fig, path)


def fig4(rows: Sequence[Row], averaged: Mapping[str, Mapping[str, Any]], path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), dpi=100)
    for col, ax in zip(("best", "mean"), axes, strict=True):
        for m in _models(rows):
            runs = _first_sd_phase(rows, m)
            if not runs:
                continue
            g, mu, sd = _curve(runs, col)
            c = MODEL_COLOURS.get(m, "k")
            ax.plot(g, mu, color=c, lw=2, label=f"model {m} ({len(runs)} runs)")
            ax.fill_between(g, np.maximum(mu - sd, 1e-3 * mu), mu + sd, color=c, alpha=0.2)  # clip: log axis
            if col == "best" and m in averaged:
                ax.axhline(
                    averaged[m]["sd_fitness"],
                    color=c,
                    ls=":",
                    lw=1.5,
                    label=f"model {m}: averaged s-d values scored",
                )
        _log_if_positive(ax)
        ax.set(
            title=f"s-d search: {'best' if col == 'best' else 'average'} fitness, mean ± sd over runs",
            xlabel="generation",
            ylabel="s-d fitness (lower is better)",
        )
        ax.grid(alpha=0.3)
        _legend(ax)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    _save(fig, path)


def _series_phase(
    rows: Sequence[Row], model: str, approach: str, phase_index: int | None = None
) -> dict[int, list[Row]]:
    """run -> rows of the gait-scored phases (or one of them) of a series."""
    out: dict[int, list[Row]] = {}
    for r in rows:
        same = r["model"] == model and r["approach"] == approach and r["mode"] in GAIT_MODES
        if same and (phase_index is None or int(r["phase_index"]) == phase_index):
            out.setdefault(int(r["run"]), []).append(r)
    return out


def fig5(rows: Sequence[Row], path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), dpi=100)
    for col, ax in zip(("best", "mean"), axes, strict=True):
        for m in _models(rows):
            for approach, ls in (("sequential", "-"), ("parallel", "--")):
                runs = _series_phase(rows, m, approach)
                if not runs:
                    continue
                g, mu, _sd = _curve(runs, col)
                ax.plot(g, mu, color=MODEL_COLOURS.get(m, "k"), ls=ls, lw=2, label=f"model {m}, {approach}")
        if not ax.get_lines():
            _empty(ax, "no sequential or parallel runs")
        _log_if_positive(ax)
        ax.set(
            title=f"{'best' if col == 'best' else 'average'} fitness, averaged over runs",
            xlabel="generation (gait phase / combined search)",
            ylabel="fitness (lower is better)",
        )
        ax.grid(alpha=0.3)
        _legend(ax)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    _save(fig, path)


def fig6(rows: Sequence[Row], path: Path) -> None:
    models = _models(rows)
    fig, axes = plt.subplots(1, len(models), figsize=(5.5 * len(models), 4), dpi=100, squeeze=False)
    for ax, m in zip(axes[0], models, strict=True):
        for approach, colour in SERIES_COLOURS.items():
            phases = sorted(
                {
                    int(r["phase_index"])
                    for r in rows
                    if r["model"] == m and r["approach"] == approach and r["mode"] in GAIT_MODES
                }
            )
            for i, p in enumerate(phases):
                runs = _series_phase(rows, m, approach, p)
                x, mu, _sd = _curve(runs, "best", x="run_evaluations")
                ax.plot(x, mu, color=colour, lw=1.8, label=approach if i == 0 else None)
        _log_if_positive(ax)
        ax.set(
            title=f"model {m}: best gait-scored fitness",
            xlabel="evaluations in the run (sweep excluded)",
            ylabel="fitness (lower is better)",
        )
        ax.grid(alpha=0.3)
        _legend(ax)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    _save(fig, path)


FIGURES = ("fig3_sd_runs.png", "fig4_sd_mean.png", "fig5_gait.png", "fig6_series.png")


def write_figures(rows: Sequence[Row], averaged: Mapping[str, Mapping[str, Any]], out: Path) -> list[Path]:
    paths = [out / name for name in FIGURES]
    fig3(rows, paths[0])
    fig4(rows, averaged, paths[1])
    fig5(rows, paths[2])
    fig6(rows, paths[3])
    return paths
