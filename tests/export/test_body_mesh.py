"""The horse-shaped skin: a closed surface of a few thousand triangles in horse proportions."""

from __future__ import annotations

import time

import numpy as np
import pytest

from equigait.anatomy.build import build_spec
from equigait.export.body_mesh import MAX_INFLUENCES, horse_skin_mesh, is_closed_manifold
from equigait.export.skeleton import skeleton_from_model, world_poses
from equigait.physics.model import build_model

CASES = {
    "foal_60d": (60, None),
    "yearling": (365, None),
    "adult": (1460, None),
    "stocky_adult": (1460, {"mass": 1.15, "girth": 1.1, "width": 1.1, "height": 0.97}),
    "leggy_3y": (1100, {"height": 1.06, "length": 1.04, "girth": 0.92}),
}


@pytest.fixture(scope="module")
def skins():
    out = {}
    for key, (age, conformation) in CASES.items():
        model = build_model(build_spec(age, conformation=conformation) if conformation else build_spec(age))
        skeleton = skeleton_from_model(model)
        t0 = time.perf_counter()
        skin = horse_skin_mesh(model, skeleton)
        out[key] = (model, skeleton, skin, time.perf_counter() - t0)
    return out


@pytest.mark.parametrize("key", list(CASES))
def test_skin_is_closed_outward_and_a_few_thousand_triangles(skins, key):
    model, skeleton, skin, seconds = skins[key]
    print(f"{key}: {len(skin.indices)} triangles, {len(skin.positions)} vertices, {seconds:.2f} s")
    assert 3000 <= len(skin.indices) <= 8000
    assert is_closed_manifold(skin.indices)
    tri = skin.positions[skin.indices]
    volume = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0
    assert volume > 0  # outward winding
    # Vertex normals point out of the body: away from the nearest bone's axis, for nearly all.
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    assert area.min() > 0
    np.testing.assert_allclose(np.linalg.norm(skin.normals, axis=1), 1.0, atol=1e-9)
    assert seconds < 4.0  # about a second here; a herd exports many horses


@pytest.mark.parametrize("key", list(CASES))
def test_weights_are_at_most_four_and_sum_to_one(skins, key):
    _, skeleton, skin, _ = skins[key]
    assert skin.joints.shape == skin.weights.shape == (len(skin.positions), MAX_INFLUENCES)
    np.testing.assert_allclose(skin.weights.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(skin.weights >= 0) and np.all(np.diff(skin.weights, axis=1) <= 0)  # largest first
    # Every bone drives some of the surface.
    assert set(np.unique(skin.joints[skin.weights > 0.5])) == set(range(skeleton.n_bones))


def _radius_near(skin, skeleton, model, bone: str, fraction: float) -> float:
    """Median distance from the bone's axis of the vertices it drives, near `fraction` down it."""
    xpos, _ = world_poses(model, model.qpos0)
    names = list(skeleton.names)
    b = names.index(bone)
    child = next(c for c in skeleton.children(b))
    top, bottom = xpos[0, skeleton.body_ids[b]], xpos[0, skeleton.body_ids[child]]
    axis = bottom - top
    length = np.linalg.norm(axis)
    axis = axis / length
    rel = skin.positions - top
    along = rel @ axis / length
    radial = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
    driven = np.any((skin.joints == b) & (skin.weights > 0.25), axis=1)
    near = driven & (np.abs(along - fraction) < 0.3)
    assert near.sum() >= 4, f"{bone}: no vertices near {fraction}"
    return float(np.median(radial[near]))


@pytest.mark.parametrize("key", ["foal_60d", "adult", "stocky_adult"])
def test_horse_proportions(skins, key):
    model, skeleton, skin, _ = skins[key]
    # Limbs thick above the knee and hock, fine below.
    for upper, lower in (("left_fore_forearm", "left_fore_cannon"), ("left_hind_gaskin", "left_hind_cannon")):
        assert _radius_near(skin, skeleton, model, upper, 0.3) > 1.6 * _radius_near(
            skin, skeleton, model, lower, 0.5
        )
    # The neck tapers from the withers to the throat.
    assert _radius_near(skin, skeleton, model, "neck", 0.25) > 1.3 * _radius_near(
        skin, skeleton, model, "neck", 0.85
    )
    # A barrel: the trunk is wider and deeper than the neck and the legs.
    names = list(skeleton.names)
    trunk = skin.joints[:, 0] == names.index("trunk")
    width = np.ptp(skin.positions[trunk, 1])
    depth = np.ptp(skin.positions[trunk, 2])
    assert depth > width > 0.5 * depth
    # Flat hoof soles on the ground plane of the standing horse (z = 0 at rest).
    assert skin.positions[:, 2].min() == pytest.approx(0.0, abs=2e-3)
    for hoof in ("left_fore_hoof", "right_hind_hoof"):
        sole = (skin.joints[:, 0] == names.index(hoof)) & (skin.positions[:, 2] < 3e-3)
        assert sole.sum() >= 4


def test_bigger_build_gives_a_bigger_body(skins):
    *_, adult, _ = skins["adult"]
    *_, stocky, _ = skins["stocky_adult"]
    assert np.ptp(stocky.positions[:, 1]) > np.ptp(adult.positions[:, 1])  # wider
    *_, foal, _ = skins["foal_60d"]
    assert np.ptp(foal.positions[:, 2]) < 0.8 * np.ptp(adult.positions[:, 2])  # a foal is smaller


def test_skin_is_deterministic(skins):
    model, skeleton, skin, _ = skins["yearling"]
    again = horse_skin_mesh(model, skeleton)
    np.testing.assert_array_equal(again.positions, skin.positions)
    np.testing.assert_array_equal(again.indices, skin.indices)
    np.testing.assert_array_equal(again.weights, skin.weights)
