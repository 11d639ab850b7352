"""glTF 2.0 binary (.glb) of a horse and its walk cycle.

Layout:
- one scene whose single root node is the horse (named by `horse_id`), unrotated at the origin;
  its `extras` (and the asset's) carry root speed, period, frame rate and the run's metadata;
- one child node per bone (MuJoCo body), same names at every age, parent-relative TRS;
- one mesh per bone holding its capsules (and other primitive geoms) as rigid, unskinned geometry:
  rigid bones are what the physics simulates, and every glTF reader animates such node meshes;
- animation `walk`: the in-place cycle, first and last keyframe identical, rotation channels on
  every bone and translation channels on the root bone (and on any bone whose offset moves);
- animation `walk_root_motion`: the same, with the root bone advancing at root speed.

Axes are converted from MuJoCo (Z up, +X forward) to glTF (Y up, +Z forward, +X left) on every
translation, rotation and vertex (see `axes`), so no correcting rotation sits on any node. Metres.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pygltflib as g

from equigait.export import axes, mesh
from equigait.export.jsonsafe import jsonable
from equigait.export.motion import Motion, root_motion_qpos
from equigait.export.skeleton import Skeleton, local_poses, skeleton_from_model

IN_PLACE_CLIP = "walk"
ROOT_MOTION_CLIP = "walk_root_motion"
COORDINATES = "Y-up, metres, right-handed; +Z forward (MuJoCo +X), +X left (MuJoCo +Y)"

# (name, base colour RGBA): a bay coat, darker lower legs, near-black hooves.
_MATERIALS: dict[str, tuple[float, float, float, float]] = {
    "coat": (0.45, 0.27, 0.14, 1.0),
    "points": (0.16, 0.10, 0.07, 1.0),
    "hoof": (0.07, 0.06, 0.05, 1.0),
}
_MOVING_OFFSET_M = 1e-7  # a bone whose offset varies more than this gets a translation channel


def _material_of(bone: str) -> str:
    if bone.endswith("hoof"):
        return "hoof"
    if bone.endswith(("cannon", "pastern")):
        return "points"
    return "coat"


class _Packer:
    """Appends arrays to one binary buffer: a buffer view per accessor, 4-byte aligned."""

    def __init__(self, doc: g.GLTF2) -> None:
        self.doc = doc
        self.blob = bytearray()

    def add(self, array: np.ndarray, kind: str, *, target: int | None = None, bounds: bool = False) -> int:
        array = np.ascontiguousarray(array)
        component = {np.float32: g.FLOAT, np.uint16: g.UNSIGNED_SHORT, np.uint32: g.UNSIGNED_INT}[
            array.dtype.type
        ]
        offset = len(self.blob)
        self.blob += array.tobytes()
        self.blob += b"\x00" * (-len(self.blob) % 4)
        self.doc.bufferViews.append(
            g.BufferView(buffer=0, byteOffset=offset, byteLength=array.nbytes, target=target)
        )
        rows = array.reshape(array.shape[0], -1)
        accessor = g.Accessor(
            bufferView=len(self.doc.bufferViews) - 1,
            componentType=component,
            count=int(array.shape[0]),
            type=kind,
        )
        if bounds:
            # Bounds from the stored (float32) values, or validators see a mismatch.
            accessor.min = [v.item() for v in rows.min(axis=0)]
            accessor.max = [v.item() for v in rows.max(axis=0)]
        self.doc.accessors.append(accessor)
        return len(self.doc.accessors) - 1


def _bone_mesh(skeleton: Skeleton, bone: int) -> mesh.TriMesh | None:
    parts = [
        mesh.geom_mesh(geom.type, geom.size).transformed(geom.pos, geom.quat) for geom in skeleton.geoms[bone]
    ]
    return mesh.concat(parts) if parts else None


def _add_meshes(doc: g.GLTF2, packer: _Packer, skeleton: Skeleton) -> dict[int, int]:
    """A mesh per bone with geometry; returns bone index -> mesh index."""
    material_index: dict[str, int] = {}
    out = {}
    for bone, name in enumerate(skeleton.names):
        tri = _bone_mesh(skeleton, bone)
        if tri is None:
            continue
        kind = _material_of(name)
        if kind not in material_index:
            material_index[kind] = len(doc.materials)
            doc.materials.append(
                g.Material(
                    name=kind,
                    pbrMetallicRoughness=g.PbrMetallicRoughness(
                        baseColorFactor=list(_MATERIALS[kind]), metallicFactor=0.0, roughnessFactor=0.8
                    ),
                )
            )
        positions = axes.vec_to_y_up(tri.positions).astype(np.float32)
        normals = axes.vec_to_y_up(tri.normals)
        normals = (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype(np.float32)
        index_type = np.uint16 if positions.shape[0] < 65535 else np.uint32
        attributes = g.Attributes(
            POSITION=packer.add(positions, g.VEC3, target=g.ARRAY_BUFFER, bounds=True),
            NORMAL=packer.add(normals, g.VEC3, target=g.ARRAY_BUFFER),
        )
        indices = packer.add(tri.indices.ravel().astype(index_type), g.SCALAR, target=g.ELEMENT_ARRAY_BUFFER)
        prim = g.Primitive(attributes=attributes, indices=indices, material=material_index[kind])
        doc.meshes.append(g.Mesh(name=name, primitives=[prim]))
        out[bone] = len(doc.meshes) - 1
    return out


def _quat_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    q = axes.wxyz_to_xyzw(axes.quat_to_y_up(q_wxyz))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _add_animation(
    doc: g.GLTF2,
    packer: _Packer,
    name: str,
    time_accessor: int,
    rotations: list[int],
    translations: dict[int, int],
    extras: dict[str, Any],
) -> None:
    samplers: list[g.AnimationSampler] = []
    channels: list[g.AnimationChannel] = []
    for bone, out in [
        *((b, ("rotation", a)) for b, a in enumerate(rotations)),
        *((b, ("translation", a)) for b, a in translations.items()),
    ]:
        path, accessor = out
        samplers.append(g.AnimationSampler(input=time_accessor, output=accessor, interpolation="LINEAR"))
        channels.append(
            g.AnimationChannel(
                sampler=len(samplers) - 1, target=g.AnimationChannelTarget(node=bone + 1, path=path)
            )
        )
    doc.animations.append(g.Animation(name=name, samplers=samplers, channels=channels, extras=extras))


def gltf_document(model: mujoco.MjModel, motion: Motion) -> g.GLTF2:
    """The glTF document (with its binary blob set) of the horse walking `motion`."""
    skeleton = skeleton_from_model(model)
    pos, rot = local_poses(model, skeleton, motion.qpos)
    rm_pos, _ = local_poses(model, skeleton, root_motion_qpos(model, motion))
    rot[-1] = rot[0]  # the in-place cycle closes exactly: make the stored keyframes identical too
    pos[-1] = pos[0]

    info = jsonable(
        {
            **dict(motion.metadata),
            "horse_id": motion.horse_id,
            "root_speed_mps": motion.root_speed_mps,
            "period_s": motion.period_s,
            "fps": motion.fps,
            "frames": motion.n_frames,
            "coordinates": COORDINATES,
            "bones": list(skeleton.names),
            "clips": {IN_PLACE_CLIP: "in place, loops", ROOT_MOTION_CLIP: "root advances at root_speed_mps"},
        }
    )
    doc = g.GLTF2(
        asset=g.Asset(version="2.0", generator="equigait", extras=info),
        scene=0,
        scenes=[g.Scene(name=motion.horse_id, nodes=[0])],
    )
    packer = _Packer(doc)
    meshes = _add_meshes(doc, packer, skeleton)

    doc.nodes.append(
        g.Node(name=motion.horse_id, children=[1 + int(np.flatnonzero(skeleton.parents < 0)[0])], extras=info)
    )
    rest_t = axes.vec_to_y_up(skeleton.rest_pos)
    rest_r = _quat_xyzw(skeleton.rest_quat)
    for bone, name in enumerate(skeleton.names):
        doc.nodes.append(
            g.Node(
                name=name,
                mesh=meshes.get(bone),
                translation=[float(v) for v in rest_t[bone]],
                rotation=[float(v) for v in rest_r[bone]],
                children=[1 + c for c in skeleton.children(bone)],
            )
        )

    times = motion.times.astype(np.float32)
    time_accessor = packer.add(times, g.SCALAR, bounds=True)
    rot_y = _quat_xyzw(rot).astype(np.float32)
    rotations = [packer.add(rot_y[:, b], g.VEC4) for b in range(skeleton.n_bones)]
    pos_y = axes.vec_to_y_up(pos).astype(np.float32)
    rm_pos_y = axes.vec_to_y_up(rm_pos).astype(np.float32)
    moving = np.ptp(pos, axis=0).max(axis=1) > _MOVING_OFFSET_M
    moving[skeleton.parents < 0] = True
    in_place = {int(b): packer.add(pos_y[:, b], g.VEC3) for b in np.flatnonzero(moving)}
    root_motion = {
        b: (packer.add(rm_pos_y[:, b], g.VEC3) if skeleton.parents[b] < 0 else acc)
        for b, acc in in_place.items()
    }
    _add_animation(
        doc, packer, IN_PLACE_CLIP, time_accessor, rotations, in_place, {"loop": True, "in_place": True}
    )
    _add_animation(
        doc,
        packer,
        ROOT_MOTION_CLIP,
        time_accessor,
        rotations,
        root_motion,
        {"loop": True, "in_place": False, "root_speed_mps": motion.root_speed_mps},
    )
    doc.buffers.append(g.Buffer(byteLength=len(packer.blob)))
    doc.set_binary_blob(bytes(packer.blob))
    return doc


def export_glb(model: mujoco.MjModel, motion: Motion, path: str | Path) -> Path:
    """Write the horse and its `walk` / `walk_root_motion` clips as a binary glTF; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    gltf_document(model, motion).save_binary(str(path))
    return path
