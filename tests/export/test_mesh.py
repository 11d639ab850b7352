"""Primitive meshes: closed, outward-facing, on the MuJoCo geom's surface."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from equigait.export import mesh

CASES = [
    (mujoco.mjtGeom.mjGEOM_CAPSULE, np.array([0.05, 0.2, 0.0])),
    (mujoco.mjtGeom.mjGEOM_SPHERE, np.array([0.1, 0.0, 0.0])),
    (mujoco.mjtGeom.mjGEOM_ELLIPSOID, np.array([0.3, 0.1, 0.05])),
    (mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([0.05, 0.2, 0.0])),
    (mujoco.mjtGeom.mjGEOM_BOX, np.array([0.1, 0.2, 0.3])),
]


@pytest.mark.parametrize(("geom_type", "size"), CASES)
def test_mesh_is_closed_and_outward(geom_type, size):
    tri = mesh.geom_mesh(int(geom_type), size)
    p, f = tri.positions, tri.indices
    np.testing.assert_allclose(np.linalg.norm(tri.normals, axis=1), 1.0, atol=1e-12)
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    face_normal = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(face_normal, axis=1)
    assert area.min() > 1e-8  # no degenerate triangles
    centroid = (a + b + c) / 3
    assert np.all(np.sum(face_normal * centroid, axis=1) > 0)  # convex, centred: outward = away from 0
    # Watertight: welding vertices by position (sharp edges repeat them with other normals), every
    # edge is used by exactly two triangles, once each way.
    _, weld = np.unique(np.round(p, 9), axis=0, return_inverse=True)
    fw = weld.ravel()[f]
    edges = np.concatenate((fw[:, [0, 1]], fw[:, [1, 2]], fw[:, [2, 0]]))
    directed = {tuple(e) for e in edges}
    assert len(directed) == len(edges)
    assert all((e[1], e[0]) in directed for e in directed)


def test_capsule_vertices_lie_on_its_surface():
    r, h = 0.05, 0.2
    p = mesh.capsule(r, h).positions
    nearest = np.stack((np.zeros(len(p)), np.zeros(len(p)), np.clip(p[:, 2], -h, h)), axis=1)
    np.testing.assert_allclose(np.linalg.norm(p - nearest, axis=1), r, atol=1e-12)
    assert p[:, 2].max() == pytest.approx(h + r)
