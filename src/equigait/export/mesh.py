"""Triangle meshes of MuJoCo's primitive geoms (capsule, sphere, ellipsoid, cylinder, box).

Each builder returns positions (V, 3), unit normals (V, 3) and counter-clockwise (outward-facing)
triangle indices (T, 3) in the geom's own frame, where MuJoCo puts the long axis of capsules and
cylinders along +z and `size` means what MuJoCo's geom_size means for that type.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from equigait.export import quat

SEGMENTS = 16  # around the long axis
HEMI_RINGS = 5  # latitude rings per hemisphere, poles excluded


@dataclass(frozen=True)
class TriMesh:
    positions: np.ndarray  # (V, 3) float64
    normals: np.ndarray  # (V, 3) float64, unit
    indices: np.ndarray  # (T, 3) int

    def transformed(self, pos: np.ndarray, rot: np.ndarray) -> TriMesh:
        """Apply the rigid transform (translation pos, rotation quaternion rot w,x,y,z)."""
        return TriMesh(quat.rotate(rot, self.positions) + pos, quat.rotate(rot, self.normals), self.indices)


def concat(meshes: list[TriMesh]) -> TriMesh:
    offsets = np.cumsum([0] + [m.positions.shape[0] for m in meshes[:-1]])
    return TriMesh(
        np.concatenate([m.positions for m in meshes]),
        np.concatenate([m.normals for m in meshes]),
        np.concatenate([m.indices + o for m, o in zip(meshes, offsets, strict=True)]),
    )


def _lathe(
    rho: np.ndarray, z: np.ndarray, n_rho: np.ndarray, n_z: np.ndarray, connect: np.ndarray, z_poles: tuple
) -> TriMesh:
    """Surface of revolution about z from rings (bottom to top) closed by a pole vertex at each end.

    connect[k] says whether ring k joins ring k+1 (False where a sharp edge repeats a ring with a
    new normal, which would otherwise make zero-area triangles).
    """
    a = 2.0 * np.pi * np.arange(SEGMENTS) / SEGMENTS
    c, s = np.cos(a), np.sin(a)
    k = len(rho)
    ring_pos = np.stack(
        (rho[:, None] * c, rho[:, None] * s, np.broadcast_to(z[:, None], (k, SEGMENTS))), axis=-1
    ).reshape(-1, 3)
    ring_nrm = np.stack(
        (n_rho[:, None] * c, n_rho[:, None] * s, np.broadcast_to(n_z[:, None], (k, SEGMENTS))), axis=-1
    ).reshape(-1, 3)
    bottom, top = k * SEGMENTS, k * SEGMENTS + 1
    positions = np.vstack((ring_pos, [[0.0, 0.0, z_poles[0]], [0.0, 0.0, z_poles[1]]]))
    normals = np.vstack((ring_nrm, [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]))

    seg = np.arange(SEGMENTS)
    nxt = (seg + 1) % SEGMENTS
    rings = np.flatnonzero(connect)
    lo_a = (rings[:, None] * SEGMENTS + seg).ravel()
    lo_b = (rings[:, None] * SEGMENTS + nxt).ravel()
    hi_a, hi_b = lo_a + SEGMENTS, lo_b + SEGMENTS
    quads = np.concatenate((np.stack((lo_a, lo_b, hi_b), -1), np.stack((lo_a, hi_b, hi_a), -1)))
    last = (k - 1) * SEGMENTS
    fans = np.concatenate(
        (
            np.stack((np.full(SEGMENTS, bottom), nxt, seg), -1),
            np.stack((last + seg, last + nxt, np.full(SEGMENTS, top)), -1),
        )
    )
    return TriMesh(
        positions, normals / np.linalg.norm(normals, axis=1, keepdims=True), np.vstack((quads, fans))
    )


def capsule(radius: float, half_length: float) -> TriMesh:
    lat = np.linspace(-0.5 * np.pi, 0.0, HEMI_RINGS + 1)[1:]  # bottom hemisphere up to the equator
    if half_length > 0.0:
        theta = np.concatenate((lat, -lat[::-1]))
        zc = np.concatenate((np.full(HEMI_RINGS, -half_length), np.full(HEMI_RINGS, half_length)))
    else:
        theta = np.concatenate((lat, -lat[::-1][1:]))
        zc = np.zeros(theta.shape)
    z = zc + radius * np.sin(theta)
    connect = np.ones(len(theta) - 1, dtype=bool)
    return _lathe(
        radius * np.cos(theta),
        z,
        np.cos(theta),
        np.sin(theta),
        connect,
        (-half_length - radius, half_length + radius),
    )


def ellipsoid(radii: np.ndarray) -> TriMesh:
    unit = capsule(1.0, 0.0)
    normals = unit.normals / radii
    return TriMesh(
        unit.positions * radii, normals / np.linalg.norm(normals, axis=1, keepdims=True), unit.indices
    )


def cylinder(radius: float, half_length: float) -> TriMesh:
    h, r = half_length, radius
    return _lathe(
        np.full(4, r),
        np.array([-h, -h, h, h]),
        np.array([0.0, 1.0, 1.0, 0.0]),
        np.array([-1.0, 0.0, 0.0, 1.0]),
        np.array([False, True, False]),
        (-h, h),
    )


def box(half_sizes: np.ndarray) -> TriMesh:
    positions: list[np.ndarray] = []
    normals: list[np.ndarray] = []
    indices: list[np.ndarray] = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            corners = np.zeros((4, 3))
            corners[:, axis] = sign
            # (u, v) counter-clockwise seen from outside: u x v = +axis, so flip the order for -axis.
            uv = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
            corners[:, u], corners[:, v] = uv[:, 0], uv[:, 1] * sign
            base = 4 * len(positions)
            positions.append(corners * half_sizes)
            normals.append(np.tile(n, (4, 1)))
            indices.append(base + np.array([[0, 1, 2], [0, 2, 3]]))
    return TriMesh(np.concatenate(positions), np.concatenate(normals), np.concatenate(indices))


MESHABLE = frozenset(
    int(t)
    for t in (
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        mujoco.mjtGeom.mjGEOM_BOX,
    )
)


def geom_mesh(geom_type: int, size: np.ndarray) -> TriMesh:
    if geom_type == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return capsule(float(size[0]), float(size[1]))
    if geom_type == mujoco.mjtGeom.mjGEOM_SPHERE:
        return capsule(float(size[0]), 0.0)
    if geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return ellipsoid(np.asarray(size[:3], dtype=float))
    if geom_type == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return cylinder(float(size[0]), float(size[1]))
    if geom_type == mujoco.mjtGeom.mjGEOM_BOX:
        return box(np.asarray(size[:3], dtype=float))
    raise ValueError(f"no mesh builder for MuJoCo geom type {geom_type}")
