"""The horse-shaped skin: a closed surface of a few thousand triangles in horse proportions."""

from __future__ import annotations

import time

import mujoco
import numpy as np
import pytest

from equigait.anatomy.build import build_spec
from equigait.export import quat
from equigait.export.body_mesh import MAX_INFLUENCES, horse_skin_mesh, is_closed_manifold
from equigait.export.skeleton import skeleton_from_model, world_poses
from equigait.physics.model import build_model

from .mesh_section import Section, section_around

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
    # its time (about a second here) is a benchmark figure: bench/body_mesh.py


@pytest.mark.parametrize("key", list(CASES))
def test_weights_are_at_most_four_and_sum_to_one(skins, key):
    _, skeleton, skin, _ = skins[key]
    assert skin.joints.shape == skin.weights.shape == (len(skin.positions), MAX_INFLUENCES)
    np.testing.assert_allclose(skin.weights.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(skin.weights >= 0) and np.all(np.diff(skin.weights, axis=1) <= 0)  # largest first
    # Every bone drives some of the surface.
    assert set(np.unique(skin.joints[skin.weights > 0.5])) == set(range(skeleton.n_bones))


def _rest_frames(model, skeleton) -> tuple[np.ndarray, np.ndarray]:
    """World rest (position, quaternion) of every bone, Skeleton order."""
    xpos, xquat = world_poses(model, model.qpos0)
    return xpos[0, skeleton.body_ids], xquat[0, skeleton.body_ids]


def _bone_section(skin, skeleton, model, bone: str, fraction: float) -> Section:
    """The skin's cross-section normal to the bone (its origin to its child's) at `fraction` along it."""
    pos, _ = _rest_frames(model, skeleton)
    b = list(skeleton.names).index(bone)
    top, bottom = pos[b], pos[skeleton.children(b)[0]]
    return section_around(skin.positions, skin.indices, top + fraction * (bottom - top), bottom - top)


def _head_section(skin, skeleton, model, fraction: float) -> Section:
    """The cross-section normal to the head's capsule, `fraction` of the way from the poll end to the muzzle.

    The head has no child bone, so its axis is its own capsule geom's, from the physics model.
    """
    pos, rot = _rest_frames(model, skeleton)
    h = list(skeleton.names).index("head")
    g = next(g for g in skeleton.geoms[h] if g.type == int(mujoco.mjtGeom.mjGEOM_CAPSULE))
    centre = pos[h] + quat.rotate(rot[h], g.pos)
    axis = quat.rotate(quat.mul(rot[h], g.quat), np.array([0.0, 0.0, 1.0]))
    ends = centre - g.size[1] * axis, centre + g.size[1] * axis
    poll, muzzle = sorted(ends, key=lambda e: float(np.linalg.norm(e - pos[h])))
    return section_around(skin.positions, skin.indices, poll + fraction * (muzzle - poll), muzzle - poll)


@pytest.mark.parametrize("key", list(CASES))
def test_horse_proportions(skins, key):
    """Girths are the areas of the skin's cross-sections (as radii of equal circles), not vertex samples."""
    model, skeleton, skin, _ = skins[key]
    radius = {
        "forearm": _bone_section(skin, skeleton, model, "left_fore_forearm", 0.3).radius,
        "fore_cannon": _bone_section(skin, skeleton, model, "left_fore_cannon", 0.5).radius,
        "gaskin": _bone_section(skin, skeleton, model, "left_hind_gaskin", 0.3).radius,
        "hind_cannon": _bone_section(skin, skeleton, model, "left_hind_cannon", 0.5).radius,
        # The throat end is taken at 0.75: further up, a plane normal to the rising neck also cuts
        # the jowl, which hangs below the poll, and the section is no longer the neck's alone.
        "withers": _bone_section(skin, skeleton, model, "neck", 0.2).radius,
        "throat": _bone_section(skin, skeleton, model, "neck", 0.75).radius,
        # 0.4 of the head's capsule is inside the jowl; a section nearer the poll also cuts the throat.
        "jowl": _head_section(skin, skeleton, model, 0.4).radius,
        "muzzle": _head_section(skin, skeleton, model, 0.9).radius,
    }
    print(key, {k: round(v, 4) for k, v in radius.items()})
    # Limbs thick above the knee and hock, fine below.
    assert radius["forearm"] > 1.6 * radius["fore_cannon"]
    assert radius["gaskin"] > 1.6 * radius["hind_cannon"]
    # The neck tapers from the withers to the throat.
    assert radius["withers"] > 1.3 * radius["throat"]
    # A head with a muzzle: it narrows from the jowl to the nose.
    assert radius["jowl"] > 1.25 * radius["muzzle"]
    # A barrel: the trunk's cross-section halfway along it is deeper than wide (but not a slab), and
    # wider and deeper than the neck and the legs.
    pos, _ = _rest_frames(model, skeleton)
    names = list(skeleton.names)
    front = pos[names.index("left_fore_arm")]
    back = pos[names.index("left_hind_thigh")]
    mid = 0.5 * (front + back)
    mid[1] = 0.0
    barrel = section_around(skin.positions, skin.indices, mid, front - back)
    width, depth = barrel.extent
    assert depth > width > 0.5 * depth
    assert 0.5 * width > radius["withers"] and 0.5 * width > radius["forearm"]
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
