"""bench/cadence.py's scales: the run's own cadence is always among them, and bad ones are one line
naming --scales."""

from __future__ import annotations

import pytest

import cadence  # bench/, on the tests' path (pyproject.toml)
from equigait.errors import InputError


def test_the_runs_own_cadence_is_always_replayed() -> None:
    assert cadence.parse_scales("0.96,0.98") == [0.96, 0.98, 1.0]
    assert cadence.parse_scales("1,0.9") == [1.0, 0.9]


@pytest.mark.parametrize("text", ["", "0.9,x", "0.1", "3"])
def test_bad_scales_name_the_option(text: str) -> None:
    with pytest.raises(InputError) as e:
        cadence.parse_scales(text)
    assert e.value.source == "--scales"
