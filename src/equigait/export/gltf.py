"""glTF 2.0 binary (.glb) of a horse and its walk cycle: one armature, one skinned mesh, two clips.

Layout (what a DCC tool shows as one armature with one mesh and one action per clip):
- node 0, the only scene root, is the horse (named by `horse_id`), unrotated at the origin; it
  holds the skinned mesh and the skin, and its `extras` (and the asset's) carry root speed,
  period, frame rate, heading and closure error and the run's metadata;
- nodes 1..B are the bones (MuJoCo bodies, the stable `anatomy.names` at every age), children of
  node 0 with the trunk as the one root joint, parent-relative TRS at the rest pose (qpos0);
- one skin: joints = the bones, skeleton = the trunk, inverse bind matrices of the rest pose;
- one mesh bound to it: the horse-shaped surface of `body_mesh` (or, with mesh="capsules", the
  capsule preview weighted rigidly to its bones), JOINTS_0/WEIGHTS_0 with at most 4 influences
  summing to 1, a primitive per material (coat, points, hoof) sharing the vertex attributes;
- animation `walk`: the in-place cycle, first and last keyframe identical, keys at integer frames
  of the motion's exact frame rate, rotation channels on every bone and translation channels on
  the root bone (and any bone whose offset moves);
- animation `walk_root_motion`: the same, with the root bone advancing at root speed along +Z.

Axes are converted from MuJoCo (Z up, +X forward) to glTF (Y up, +Z forward, +X left) on every
translation, rotation and vertex (see `axes`), so no correcting rotation sits on any node. Metres.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pygltflib as g

from equigait.errors import InputError
from equigait.export import axes, body_mesh, quat
from equigait.export.jsonsafe import jsonable
from equigait.export.motion import Motion, root_motion_qpos
from equigait.export.skeleton import Skeleton, local_poses, skeleton_from_model, world_poses

IN_PLACE_CLIP = "walk"
ROOT_MOTION_CLIP = "walk_root_motion"
MESH_KINDS = ("horse", "capsules")
COORDINATES = "Y-up, metres, right-handed; +Z forward (MuJoCo +X), +X left (MuJoCo +Y)"

# (name, base colour RGBA): a bay coat, darker lower legs, near-black hooves.
MATERIALS: dict[str, tuple[float, float, float, float]] = {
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

    def add(
        self,
        array: np.ndarray,
        kind: str,
        *,
        target: int | None = None,
        bounds: bool = False,
        normalized: bool = False,
    ) -> int:
        array = np.ascontiguousarray(array)
        component = {
            np.float32: g.FLOAT,
            np.uint8: g.UNSIGNED_BYTE,
            np.uint16: g.UNSIGNED_SHORT,
            np.uint32: g.UNSIGNED_INT,
        }[array.dtype.type]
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
            normalized=True if normalized else None,
        )
        if bounds:
            # Bounds from the stored (float32) values, or validators see a mismatch.
            accessor.min = [v.item() for v in rows.min(axis=0)]
            accessor.max = [v.item() for v in rows.max(axis=0)]
        self.doc.accessors.append(accessor)
        return len(self.doc.accessors) - 1


def _material(doc: g.GLTF2, kind: str) -> int:
    doc.materials.append(
        g.Material(
            name=kind,
            pbrMetallicRoughness=g.PbrMetallicRoughness(
                baseColorFactor=list(MATERIALS[kind]), metallicFactor=0.0, roughnessFactor=0.8
            ),
        )
    )
    return len(doc.materials) - 1


def face_materials(skeleton: Skeleton, skin: body_mesh.SkinMesh) -> list[tuple[str, np.ndarray]]:
    """(material, triangle indices) per material: a triangle takes its vertices' majority material."""
    kinds = tuple(MATERIALS)
    bone_kind = np.array([kinds.index(_material_of(n)) for n in skeleton.names])
    vertex_kind = bone_kind[skin.joints[:, 0]]
    face_kind = np.median(vertex_kind[skin.indices], axis=1).astype(int)  # majority of three
    return [(k, skin.indices[face_kind == i]) for i, k in enumerate(kinds) if np.any(face_kind == i)]


def weights_u8(weights: np.ndarray) -> np.ndarray:
    """Weights as normalised unsigned bytes summing to exactly 255 (largest-remainder rounding)."""
    scaled = weights * 255.0
    out = np.floor(scaled).astype(np.int64)
    short = 255 - out.sum(axis=1)
    order = np.argsort(-(scaled - out), axis=1, kind="stable")
    for k in range(weights.shape[1]):
        out[np.arange(out.shape[0]), order[:, k]] += (short > k).astype(np.int64)
    return out.astype(np.uint8)


def _add_skinned_mesh(
    doc: g.GLTF2, packer: _Packer, skeleton: Skeleton, skin: body_mesh.SkinMesh, name: str
) -> int:
    """One mesh (a primitive per material, sharing the vertex attributes) bound to the skin; its index."""
    positions = axes.vec_to_y_up(skin.positions).astype(np.float32)
    normals = axes.vec_to_y_up(skin.normals)
    normals = (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype(np.float32)
    w8 = weights_u8(skin.weights)
    joints = np.where(w8 > 0, skin.joints, 0).astype(np.uint8)
    attributes = g.Attributes(
        POSITION=packer.add(positions, g.VEC3, target=g.ARRAY_BUFFER, bounds=True),
        NORMAL=packer.add(normals, g.VEC3, target=g.ARRAY_BUFFER),
        JOINTS_0=packer.add(joints, g.VEC4, target=g.ARRAY_BUFFER),
        WEIGHTS_0=packer.add(w8, g.VEC4, target=g.ARRAY_BUFFER, normalized=True),
    )
    index_type = np.uint16 if positions.shape[0] < 65535 else np.uint32
    prims = []
    for kind, faces in face_materials(skeleton, skin):
        indices = packer.add(faces.ravel().astype(index_type), g.SCALAR, target=g.ELEMENT_ARRAY_BUFFER)
        prims.append(g.Primitive(attributes=attributes, indices=indices, material=_material(doc, kind)))
    doc.meshes.append(g.Mesh(name=name, primitives=prims))
    return len(doc.meshes) - 1


def _matrix(pos: np.ndarray, q_wxyz: np.ndarray) -> np.ndarray:
    """4x4 of a rigid transform (translation, unit quaternion w, x, y, z)."""
    m = np.eye(4)
    m[:3, :3] = np.stack([quat.rotate(q_wxyz, e) for e in np.eye(3)], axis=1)
    m[:3, 3] = pos
    return m


def rest_world_y_up(model: mujoco.MjModel, skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray]:
    """World rest (model.qpos0) position (B, 3) and rotation (B, 4, w x y z) of each bone, in Y-up axes."""
    xpos, xquat = world_poses(model, model.qpos0)
    return (
        axes.vec_to_y_up(xpos[0][skeleton.body_ids]),
        axes.quat_to_y_up(xquat[0][skeleton.body_ids]),
    )


def inverse_bind_matrices(model: mujoco.MjModel, skeleton: Skeleton) -> np.ndarray:
    """(B, 4, 4) inverse of each bone's world rest transform (Y-up): the skin's bind pose is the rest pose."""
    pos, rot = rest_world_y_up(model, skeleton)
    return np.stack([np.linalg.inv(_matrix(p, q)) for p, q in zip(pos, rot, strict=True)])


def skin_mesh_of(model: mujoco.MjModel, skeleton: Skeleton, kind: str) -> body_mesh.SkinMesh:
    """The skinned mesh: `horse` (smooth surface over the segments) or `capsules` (the rigid preview)."""
    if kind == "horse":
        return body_mesh.horse_skin_mesh(model, skeleton)
    if kind == "capsules":
        xpos, xquat = world_poses(model, model.qpos0)
        return body_mesh.rigid_skin_mesh(skeleton, xpos[0][skeleton.body_ids], xquat[0][skeleton.body_ids])
    raise InputError(f"--mesh: unknown mesh {kind!r}; expected one of {', '.join(MESH_KINDS)}")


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


def gltf_document(model: mujoco.MjModel, motion: Motion, *, mesh: str = "horse") -> g.GLTF2:
    """The glTF document (with its binary blob set) of the horse walking `motion`."""
    skeleton = skeleton_from_model(model)
    skin_mesh = skin_mesh_of(model, skeleton, mesh)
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
            "mesh": mesh,
            "clips": {IN_PLACE_CLIP: "in place, loops", ROOT_MOTION_CLIP: "root advances at root_speed_mps"},
        }
    )
    doc = g.GLTF2(
        asset=g.Asset(version="2.0", generator="equigait", extras=info),
        scene=0,
        scenes=[g.Scene(name=motion.horse_id, nodes=[0])],
    )
    packer = _Packer(doc)
    mesh_index = _add_skinned_mesh(doc, packer, skeleton, skin_mesh, f"{motion.horse_id}_skin")
    root_bone = int(np.flatnonzero(skeleton.parents < 0)[0])
    ibm = inverse_bind_matrices(model, skeleton)
    # glTF matrices are column-major: store each matrix transposed, row by row.
    ibm_accessor = packer.add(np.transpose(ibm, (0, 2, 1)).reshape(-1, 16).astype(np.float32), g.MAT4)
    doc.skins.append(
        g.Skin(
            name=f"{motion.horse_id}_armature",
            joints=[1 + b for b in range(skeleton.n_bones)],
            skeleton=1 + root_bone,
            inverseBindMatrices=ibm_accessor,
        )
    )
    doc.nodes.append(
        g.Node(name=motion.horse_id, mesh=mesh_index, skin=0, children=[1 + root_bone], extras=info)
    )
    rest_t = axes.vec_to_y_up(skeleton.rest_pos)
    rest_r = _quat_xyzw(skeleton.rest_quat)
    for bone, name in enumerate(skeleton.names):
        doc.nodes.append(
            g.Node(
                name=name,
                translation=[float(v) for v in rest_t[bone]],
                rotation=[float(v) for v in rest_r[bone]],
                children=[1 + c for c in skeleton.children(bone)],
            )
        )

    # Keys on integer frames: frame k at k / fps exactly (as float32 can hold it).
    times = (np.arange(motion.n_frames, dtype=np.float64) / motion.fps).astype(np.float32)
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


def export_glb(model: mujoco.MjModel, motion: Motion, path: str | Path, *, mesh: str = "horse") -> Path:
    """Write the rigged, skinned horse and its `walk` / `walk_root_motion` clips as a binary glTF."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    gltf_document(model, motion, mesh=mesh).save_binary(str(path))
    return path
