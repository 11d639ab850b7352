"""The credible-walk checks run the real simulation and can fail."""

from __future__ import annotations

import numpy as np

from equigait.anatomy import build_spec
from equigait.fitness.walk_checks import check_walk
from equigait.gait.seed import seed_gait
from equigait.optimise.default_walk import default_walk, scaled_gait


def test_checks_fail_for_a_walk_that_falls() -> None:
    spec = build_spec(365.0)
    w = default_walk(spec)
    # the unoptimised reconstructed seed walk on much too soft joints: it falls
    falls = scaled_gait(seed_gait(), spec.hip_height_m, build_spec(10_000.0).hip_height_m)
    report = check_walk(spec, falls, w.kp * 0.05, w.kv * 0.05, cycles=3.0)
    names = [c.name for c in report.checks]
    assert len(names) == len(set(names)) == report.total == 19
    by = {c.name: c for c in report.checks}
    assert not by["never falls"].passed
    assert by["omega*dt <= 1 every joint"].passed  # 0.05 x the calibrated gains
    assert report.passed < report.total
    # far too stiff gains fail the numerical-margin check
    stiff = check_walk(spec, w.gait, w.kp * 50.0, w.kv, cycles=2.0)
    assert not {c.name: c for c in stiff.checks}["omega*dt <= 1 every joint"].passed
    assert np.isfinite(report.nominal.speed_mps[0])
