"""Dynamic-similarity predictions against the reference's worked walk numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.fitness import DEFAULT_FROUDE, duty_factor, froude_for_period, froude_number, predict
from equigait.fitness.froude import DUTY_TABLE


def test_default_walk_matches_reference_estimates() -> None:
    # equine-data.md Gaps item 4: 1.6 m/s, stride 1.85 m, stride 1.15 s at h 1.30 m, Fr 0.20
    t = predict(1.30)
    assert t.froude == DEFAULT_FROUDE == 0.20
    assert t.speed_mps == pytest.approx(1.6, abs=0.01)
    assert t.stride_length_m == pytest.approx(1.85, abs=0.01)
    assert t.stride_period_s == pytest.approx(1.15, abs=0.01)
    assert t.relative_stride_length == pytest.approx(t.stride_length_m / 1.30)
    assert 0.60 <= t.duty_factor <= 0.66
    assert t.period_s == t.stride_period_s
    assert t.distance_m(10) == pytest.approx(10 * t.stride_length_m)


def test_relations_hold_for_any_size() -> None:
    for h in (0.7, 1.0, 1.45):
        for fr in (0.05, 0.2, 0.35):
            t = predict(h, fr, period_s=0.9)
            assert froude_number(t.speed_mps, h) == pytest.approx(fr)
            assert t.relative_stride_length == pytest.approx(2.3 * fr**0.3)
            assert t.stride_period_s == pytest.approx(t.stride_length_m / t.speed_mps)
            assert t.distance_m(4) == pytest.approx(t.speed_mps * 4 * 0.9)


def test_froude_for_period_inverts_stride_period() -> None:
    assert froude_for_period(1.30, 1.15) == pytest.approx(0.20, abs=0.01)
    for h, period in ((0.9, 0.8), (1.3, 1.2)):
        fr = froude_for_period(h, period)
        assert predict(h, fr).stride_period_s == pytest.approx(period)


def test_duty_table_interpolation() -> None:
    for sqrt_fr, beta in DUTY_TABLE:
        assert duty_factor(sqrt_fr**2) == pytest.approx(beta)
    frs = np.linspace(0.01, 20, 50)
    betas = [duty_factor(float(f)) for f in frs]
    assert all(np.diff(betas) <= 0)  # slower gaits spend longer on the ground
    assert duty_factor(100.0) == DUTY_TABLE[-1][1]


@pytest.mark.parametrize(("h", "fr"), [(0.0, 0.2), (-1.0, 0.2), (1.3, 0.0), (1.3, math.nan), (math.inf, 0.2)])
def test_bad_inputs(h: float, fr: float) -> None:
    with pytest.raises(InputError):
        predict(h, fr)
