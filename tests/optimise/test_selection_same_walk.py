"""The final selection's timestep and start conditions: 'the same walk' means what the walk checks
mean (the timestep checks: footfall, speed within 5 %, duty within 0.03; the start checks:
footfall, speed within 10 %)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from equigait.anatomy import build_spec
from equigait.optimise.default_walk import default_walk
from equigait.optimise.selection import _order, _same_start_walk, _same_walk
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig


@pytest.fixture(scope="module")
def metrics():
    spec = build_spec(700)
    w = default_walk(spec)
    return simulate(spec, [w.gait], w.kp, w.kv, SimConfig(cycles=4)).metrics


def test_a_walk_is_the_same_walk_as_itself(metrics):
    assert _same_walk(metrics, metrics).tolist() == [True]


@pytest.mark.parametrize(
    "change",
    [
        lambda m: {"speed_mps": m.speed_mps * 1.06},  # speed 6 % off (limit 5 %)
        lambda m: {"duty_factors": m.duty_factors + np.array([[0.0, 0.0, 0.04, 0.0]])},  # one hoof 0.04
        lambda m: {"footfall_order": ("LH,RF,RH,LF",)},  # another sequence
        lambda m: {"fallen": np.array([True])},
    ],
)
def test_a_different_walk_at_the_finer_timestep_is_not(metrics, change):
    assert _same_walk(metrics, replace(metrics, **change(metrics))).tolist() == [False]


def test_within_the_limits_is_the_same_walk(metrics):
    close = replace(metrics, speed_mps=metrics.speed_mps * 1.04, duty_factors=metrics.duty_factors + 0.02)
    assert _same_walk(metrics, close).tolist() == [True]


@pytest.mark.parametrize(
    ("change", "same"),
    [
        (lambda m: {}, True),
        (lambda m: {"speed_mps": m.speed_mps * 0.91}, True),  # 9 % slower (limit 10 %)
        (lambda m: {"duty_factors": m.duty_factors + 0.04}, True),  # the start checks ask no duty
        (lambda m: {"speed_mps": m.speed_mps * 0.89}, False),  # 11 %: another, slower walk
        (lambda m: {"footfall_order": ("LH,RF,RH,LF",)}, False),
        (lambda m: {"fallen": np.array([True])}, False),
    ],
)
def test_another_start_is_the_same_walk_by_the_start_checks_limits(metrics, change, same):
    assert _same_start_walk(metrics, replace(metrics, **change(metrics))).tolist() == [same]


def test_the_starts_rank_after_the_other_conditions() -> None:
    """_order(first, then, fitness, walks): more of the first conditions wins over any number of the
    others; the others decide between equals, then the fitness; a candidate that falls is left out."""
    first = np.array([5, 4, 5, 6])
    then = np.array([0, 2, 1, 2])
    fitness = np.array([2.0, 1.0, 3.0, 0.5])
    walks = np.array([True, True, True, False])
    assert _order(first, then, fitness, walks).tolist() == [2, 0, 1]
    assert _order(first, np.zeros(4, dtype=int), fitness, walks).tolist() == [0, 2, 1]
