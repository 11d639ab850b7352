"""Quartic symbolic regression, 30 seeded runs with Table-1-like settings: success rate and plot.

Settings: Table 1 (pop 75, 50 generations, elite 7, tournament 3, RampedFullGrow depth 10,
crossover 0.9, mutation 0.02, 3 wraps) with GEVA's variable crossover point; a run stops when
solved (sum of absolute errors < 1e-9). Pass ``--fixed`` for Table 1's fixed point. Writes
``ge_quartic.png`` (mean best fitness per generation) into the directory given (default: cwd).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from equigait.ge import Engine, load_grammar, load_params
from equigait.ge.problems import SOLVED_ERROR, quartic_fitness, quartic_grammar_path, table1_params_path


def main() -> None:
    fixed = "--fixed" in sys.argv
    out_dir = Path(next((a for a in sys.argv[1:] if not a.startswith("--")), "."))
    g = load_grammar(quartic_grammar_path())
    p = dataclasses.replace(
        load_params(table1_params_path()),
        fixed_point_crossover=fixed,
        stop_when_solved=True,
        solved_fitness=SOLVED_ERROR,
    )
    t = time.perf_counter()
    curves = np.zeros((30, p.generations + 1))
    solved = 0
    for seed in range(30):
        res = Engine(g, p, seed=seed).run(quartic_fitness)
        best = [s.best for s in res.stats]
        curves[seed] = best + [best[-1]] * (p.generations + 1 - len(best))  # solved runs stay solved
        solved += res.best_fitness < SOLVED_ERROR
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(curves.mean(axis=0), label="mean best fitness (30 runs)")
    ax.set_xlabel("generation")
    ax.set_ylabel("sum of absolute errors")
    ax.set_title(f"quartic, {'fixed' if fixed else 'variable'} crossover point: {solved}/30 solved")
    ax.legend()
    png = out_dir / "ge_quartic.png"
    fig.savefig(png, dpi=100)
    print(f"wrote {png}; {time.perf_counter() - t:.1f} s")
    print(f"solved={solved}/30 crossover={'fixed' if fixed else 'variable'}")


if __name__ == "__main__":
    main()
