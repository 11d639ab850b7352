"""The base range is the largest all-walking rectangle of the sweep grid; edges are detected."""

from __future__ import annotations

import numpy as np

from equigait.optimise.calibrate import largest_rectangle
from equigait.optimise.sweep import SweepResult


def test_largest_rectangle_of_a_patchy_grid() -> None:
    ok = np.array(
        [
            [0, 0, 0, 0],
            [0, 1, 1, 0],
            [1, 1, 1, 0],
            [1, 1, 1, 1],
            [0, 1, 0, 1],
        ],
        dtype=bool,
    )
    rk, rb = largest_rectangle(ok)  # type: ignore[misc]
    assert (rk.start, rk.stop, rb.start, rb.stop) == (1, 4, 1, 3)  # 3 x 2 = 6 cells, all walking
    assert ok[rk, rb].all()
    # the hull of the walking cells (rows 1-4, cols 0-3) holds 5 cells that fall
    rows, cols = np.nonzero(ok)
    hull = ok[rows.min() : rows.max() + 1, cols.min() : cols.max() + 1]
    assert (~hull).sum() == 5
    assert largest_rectangle(np.zeros((3, 3), dtype=bool)) is None


def test_a_line_found_first_does_not_hide_a_block_of_the_same_area() -> None:
    # the adult's wide sweep on an elliptic friction cone (bench/results/contact_solver_2026-12-24.md):
    # a full row of 4 (k x1.11) is found before the 2 x 2 block below it (k x1.11-1.42, b x0.63-1.59)
    ok = np.zeros((11, 4), dtype=bool)
    ok[6] = True
    ok[7, 1:3] = True
    ok[8, 0] = ok[9, 3] = ok[10, 2] = True
    rk, rb = largest_rectangle(ok)  # type: ignore[misc]
    assert (rk.stop - rk.start, rb.stop - rb.start) == (1, 4)  # the largest area, a line
    rk, rb = largest_rectangle(ok, min_side=2)  # type: ignore[misc]
    assert (rk.start, rk.stop, rb.start, rb.stop) == (6, 8, 1, 3)
    assert ok[rk, rb].all()
    assert largest_rectangle(np.eye(4, dtype=bool), min_side=2) is None  # no 2 x 2 block at all


def _sweep(best: tuple[float, float]) -> SweepResult:
    return SweepResult(
        k_multipliers=(0.5, 1.0, 1.5),
        b_multipliers=(0.5, 1.0, 2.0),
        scores=((1.0,) * 3,) * 3,
        fallen=((False,) * 3,) * 3,
        best=best,
        k=(1.0,) * 12,
        b=(1.0,) * 12,
    )


def test_on_edge() -> None:
    assert not _sweep((1.0, 1.0)).on_edge
    assert _sweep((1.5, 1.0)).on_edge
    assert _sweep((1.0, 0.5)).on_edge


def test_the_range_holds_the_best_double() -> None:
    # the wide sweep of a calibration from a longer stride (bench/results/speed_levers_2026-12-24.md
    # §9), moving doubles, k x0.25-3 down, b x0.25-4 across: its largest block (k x1.42-3, b x1.59-4)
    # leaves out the best double (k x1.42, b x0.63: row 7, column 1)
    fallen = np.array(
        [
            [1, 1, 1, 1, 1, 1, 0, 0, 1, 0, 0],
            [1, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0],
            [1, 1, 1, 0, 0, 0, 1, 0, 0, 0, 0],
            [1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0],
        ],
        dtype=bool,
    ).T
    ok = ~fallen
    rk, rb = largest_rectangle(ok, min_side=2)  # type: ignore[misc]
    assert (rk.start, rk.stop, rb.start, rb.stop) == (7, 11, 2, 4)  # beside the best double
    rk, rb = largest_rectangle(ok, min_side=2, containing=(7, 1))  # type: ignore[misc]
    assert (rk.start, rk.stop, rb.start, rb.stop) == (6, 8, 0, 2)  # k x1.11-1.42, b x0.25-0.63
    assert ok[rk, rb].all() and rk.start <= 7 < rk.stop and rb.start <= 1 < rb.stop
    # a moving double on no 2 x 2 block of moving doubles (k x0.41, b x0.63), and a fallen one: none
    assert ok[2, 1] and largest_rectangle(ok, min_side=2, containing=(2, 1)) is None
    assert largest_rectangle(ok, min_side=2, containing=(0, 0)) is None
