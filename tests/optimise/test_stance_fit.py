"""The stance fit makes the walk seed's trunk-fixed stance a steady one on the model's own limbs."""

from __future__ import annotations

import pytest

from equigait.anatomy import build_spec
from equigait.gait.seed import seed_gait
from equigait.optimise.config import ADULT_AGE_DAYS
from equigait.optimise.stance_fit import StanceFitConfig, fit_stance
from equigait.physics.model import build_model


@pytest.fixture(scope="module")
def fit():
    model = build_model(build_spec(ADULT_AGE_DAYS))
    # a coarse fit (50 phases, 3 harmonics) keeps the test short; the shipped fit uses the defaults
    cfg = StanceFitConfig(samples=50, harmonics=3, max_evaluations=60)
    return fit_stance(model, seed_gait(), speed_mps=0.95, config=cfg)


def test_fore_and_hind_stances_sweep_alike_and_near_the_target(fit):
    before = fit.before["LF"].sweep_m / fit.before["LH"].sweep_m
    after = fit.after["LF"].sweep_m / fit.after["LH"].sweep_m
    assert before > 1.15  # the reconstruction: fore sweeps ~20 % further than hind
    assert after == pytest.approx(1.0, abs=0.05)
    for s in fit.after.values():
        assert s.sweep_m == pytest.approx(fit.target_sweep_m, rel=0.1)


def test_stance_is_flatter_and_the_swing_clears_the_ground(fit):
    for hoof in ("LF", "LH"):
        assert fit.after[hoof].height_range_m < 0.6 * fit.before[hoof].height_range_m
        assert fit.after[hoof].max_pitch_deg < fit.before[hoof].max_pitch_deg
        assert fit.after[hoof].swing_clearance_m > 0.03


def test_only_limb_channels_change_and_curves_stay_in_the_gait_family(fit):
    seed = seed_gait()
    assert fit.gait.period_s == seed.period_s and fit.gait.limb_phases == seed.limb_phases
    for ch in ("neck", "head"):
        assert fit.gait.curve(ch) == seed.curve(ch)
    for curve in fit.gait.curves.values():
        assert all(t.harmonic == int(t.harmonic) and t.amplitude_deg >= 1.0 for t in curve.terms)


def test_a_hind_only_fit_keeps_the_fore_curves_and_lengthens_the_hind_sweep():
    model = build_model(build_spec(ADULT_AGE_DAYS))
    cfg = StanceFitConfig(samples=50, harmonics=3, max_evaluations=60)
    seed = seed_gait()
    hind = fit_stance(model, seed, speed_mps=1.2, config=cfg, hooves=("LH",))
    assert set(hind.after) == {"LH"}
    for ch in seed.curves:
        if not ch.startswith("hind"):
            assert hind.gait.curve(ch) == seed.curve(ch), ch
    assert hind.gait.curve("hind_hip") != seed.curve("hind_hip")
    assert hind.after["LH"].sweep_m > hind.before["LH"].sweep_m
    with pytest.raises(ValueError, match="hooves"):
        fit_stance(model, seed, speed_mps=1.2, config=cfg, hooves=("RF",))
