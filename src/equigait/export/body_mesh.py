"""A horse-shaped skin: one smooth closed surface over the skeleton's segments, and its bone weights.

The surface is the zero level of a smooth union of implicit shapes, one or more per bone, made from
the bone's own capsules (so the proportions are the HorseSpec's at every age and conformation):

- trunk: its capsule as a barrel, narrower than deep (lateral squash `_TRUNK_SQUASH`);
- neck: a cone tapering from a deep base at the withers to the throat, flattened sideways;
- head: a cone from the jowl to a narrower muzzle, plus a jowl and two ears;
- upper limbs (arm, forearm, thigh, gaskin): cones thick at the top (muscle) tapering to the knee
  or hock; cannon and pastern: their own fine capsules; hoof: a cone widening to the sole box's
  footprint with a flat sole exactly at the sole box's bottom, so a hoof that the physics puts on
  the ground is drawn on the ground.

The union (polynomial smooth minimum, blend radius per shape) is sampled on a grid scaled to the
horse, meshed by marching cubes (scikit-image) and simplified by edge collapse
(manifold3d, which keeps the surface closed) to a few thousand triangles. It is built in the rest pose (model.qpos0, the
square-standing horse), which is the skin's bind pose.

Bone weights: each vertex is weighted by how close it is to each bone's shapes (a softmin of the
bones' distances, `_WEIGHT_FALLOFF`), keeping the four largest and normalising them to sum to 1.
All coordinates are MuJoCo world axes (Z up, +X forward); `gltf` and `usd` convert them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import manifold3d
import mujoco
import numpy as np
from skimage.measure import marching_cubes

from equigait.export import quat
from equigait.export.skeleton import Skeleton, world_poses

# Simplification tolerance in grid cells: about 5000-6000 triangles at every age, within 1 cm of the
# marching-cubes surface of an adult.
_SIMPLIFY_CELLS: Final = 0.7
MAX_INFLUENCES: Final = 4
# Grid spacing as a fraction of the horse's height (hip height of the rest pose): fine enough for
# the cannons (radius ~ hip height / 35, so ~ 2.5 cells) at a meshing time of about a second.
_CELL_OF_HEIGHT: Final = 1.0 / 100.0
# [ESTIMATE] shape factors, chosen by eye against side and front photographs of warmbloods: a barrel
# about 0.8 as wide as deep, a neck 0.6 as wide as deep, a head 0.75 as wide as deep.
_TRUNK_SQUASH: Final = (1.0, 0.85, 1.12)
_NECK_SQUASH: Final = (1.0, 0.6, 1.0)
_HEAD_SQUASH: Final = (1.0, 0.72, 1.0)
# [ESTIMATE] (top radius, bottom radius) over the capsule radius: muscle above the knee and hock.
_LIMB_TAPER: Final = {
    "arm": (1.25, 1.05),
    "forearm": (1.35, 0.7),
    "thigh": (1.45, 1.15),
    "gaskin": (1.25, 0.65),
    "cannon": (1.0, 0.95),
    "pastern": (0.95, 1.0),
}
_WEIGHT_FALLOFF: Final = 0.35  # softmin temperature, in units of the blend radius of the bone


@dataclass(frozen=True)
class Shape:
    """A round cone from a (radius ra) to b (radius rb), squashed by `squash` along the world axes."""

    bone: int
    a: np.ndarray
    b: np.ndarray
    ra: float
    rb: float
    blend: float  # smooth-union radius with what is already there
    squash: tuple[float, float, float] = (1.0, 1.0, 1.0)
    floor_z: float | None = None  # cut flat below this height (the hoof sole)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        r = max(self.ra, self.rb) * np.asarray(self.squash)
        lo = np.minimum(self.a, self.b) - r
        hi = np.maximum(self.a, self.b) + r
        if self.floor_z is not None:
            lo[2] = max(lo[2], self.floor_z)
        return lo, hi

    def distance(self, p: np.ndarray) -> np.ndarray:
        s = np.asarray(self.squash)
        d = _round_cone(p / s, self.a / s, self.b / s, self.ra, self.rb) * s.min()
        if self.floor_z is not None:
            d = np.maximum(d, self.floor_z - p[..., 2])
        return d


@dataclass(frozen=True)
class SkinMesh:
    positions: np.ndarray  # (V, 3) MuJoCo world axes, rest pose
    normals: np.ndarray  # (V, 3) unit, outward
    indices: np.ndarray  # (T, 3) counter-clockwise seen from outside
    joints: np.ndarray  # (V, 4) bone indices (Skeleton order)
    weights: np.ndarray  # (V, 4) summing to 1, largest first; unused slots 0 with joint 0


def _round_cone(p: np.ndarray, a: np.ndarray, b: np.ndarray, r1: float, r2: float) -> np.ndarray:
    """Exact distance to a round cone (Quilez): spheres r1 at a and r2 at b joined by their tangent cone."""
    ba = b - a
    l2 = float(ba @ ba)
    if l2 < 1e-12:
        return np.linalg.norm(p - a, axis=-1) - max(r1, r2)
    rr = r1 - r2
    a2 = l2 - rr * rr
    pa = p - a
    y = pa @ ba
    z = y - l2
    x2 = np.sum((pa * l2 - y[..., None] * ba) ** 2, axis=-1)
    y2 = y * y * l2
    z2 = z * z * l2
    k = np.sign(rr) * rr * rr * x2
    cone = (np.sqrt(np.maximum(x2 * a2 / l2, 0.0)) + y * rr) / l2 - r1
    return np.where(
        np.sign(z) * a2 * z2 > k,
        np.sqrt(x2 + z2) / l2 - r2,
        np.where(np.sign(y) * a2 * y2 < k, np.sqrt(x2 + y2) / l2 - r1, cone),
    )


def _smin(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum: exactly min(a, b) where they differ by more than k."""
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - 0.25 * k * h * h


def _segments(skeleton: Skeleton, bone: int, xpos: np.ndarray, xquat: np.ndarray) -> list[tuple]:
    """World rest (a, b, r) of each capsule/cylinder/sphere geom of the bone, a nearest the bone origin."""
    origin = xpos[bone]
    out = []
    for g in skeleton.geoms[bone]:
        if g.type not in (
            int(mujoco.mjtGeom.mjGEOM_CAPSULE),
            int(mujoco.mjtGeom.mjGEOM_CYLINDER),
            int(mujoco.mjtGeom.mjGEOM_SPHERE),
        ):
            continue
        centre = origin + quat.rotate(xquat[bone], g.pos)
        half = 0.0 if g.type == int(mujoco.mjtGeom.mjGEOM_SPHERE) else float(g.size[1])
        axis = quat.rotate(quat.mul(xquat[bone], g.quat), np.array([0.0, 0.0, 1.0]))
        a, b = centre - half * axis, centre + half * axis
        if np.linalg.norm(b - origin) < np.linalg.norm(a - origin):
            a, b = b, a
        out.append((a, b, float(g.size[0])))
    return out


def _box_geoms(skeleton: Skeleton, bone: int, xpos: np.ndarray, xquat: np.ndarray) -> list[np.ndarray]:
    """World rest corners (8, 3) of each box geom of the bone."""
    out = []
    for g in skeleton.geoms[bone]:
        if g.type == int(mujoco.mjtGeom.mjGEOM_BOX):
            signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, -1).T
            local = g.pos + quat.rotate(g.quat, signs * g.size)
            out.append(xpos[bone] + quat.rotate(xquat[bone], local))
    return out


def _ellipsoid_geoms(skeleton: Skeleton, bone: int, xpos: np.ndarray, xquat: np.ndarray) -> list[tuple]:
    """An ellipsoid geom as a segment along its longest axis (a, b, r = the middle radius)."""
    out = []
    for g in skeleton.geoms[bone]:
        if g.type == int(mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            order = np.argsort(g.size[:3])
            axis = np.zeros(3)
            axis[order[2]] = 1.0
            w = quat.rotate(quat.mul(xquat[bone], g.quat), axis)
            centre = xpos[bone] + quat.rotate(xquat[bone], g.pos)
            r = float(g.size[order[1]])
            half = max(float(g.size[order[2]]) - r, 0.0)
            out.append((centre - half * w, centre + half * w, r))
    return out


def horse_shapes(skeleton: Skeleton, xpos: np.ndarray, xquat: np.ndarray) -> list[Shape]:
    """The implicit shapes of every bone, parents first (the union's order); rest pose, world axes."""
    shapes: list[Shape] = []
    up = np.array([0.0, 0.0, 1.0])
    for bone, name in enumerate(skeleton.names):
        segs = _segments(skeleton, bone, xpos, xquat) + _ellipsoid_geoms(skeleton, bone, xpos, xquat)
        kind = name.rsplit("_", 1)[-1]
        if name.endswith("hoof"):
            boxes = _box_geoms(skeleton, bone, xpos, xquat)
            if boxes:
                corners = np.concatenate(boxes)
                floor = float(corners[:, 2].min())
                centre = corners.mean(axis=0)
                foot = 0.5 * float(np.min(np.ptp(corners[:, :2], axis=0)))
                top = xpos[bone] + 0.0
                r_top = segs[0][2] if segs else 0.7 * foot
                base = centre.copy()
                base[2] = floor + 0.3 * foot
                shapes.append(Shape(bone, top, base, r_top, foot, 0.5 * r_top, floor_z=floor))
                continue
        for a, b, r in segs:
            if kind == "trunk":
                shapes.append(Shape(bone, a, b, r, r, 0.0, _TRUNK_SQUASH))
            elif kind == "neck":
                shapes.append(Shape(bone, a, b, 2.6 * r, 1.3 * r, 1.2 * r, _NECK_SQUASH))
            elif kind == "head":
                shapes.append(Shape(bone, a, b, 1.3 * r, 0.85 * r, 0.6 * r, _HEAD_SQUASH))
                jowl = a + 0.22 * (b - a)
                shapes.append(Shape(bone, jowl, jowl, 1.5 * r, 1.5 * r, 0.6 * r, _HEAD_SQUASH))
                length = float(np.linalg.norm(b - a))
                back = (a - b) / max(length, 1e-9)
                for side in (1.0, -1.0):
                    lateral = np.array([0.0, side * 0.55 * r, 0.0])
                    root = a + lateral + 0.55 * r * up + 0.1 * r * back
                    tip = root + 0.28 * length * up + 0.08 * length * back + 0.3 * lateral
                    shapes.append(Shape(bone, root, tip, 0.22 * r, 0.07 * r, 0.25 * r))
            else:
                top, bottom = _LIMB_TAPER.get(kind, (1.0, 1.0))
                # Muscle blends widely into the body, the fine lower leg only a little.
                blend = (0.9 if kind in ("arm", "thigh") else 0.5) * r
                shapes.append(Shape(bone, a, b, top * r, bottom * r, blend))
    return shapes


def _field(shapes: list[Shape], origin: np.ndarray, cell: float, dims: tuple[int, int, int]) -> np.ndarray:
    """Signed distance of the smooth union on the grid; each shape only updates its padded bounds."""
    far = 4.0 * cell
    field = np.full(dims, far)
    for s in shapes:
        lo, hi = s.bounds()
        pad = s.blend + 2.0 * cell
        i0 = np.clip(np.floor((lo - pad - origin) / cell).astype(int), 0, np.array(dims) - 1)
        i1 = np.clip(np.ceil((hi + pad - origin) / cell).astype(int) + 1, 1, np.array(dims))
        axes_ = [origin[k] + cell * np.arange(i0[k], i1[k]) for k in range(3)]
        p = np.stack(np.meshgrid(*axes_, indexing="ij"), axis=-1)
        d = np.minimum(s.distance(p), far)
        box = field[i0[0] : i1[0], i0[1] : i1[1], i0[2] : i1[2]]
        box[...] = _smin(box, d, s.blend) if s.blend > 0 else np.minimum(box, d)
    return field


def _vertex_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    tri = positions[indices]
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # length = 2 * area: area-weighted
    normals = np.zeros_like(positions)
    for k in range(3):
        np.add.at(normals, indices[:, k], face)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-20)


def _weights(shapes: list[Shape], n_bones: int, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    dist = np.full((positions.shape[0], n_bones), np.inf)
    scale = np.full(n_bones, np.inf)
    for s in shapes:
        dist[:, s.bone] = np.minimum(dist[:, s.bone], s.distance(positions))
        scale[s.bone] = min(scale[s.bone], max(s.blend, 0.25 * max(s.ra, s.rb)))
    tau = _WEIGHT_FALLOFF * np.where(np.isfinite(scale), scale, 1.0)
    rel = (dist - dist.min(axis=1, keepdims=True)) / tau
    w = np.where(np.isfinite(rel), np.exp(-np.minimum(rel, 50.0)), 0.0)
    order = np.argsort(-w, axis=1, kind="stable")[:, :MAX_INFLUENCES]
    top = np.take_along_axis(w, order, axis=1)
    top[top < 1e-3 * top[:, :1]] = 0.0  # negligible influences cost a skinning multiply for nothing
    top /= top.sum(axis=1, keepdims=True)
    joints = np.where(top > 0.0, order, 0)
    return joints, top


def _quality(verts: np.ndarray, tri: tuple[int, int, int]) -> float:
    """Twice the area over the longest edge squared: 0 for a sliver, ~0.87 for an equilateral triangle."""
    a, b, c = verts[list(tri)]
    longest = max(np.sum((b - a) ** 2), np.sum((c - b) ** 2), np.sum((a - c) ** 2))
    return float(np.linalg.norm(np.cross(b - a, c - a)) / max(longest, 1e-30))


def flip_slivers(verts: np.ndarray, faces: np.ndarray, threshold: float = 1e-3) -> np.ndarray:
    """Flip the longest edge of each near-zero-area triangle (edge collapse leaves a few, whose
    normals are undefined), where the flip makes both triangles better and keeps the mesh manifold."""
    faces = faces.copy()
    for _ in range(3):
        tri = verts[faces]
        longest = np.max(np.sum((tri - np.roll(tri, 1, axis=1)) ** 2, axis=2), axis=1)
        quality = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1) / np.maximum(
            longest, 1e-30
        )
        bad = np.flatnonzero(quality < threshold)
        if bad.size == 0:
            break
        edge_face: dict[tuple[int, int], int] = {}
        for i, (a, b, c) in enumerate(faces.tolist()):
            for u, v in ((a, b), (b, c), (c, a)):
                edge_face[(u, v)] = i
        for i in bad.tolist():
            tri = faces[i].tolist()
            lengths = [np.sum((verts[tri[(k + 1) % 3]] - verts[tri[k]]) ** 2) for k in range(3)]
            k = int(np.argmax(lengths))
            a, b, c = tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]
            j = edge_face.get((b, a))
            if j is None or j == i:
                continue
            other = faces[j].tolist()
            d = next(v for v in other if v not in (a, b))
            if (c, d) in edge_face or (d, c) in edge_face:
                continue  # the new edge exists already: flipping would make the mesh non-manifold
            new_i, new_j = (a, d, c), (d, b, c)
            if min(_quality(verts, new_i), _quality(verts, new_j)) <= min(quality[i], quality[j]):
                continue
            for u, v in ((a, b), (b, c), (c, a)):
                edge_face.pop((u, v), None)
            for u, v in zip(other, other[1:] + other[:1], strict=True):
                edge_face.pop((u, v), None)
            faces[i], faces[j] = new_i, new_j
            for t, tri_new in ((i, new_i), (j, new_j)):
                for u, v in zip(tri_new, tri_new[1:] + tri_new[:1], strict=True):
                    edge_face[(u, v)] = t
    return faces


def _signed_volume(verts: np.ndarray, faces: np.ndarray) -> float:
    tri = verts[faces]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def is_closed_manifold(indices: np.ndarray) -> bool:
    """Every edge is shared by exactly two triangles, used once in each direction."""
    edges = np.concatenate((indices[:, [0, 1]], indices[:, [1, 2]], indices[:, [2, 0]]))
    directed, counts = np.unique(edges, axis=0, return_counts=True)
    if np.any(counts != 1):
        return False
    undirected = np.sort(directed, axis=1)
    _, pair = np.unique(undirected, axis=0, return_counts=True)
    return bool(np.all(pair == 2))


def _onto_soles(shapes: list[Shape], verts: np.ndarray, tolerance: float) -> np.ndarray:
    """Lift the hoof vertices that edge collapse (within `tolerance`) left a few mm under the flat sole,
    i.e. under the ground of the standing horse, back onto the sole plane."""
    verts = verts.copy()
    for s in (s for s in shapes if s.floor_z is not None):
        below = verts[:, 2] < s.floor_z
        below[below] = s.distance(verts[below]) < tolerance  # this hoof's vertices only
        verts[below, 2] = s.floor_z
    return verts


def horse_skin_mesh(model: mujoco.MjModel, skeleton: Skeleton) -> SkinMesh:
    """The horse's smooth skin in its rest pose with bone weights (see the module doc)."""
    xpos_all, xquat_all = world_poses(model, model.qpos0)
    xpos, xquat = xpos_all[0][skeleton.body_ids], xquat_all[0][skeleton.body_ids]
    shapes = horse_shapes(skeleton, xpos, xquat)
    if not shapes:
        raise ValueError("the skeleton has no capsule, sphere, ellipsoid or box geoms to wrap a skin over")
    lows, highs = zip(*(s.bounds() for s in shapes), strict=True)
    lo, hi = np.min(lows, axis=0), np.max(highs, axis=0)
    # Sized by the trunk's height above the ground (the hip height), which a raised head does not change.
    cell = max(float(xpos[0, 2] - lo[2]), 0.1) * _CELL_OF_HEIGHT
    origin = lo - 3.0 * cell
    dims = tuple(int(v) for v in np.ceil((hi - lo) / cell).astype(int) + 7)
    field = _field(shapes, origin, cell, dims)  # type: ignore[arg-type]
    verts, faces, _, _ = marching_cubes(field, 0.0, spacing=(cell, cell, cell), allow_degenerate=False)
    verts = verts + origin
    # Marching cubes winds its triangles with the field's gradient; make them face outward.
    if _signed_volume(verts, faces) < 0:
        faces = faces[:, ::-1]
    # Manifold's simplification merges edges only while the surface stays a closed 2-manifold
    # within `tolerance` of the original (quadric decimators can fold triangles over on thin legs).
    solid = manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.ascontiguousarray(verts, dtype=np.float32),
            tri_verts=np.ascontiguousarray(faces, dtype=np.uint32),
        )
    ).simplify(_SIMPLIFY_CELLS * cell)
    out = solid.to_mesh()
    verts = np.asarray(out.vert_properties, dtype=np.float64)[:, :3]
    faces = np.asarray(out.tri_verts, dtype=np.int64)
    if _signed_volume(verts, faces) < 0:
        faces = faces[:, ::-1]
    faces = flip_slivers(verts, faces)
    verts = _onto_soles(shapes, verts, _SIMPLIFY_CELLS * cell)
    used = np.unique(faces)
    remap = np.full(verts.shape[0], -1)
    remap[used] = np.arange(used.size)
    verts, faces = verts[used], remap[faces]
    joints, weights = _weights(shapes, skeleton.n_bones, verts)
    return SkinMesh(verts, _vertex_normals(verts, faces), faces, joints, weights)


def rigid_skin_mesh(skeleton: Skeleton, xpos: np.ndarray, xquat: np.ndarray) -> SkinMesh:
    """The capsule preview as a skin: each bone's primitive geoms, weighted wholly to that bone."""
    from equigait.export import mesh

    parts, bones = [], []
    for bone in range(skeleton.n_bones):
        for g in skeleton.geoms[bone]:
            tri = mesh.geom_mesh(g.type, g.size).transformed(g.pos, g.quat)
            tri = tri.transformed(xpos[bone], xquat[bone])
            parts.append(tri)
            bones.append(np.full(tri.positions.shape[0], bone))
    whole = mesh.concat(parts)
    n = whole.positions.shape[0]
    joints = np.zeros((n, MAX_INFLUENCES), dtype=int)
    joints[:, 0] = np.concatenate(bones)
    weights = np.zeros((n, MAX_INFLUENCES))
    weights[:, 0] = 1.0
    return SkinMesh(whole.positions, whole.normals, whole.indices, joints, weights)
