"""Property: any walker beats any fallen candidate, which beats any diverged one; never NaN."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from equigait.anatomy.names import joint_names
from equigait.fitness import GaitFitnessConfig, SDFitnessConfig, gait_fitness, sd_fitness
from equigait.physics.metrics_types import Metrics

anything = st.floats(allow_nan=True, allow_infinity=True, width=64)
plausible = st.floats(min_value=-1e6, max_value=1e6)


@st.composite
def metrics(draw: st.DrawFn) -> Metrics:
    b = draw(st.integers(1, 12))
    vals = st.one_of(anything, plausible)

    def vec(shape: tuple[int, ...] = (b,)) -> np.ndarray:
        return draw(arrays(np.float64, shape, elements=vals))

    return Metrics(
        distance_m=vec(),
        speed_mps=vec(),
        energy_j=vec(),
        cost_of_transport=vec(),
        stride_length_m=vec(),
        relative_stride_length=vec(),
        duty_factor=vec(),
        duty_factors=vec((b, 4)),
        footfall_phases=vec((b, 4)),
        footfall_order=("LH,LF,RH,RF",) * b,
        support_fraction=vec(),
        positive_work_cot=vec(),
        mechanical_power_w_per_kg=vec(),
        planted_duty_factors=vec((b, 4)),
        slip_per_stance_m=vec((b, 4)),
        touchdowns_per_cycle=vec((b, 4)),
        peak_hoof_load_n_per_kg=vec((b, 2)),
        lateral_drift_m=vec(),
        heading_change_deg=vec(),
        crab_angle_deg=vec(),
        tracking_rms_deg=vec(),
        tracking_rms_per_joint_deg=vec((b, len(joint_names()))),
        fallen=draw(arrays(np.bool_, (b,))),
        upright_fraction=vec(),
        diverged=draw(arrays(np.bool_, (b,))),
        period_s=vec(),
        hip_height_m=draw(st.floats(0.5, 2.0)),
        mass_kg=draw(st.floats(30.0, 900.0)),
    )


weights = st.floats(0.0, 1e3)
gait_configs = st.builds(
    GaitFitnessConfig,
    w_distance=weights,
    w_stride=weights,
    w_duty=weights,
    w_energy=weights,
    w_footfall=weights,
    w_support=weights,
    error_cap=st.floats(1e-3, 1e3),
)
sd_configs = st.builds(SDFitnessConfig, w_tracking=weights, w_worst_joint=weights, w_energy=weights)


def _check_order(score: np.ndarray, m: Metrics) -> None:
    assert score.dtype == np.float64 and score.shape == (m.batch_size,)
    assert np.all(np.isfinite(score))
    diverged = m.diverged
    fallen = m.fallen & ~diverged
    walked = ~m.fallen & ~diverged
    if walked.any() and fallen.any():
        assert score[walked].max() < score[fallen].min()
    if (walked | fallen).any() and diverged.any():
        assert score[walked | fallen].max() < score[diverged].min()


@settings(max_examples=60, deadline=None)
@given(metrics(), gait_configs, st.integers(1, 50))
def test_gait_fitness_ranks_failures_last(m: Metrics, cfg: GaitFitnessConfig, cycles: int) -> None:
    score = gait_fitness(m, cfg, cycles=cycles)
    _check_order(score, m)
    walked = ~m.fallen & ~m.diverged
    assert np.all(score[walked] <= cfg.walking_bound)
    assert np.all(score >= 0)


@settings(max_examples=60, deadline=None)
@given(metrics(), sd_configs)
def test_sd_fitness_ranks_failures_last(m: Metrics, cfg: SDFitnessConfig) -> None:
    score = sd_fitness(m, cfg)
    _check_order(score, m)
    walked = ~m.fallen & ~m.diverged
    assert np.all(score[walked] <= cfg.walking_bound)


def test_fallen_candidates_rank_by_time_upright() -> None:
    from tests.fitness.conftest import ideal_metrics

    m = ideal_metrics(3, fallen=np.ones(3, dtype=bool), upright_fraction=np.array([0.2, 0.9, 0.5]))
    score = gait_fitness(m, GaitFitnessConfig(), cycles=10)
    assert score[1] < score[2] < score[0]
