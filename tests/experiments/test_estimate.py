"""The design estimate's arithmetic (experiments/estimate.run_seconds), on times with a known answer."""

from __future__ import annotations

import pytest

from equigait.experiments.estimate import GenerationTimes, run_seconds

# later generations: s-d 2 s, gait 3 s, combined 4 s; generation 0: 5, 6 and 7 s; 10 s per run besides
T = GenerationTimes("I", 2.0, 3.0, 4.0, 10.0, sd_first_s=5.0, gait_first_s=6.0, combined_first_s=7.0)


@pytest.mark.parametrize(
    ("approach", "seconds"),
    [
        ("sequential", (5 + 50 * 2) + (6 + 50 * 3) + 10),  # generation 0 then 50 later ones, per phase
        ("cmaes", (5 + 50 * 2) + (6 + 50 * 3) + 10),
        ("parallel", (7 + 50 * 4) + 10),
        ("parallel_equal_time", (7 + 100 * 4) + 10),  # twice the generations
        ("hybrid", 2 * ((5 + 25 * 2) + (6 + 25 * 3)) + 10),  # s-d, gait, s-d, gait of G/2 each
    ],
)
def test_run_seconds_counts_generation_zero_apart(approach: str, seconds: float) -> None:
    assert run_seconds(T, approach, 50) == pytest.approx(seconds)


def test_a_cheaper_later_generation_lowers_the_estimate() -> None:
    # the fitness cache answers repeats after generation 0: timing every generation like the first
    # (the earlier rule) overstates a run
    same = GenerationTimes("I", 5.0, 6.0, 7.0, 10.0, sd_first_s=5.0, gait_first_s=6.0, combined_first_s=7.0)
    assert run_seconds(same, "sequential", 50) == pytest.approx(51 * (5 + 6) + 10)
    assert run_seconds(T, "sequential", 50) < run_seconds(same, "sequential", 50)
