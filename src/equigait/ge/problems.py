"""Classic GE benchmark problems (batch fitness functions, minimised)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from equigait.ge.expr import evaluate_expression
from equigait.io import data_path

QUARTIC_X = np.linspace(-1.0, 1.0, 20)
QUARTIC_Y = QUARTIC_X**4 + QUARTIC_X**3 + QUARTIC_X**2 + QUARTIC_X
SOLVED_ERROR = 1e-9


def quartic_grammar_path() -> Path:
    return data_path("grammars/quartic.bnf")


def table1_params_path() -> Path:
    return data_path("table1.toml")


def quartic_fitness(phenotypes: Sequence[str]) -> list[float]:
    """Sum of absolute errors against x^4+x^3+x^2+x on 20 even points in [-1, 1] (Koza)."""
    out = []
    for p in phenotypes:
        y = evaluate_expression(p, {"x": QUARTIC_X})
        out.append(float(np.sum(np.abs(np.broadcast_to(y, QUARTIC_X.shape) - QUARTIC_Y))))
    return out


PROBLEMS = {"quartic": quartic_fitness}
