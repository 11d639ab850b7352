"""Shared fixtures: the project's real horse model, the test fixture horse, and recorded walks."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from equigait.anatomy.build import build_spec
from equigait.export import Motion, motion_from_qpos
from equigait.physics.model import build_model

from .horse_fixture import PERIOD_S, fixture_model, record_walk


@pytest.fixture(scope="session")
def adult_model() -> mujoco.MjModel:
    return build_model(build_spec(4 * 365))


@pytest.fixture(scope="session")
def foal_model() -> mujoco.MjModel:
    return build_model(build_spec(90))


@pytest.fixture(scope="session")
def odd_model() -> mujoco.MjModel:
    """The fixture horse: a rotated body frame, a box hoof, an ellipsoid head."""
    return fixture_model()


@pytest.fixture(scope="session")
def adult_motion(adult_model: mujoco.MjModel) -> Motion:
    """A real MuJoCo simulation of the adult, driven by walk-like targets, one cycle taken from it."""
    t, q = record_walk(adult_model, period_s=PERIOD_S, cycles=2.0)
    assert np.all(np.isfinite(q))
    return motion_from_qpos(adult_model, t, q, PERIOD_S, metadata={"horse_id": "adult", "age_days": 1460})
