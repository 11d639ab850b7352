"""build_spec: growth, maturity, conformation, the names contract and bad ages."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.anatomy import (
    build_spec,
    load_base_model,
    load_growth,
    mature_age_days,
    names,
    youngest_age_days,
)
from equigait.errors import InputError

BASE = load_base_model()
GROWTH = load_growth()
YOUNGEST = youngest_age_days(GROWTH)
MATURE = mature_age_days(GROWTH)


def spec_at(age: float, **kw):  # type: ignore[no-untyped-def]
    return build_spec(age, growth=GROWTH, base=BASE, **kw)


def test_names_contract() -> None:
    spec = spec_at(300)
    assert tuple(s.name for s in spec.segments) == names.body_names()
    assert tuple(j.name for j in spec.joints) == names.joint_names()
    parents = {s.name: s.parent for s in spec.segments}
    for j in spec.joints:
        assert parents[j.child] == j.parent


@pytest.mark.parametrize("age", [YOUNGEST, 60, 140, 300, 588, 900])
def test_total_mass_follows_the_growth_curve(age: float) -> None:
    spec = spec_at(age)
    expected = BASE.mass_kg * GROWTH.laws["body_mass"].fraction(age)
    assert spec.mass_kg == pytest.approx(expected, rel=0.01)
    assert sum(s.mass_kg for s in spec.segments) == pytest.approx(spec.mass_kg, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(YOUNGEST, 3000.0), st.floats(YOUNGEST, 3000.0))
def test_mass_and_heights_grow_monotonically(a: float, b: float) -> None:
    young, old = spec_at(min(a, b)), spec_at(max(a, b))
    assert young.mass_kg <= old.mass_kg
    assert young.hip_height_m <= old.hip_height_m
    assert young.withers_height_m <= old.withers_height_m
    for s_young, s_old in zip(young.segments, old.segments, strict=True):
        assert s_young.mass_kg <= s_old.mass_kg * (1 + 1e-12)


def test_hip_height_follows_its_curve_and_cannons_plateau() -> None:
    adult = spec_at(MATURE)
    for age in (YOUNGEST, 100, 300):
        spec = spec_at(age)
        frac = GROWTH.laws["hip_height"].fraction(age)
        assert spec.hip_height_m == pytest.approx(adult.hip_height_m * frac, rel=1e-9)
    # Thompson 1995: cannons are mature from ~140 d although the horse is still growing.
    at_150 = spec_at(150)
    assert at_150.segment("left_fore_cannon").length_m == pytest.approx(
        adult.segment("left_fore_cannon").length_m
    )
    assert at_150.hip_height_m < 0.9 * adult.hip_height_m
    assert spec_at(YOUNGEST).segment("left_hind_cannon").length_m < adult.segment("left_hind_cannon").length_m


def test_adult_matches_the_base_data_file() -> None:
    adult = spec_at(MATURE)
    old = spec_at(10 * MATURE)
    assert (adult.segments, adult.joints, adult.hip_height_m) == (old.segments, old.joints, old.hip_height_m)
    assert adult.mass_kg == pytest.approx(BASE.mass_kg, rel=1e-12)
    assert adult.segment("trunk").mass_kg == pytest.approx(BASE.trunk["mass_kg"] * BASE.mass_scale)
    assert adult.segment("trunk").length_m == pytest.approx(BASE.trunk["length_m"])
    for seg in adult.segments[1:]:
        limb_key = seg.name if seg.name in ("neck", "head") else "_".join(seg.name.split("_")[1:])
        data = BASE.segments[limb_key]
        assert seg.mass_kg == pytest.approx(data.mass_kg * BASE.mass_scale, rel=1e-12)
        assert seg.length_m == pytest.approx(data.length_m, rel=1e-12)
        assert seg.radius_m == pytest.approx(data.radius_m, rel=1e-12)
    # Hip-joint height of the estimates in equine-data.md (1.25-1.36 m) and Griffin's withers 1.63-1.64 m.
    assert 1.25 <= adult.hip_height_m <= 1.36
    assert adult.withers_height_m == pytest.approx(1.635, abs=0.02)
    for j in adult.joints:
        channel = names.channel_of_joint(j.name)
        assert j.standing_angle_deg == BASE.joints[channel].standing_angle_deg
        assert j.range_deg == (BASE.joints[channel].min_deg, BASE.joints[channel].max_deg)


def test_inertia_is_consistent_with_mass_and_geometry() -> None:
    for age in (YOUNGEST, 300, MATURE):
        spec = spec_at(age)
        for seg in spec.segments[1:]:
            if seg.sole is not None:
                continue  # a hoof has no child; its drawn capsule stops above the sole
            chord = math.dist((0.0, 0.0, 0.0), seg.capsules[-1].end_m)  # bones chain from the joint
            key = seg.name if seg.name in ("neck", "head") else "_".join(seg.name.split("_")[1:])
            k = BASE.segments[key].k_over_length * chord
            assert seg.inertia_kgm2[0] == pytest.approx(seg.mass_kg * k * k, rel=1e-9)
            assert seg.inertia_kgm2[2] == pytest.approx(seg.mass_kg * seg.radius_m**2 / 2, rel=1e-9)
        trunk = spec.segment("trunk")
        m, r, length = trunk.mass_kg, trunk.radius_m, trunk.length_m
        assert trunk.inertia_kgm2[1] == pytest.approx(m * (3 * r * r + length * length) / 12, rel=1e-9)


def test_limbs_reach_the_ground_at_every_age() -> None:
    for age in (YOUNGEST, 140, 588, MATURE):
        spec = spec_at(age)
        by_name = {s.name: s for s in spec.segments}
        for hoof in names.HOOVES:
            z = spec.trunk_height_m
            name = names.hoof_body(hoof)
            while name != "trunk":
                z += by_name[name].pos_m[2]
                name = by_name[name].parent
            sole = by_name[names.hoof_body(hoof)].sole
            assert sole is not None
            assert z + sole.center_m[2] - sole.half_size_m[2] == pytest.approx(0.0, abs=1e-12)


def test_conformation_scales_dimensions() -> None:
    plain = spec_at(300)
    tall = spec_at(
        300, conformation={"height": 1.1, "mass": 0.9, "width": 1.2, "girth": 1.05, "length": 0.95}
    )
    assert tall.hip_height_m == pytest.approx(1.1 * plain.hip_height_m, rel=1e-12)
    assert tall.mass_kg == pytest.approx(0.9 * plain.mass_kg, rel=1e-12)
    assert tall.stance_half_width_m == pytest.approx(1.2 * plain.stance_half_width_m, rel=1e-12)
    assert tall.segment("trunk").radius_m == pytest.approx(1.05 * plain.segment("trunk").radius_m, rel=1e-12)
    assert tall.body_length_m == pytest.approx(0.95 * plain.body_length_m, rel=1e-12)
    assert dict(tall.conformation)["height"] == 1.1


@pytest.mark.parametrize(
    ("conformation", "message"),
    [
        ({"legs": 1.1}, "unknown dimension 'legs'"),
        ({"mass": 3.0}, "out of range"),
        ({"height": float("nan")}, "finite number"),
        ({"height": "tall"}, "finite number"),
    ],
)
def test_bad_conformation(conformation, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match=message):
        spec_at(300, conformation=conformation)


@pytest.mark.parametrize("age", [YOUNGEST - 1, -5, 0, float("nan"), float("inf"), "300", None, True])
def test_bad_ages(age) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match="age"):
        spec_at(age)


def test_summary_is_json_ready() -> None:
    import json

    summary = json.loads(json.dumps(spec_at(300).summary()))
    for key in ("mass_kg", "hip_height_m", "withers_height_m", "segments"):
        assert key in summary
    assert {"name", "mass_kg", "length_m", "radius_m"} <= set(summary["segments"][0])
    assert len(summary["segments"]) == len(names.body_names())
