"""Plots of a run: best and average fitness per generation (matplotlib, no display needed)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fitness_plot(rows: Sequence[Mapping[str, Any]], path: Path, *, title: str) -> None:
    """One line pair (best, mean) per phase, against the run's global generation step."""
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    phases: dict[str, list[Mapping[str, Any]]] = {}
    for r in rows:
        phases.setdefault(str(r["phase"]), []).append(r)
    for i, (name, rs) in enumerate(phases.items()):
        step = [int(r["step"]) for r in rs]
        color = f"C{i}"
        ax.plot(step, [float(r["best"]) for r in rs], color=color, lw=2, label=f"{name}: best")
        ax.plot(step, [float(r["mean"]) for r in rs], color=color, lw=1, ls="--", label=f"{name}: average")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness (lower is better)")
    ax.set_yscale("log")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = path.with_name(path.name + ".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(path)
