"""The phenotype language: formatting, safe parsing, bounds checks."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.anatomy import names
from equigait.errors import InputError
from equigait.gait import Curve, Gait, Term
from equigait.optimise.encoding import Box
from equigait.optimise.phenotype import (
    check_gait,
    check_sd,
    format_gait,
    format_sd,
    gait_of,
    parse_phenotype,
    sd_of,
)
from equigait.optimise.space import gait_space, sd_space


def _seed() -> Gait:
    # a subtracted term (negative amplitude) and a cosine, as optimised gaits hold them
    curves = {
        ch: Curve(1.0 + i, (Term(10.0 + i, 1, 0.3 * i), Term(2.0, 2, -0.5), Term(-1.5, 3, 0.0, "cos")))
        for i, ch in enumerate(names.gait_channels())
    }
    return Gait(1.1, curves)


def test_format_then_parse_round_trips_the_gait() -> None:
    seed = _seed()
    space = gait_space(seed)
    text = format_gait(seed, space)
    ph = parse_phenotype(text)
    check_gait(ph, space)
    gait = gait_of(ph, limb_phases=seed.limb_phases)
    t = np.linspace(0, 1, 50)
    from equigait.gait import targets

    np.testing.assert_allclose(
        targets(gait, names.joint_names(), t), targets(seed, names.joint_names(), t), atol=1e-5
    )


def test_sd_round_trip_and_bounds() -> None:
    k = np.arange(1, 13) * 100.0
    b = k * 0.05
    space = sd_space(k, b)
    ph = parse_phenotype(format_sd(k, b, space.channels))
    check_sd(ph, space)
    k2, b2 = sd_of(ph, space.channels)
    np.testing.assert_allclose(k2, k, rtol=1e-5)
    np.testing.assert_allclose(b2, b, rtol=1e-5)
    with pytest.raises(InputError, match=r"k_neck = 1000 is outside the grammar's bounds \[50, 125\]"):
        check_sd(parse_phenotype(format_sd(k * np.r_[10.0, np.ones(11)], b, space.channels)), space)


def test_out_of_bounds_seed_amplitude_is_named() -> None:
    seed = _seed()
    space = gait_space(seed)
    text = format_gait(seed, space).replace("= 3 + 12*sin", "= 3 + 40*sin")
    with pytest.raises(InputError, match="fore_shoulder: seed term 1 amplitude = 40"):
        check_gait(parse_phenotype(text), space)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("fore_elbow = 1 + 2*tan(1*w*t)", "expected 'sin' or 'cos'"),
        ("knee = 1", "unknown name 'knee'"),
        ("period = 1; period = 2", "given twice"),
        ("k_tail = 3", "names no gait channel"),
        ("fore_elbow = 1 + 2*sin(1*w*t", "expression ended"),
        ("fore_elbow = __import__('os')", "unexpected"),
    ],
)
def test_parse_errors_are_input_errors(text: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        parse_phenotype(text)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="abcdefghiknorstw_=;+-*()0123456789. ", max_size=80))
def test_parser_never_raises_anything_but_input_error(text: str) -> None:
    with contextlib.suppress(InputError):
        parse_phenotype(text)


def test_cmaes_box_decodes_to_in_bounds_phenotypes() -> None:
    seed = _seed()
    gs = gait_space(seed)
    ss = sd_space(np.full(12, 1000.0), np.full(12, 50.0))
    box = Box(gait=gs, sd=ss)
    rng = np.random.default_rng(0)
    for u in [box.centre(), rng.uniform(-0.5, 1.5, box.dimension)]:
        ph = parse_phenotype(box.decode(u))
        check_gait(ph, gs)
        check_sd(ph, ss)
    centre = parse_phenotype(box.decode(box.centre()))
    assert centre.k["neck"] == pytest.approx(1000.0)
    assert centre.period_s == pytest.approx(seed.period_s)


def test_centre_genomes_map_to_the_seed_gait_and_the_swept_sd() -> None:
    from equigait.ge import map_genome, parse_grammar
    from equigait.optimise.grammar_writer import combined_grammar, gait_centre_genome, sd_genome

    seed = _seed()
    gs = gait_space(seed)
    k, b = np.arange(1, 13) * 100.0, np.arange(1, 13) * 5.0
    ss = sd_space(k, b)
    res = map_genome(parse_grammar(combined_grammar(ss, gs)), sd_genome(ss, k, b) + gait_centre_genome(gs))
    assert res.valid and res.wraps == 0
    ph = parse_phenotype(res.phenotype)
    check_gait(ph, gs)
    check_sd(ph, ss)
    t = np.linspace(0, 1, 40)
    from equigait.gait import targets

    np.testing.assert_allclose(
        targets(gait_of(ph, limb_phases=seed.limb_phases), names.joint_names(), t),
        targets(seed, names.joint_names(), t),
        atol=1e-5,
    )
    k2, b2 = sd_of(ph, ss.channels)
    np.testing.assert_allclose(k2, k, rtol=0.02)  # the nearest of 51 grid values
    np.testing.assert_allclose(b2, b, rtol=0.02)
