"""USD (Pixar's usd-core) of a horse and its walk cycle, and a herd stage referencing each horse.

One horse file (`<horse_id>.usd`), for Houdini, Maya, Golaem and Omniverse pipelines:

    /<horse_id>                 SkelRoot, the default prim (kind component)
        Skeleton                Skeleton: joints = the bones as paths ("trunk", "trunk/neck", ...),
                                bind transforms = world rest pose, rest transforms = local rest pose;
                                variant set `clip` picks its animation source: walk | walk_root_motion
        Skeleton/walk           SkelAnimation, the in-place cycle (first and last sample identical)
        Skeleton/walk_root_motion  SkelAnimation, the root advancing at root speed along +Z
        Body                    Mesh: the same skinned surface as the glTF (joint indices and weights,
                                4 per vertex), display colour per face (coat, points, hoof)

Stage: Y up, metres (metersPerUnit 1), timeCodesPerSecond = framesPerSecond = the motion's exact
frame rate, time codes 0 .. frames - 1 on integer frames. Joint rotations and translations are the
glTF's (same bones, same Y-up axes, same local poses), so a pipeline may mix the two files.

`write_herd_stage` writes a stage whose prims reference each horse file at given places;
`write_herd_usda` writes `herd.usda` with the horses side by side in rows (`layout.herd_layout`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np
from pxr import Gf, Kind, Sdf, Tf, Usd, UsdGeom, UsdSkel, Vt

from equigait.export import axes, body_mesh, quat
from equigait.export.gltf import (
    IN_PLACE_CLIP,
    MATERIALS,
    ROOT_MOTION_CLIP,
    face_materials,
    rest_world_y_up,
    skin_mesh_of,
    weights_u8,
)
from equigait.export.jsonsafe import jsonable
from equigait.export.layout import herd_layout
from equigait.export.motion import Motion, root_motion_qpos
from equigait.export.skeleton import Skeleton, local_poses, skeleton_from_model

CLIP_VARIANT_SET = "clip"
HERD_STAGE = "herd.usda"


def _prim_name(text: str) -> str:
    return Tf.MakeValidIdentifier(text)


def joint_paths(skeleton: Skeleton) -> list[str]:
    """UsdSkel joint paths: each bone's name below its parent's path (parents come first)."""
    paths: list[str] = []
    for bone, name in enumerate(skeleton.names):
        parent = int(skeleton.parents[bone])
        paths.append(_prim_name(name) if parent < 0 else f"{paths[parent]}/{_prim_name(name)}")
    return paths


def _gf_matrix(pos: np.ndarray, q_wxyz: np.ndarray) -> Gf.Matrix4d:
    """Gf matrices act on row vectors (translation in the last row): the transpose of ours."""
    m = np.eye(4)
    m[:3, :3] = np.stack([quat.rotate(q_wxyz, e) for e in np.eye(3)], axis=1)
    m[:3, 3] = pos
    return Gf.Matrix4d(m.T.tolist())


def _quatf(q: np.ndarray) -> list[Gf.Quatf]:
    return [Gf.Quatf(float(w), Gf.Vec3f(float(x), float(y), float(z))) for w, x, y, z in q]


def _animation(
    stage: Usd.Stage, path: str, joints: list[str], pos: np.ndarray, rot: np.ndarray
) -> UsdSkel.Animation:
    anim = UsdSkel.Animation.Define(stage, path)
    anim.CreateJointsAttr(Vt.TokenArray(joints))
    scales = anim.CreateScalesAttr()
    scales.Set(Vt.Vec3hArray([Gf.Vec3h(1.0, 1.0, 1.0)] * len(joints)))
    t_attr, r_attr = anim.CreateTranslationsAttr(), anim.CreateRotationsAttr()
    for frame in range(pos.shape[0]):
        t_attr.Set(Vt.Vec3fArray([Gf.Vec3f(*map(float, p)) for p in pos[frame]]), Usd.TimeCode(frame))
        r_attr.Set(Vt.QuatfArray(_quatf(rot[frame])), Usd.TimeCode(frame))
    return anim


def _body(
    stage: Usd.Stage, path: str, skel: UsdSkel.Skeleton, skeleton: Skeleton, skin: body_mesh.SkinMesh
) -> None:
    mesh = UsdGeom.Mesh.Define(stage, path)
    points = axes.vec_to_y_up(skin.positions)
    normals = axes.vec_to_y_up(skin.normals)
    mesh.CreatePointsAttr(Vt.Vec3fArray([Gf.Vec3f(*map(float, p)) for p in points]))
    mesh.CreateNormalsAttr(Vt.Vec3fArray([Gf.Vec3f(*map(float, n)) for n in normals]))
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    groups = face_materials(skeleton, skin)
    faces = np.concatenate([f for _, f in groups])
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray([3] * faces.shape[0]))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray(faces.ravel().tolist()))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    lo, hi = points.min(axis=0), points.max(axis=0)
    mesh.CreateExtentAttr(Vt.Vec3fArray([Gf.Vec3f(*map(float, lo)), Gf.Vec3f(*map(float, hi))]))
    colours = [Gf.Vec3f(*MATERIALS[kind][:3]) for kind, f in groups for _ in range(f.shape[0])]
    display = mesh.CreateDisplayColorPrimvar(UsdGeom.Tokens.uniform)
    display.Set(Vt.Vec3fArray(colours))

    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    # The same weights as the glTF stores (bytes summing to 255), so both files skin identically.
    w = weights_u8(skin.weights).astype(np.float64) / 255.0
    j = np.where(w > 0, skin.joints, 0)
    binding.CreateJointIndicesPrimvar(False, body_mesh.MAX_INFLUENCES).Set(Vt.IntArray(j.ravel().tolist()))
    binding.CreateJointWeightsPrimvar(False, body_mesh.MAX_INFLUENCES).Set(Vt.FloatArray(w.ravel().tolist()))
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))


def write_horse_stage(
    model: mujoco.MjModel, motion: Motion, path: str | Path, *, mesh: str = "horse"
) -> Path:
    """Write the horse's SkelRoot (skeleton, two clips, skinned body) as a USD file; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    skeleton = skeleton_from_model(model)
    skin = skin_mesh_of(model, skeleton, mesh)
    joints = joint_paths(skeleton)

    layer = Sdf.Layer.CreateNew(str(path)) if not path.exists() else Sdf.Layer.FindOrOpen(str(path))
    layer.Clear()
    stage = Usd.Stage.Open(layer)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(motion.fps)
    stage.SetFramesPerSecond(motion.fps)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(motion.n_frames - 1)

    root_path = "/" + _prim_name(motion.horse_id)
    root = UsdSkel.Root.Define(stage, root_path)
    stage.SetDefaultPrim(root.GetPrim())
    Usd.ModelAPI(root.GetPrim()).SetKind(Kind.Tokens.component)
    root.GetPrim().SetCustomDataByKey("equigait", jsonable({**dict(motion.metadata), "fps": motion.fps}))

    skel = UsdSkel.Skeleton.Define(stage, f"{root_path}/Skeleton")
    skel.CreateJointsAttr(Vt.TokenArray(joints))
    skel.CreateJointNamesAttr(Vt.TokenArray(list(skeleton.names)))
    world_pos, world_rot = rest_world_y_up(model, skeleton)
    skel.CreateBindTransformsAttr(
        Vt.Matrix4dArray([_gf_matrix(p, q) for p, q in zip(world_pos, world_rot, strict=True)])
    )
    rest_pos, rest_rot = axes.vec_to_y_up(skeleton.rest_pos), axes.quat_to_y_up(skeleton.rest_quat)
    skel.CreateRestTransformsAttr(
        Vt.Matrix4dArray([_gf_matrix(p, q) for p, q in zip(rest_pos, rest_rot, strict=True)])
    )

    pos, rot = local_poses(model, skeleton, motion.qpos)
    pos[-1], rot[-1] = pos[0], rot[0]
    rm_pos, _ = local_poses(model, skeleton, root_motion_qpos(model, motion))
    rot_y = quat.normalize(axes.quat_to_y_up(rot))
    clips = {
        IN_PLACE_CLIP: _animation(
            stage, f"{root_path}/Skeleton/{IN_PLACE_CLIP}", joints, axes.vec_to_y_up(pos), rot_y
        ),
        ROOT_MOTION_CLIP: _animation(
            stage, f"{root_path}/Skeleton/{ROOT_MOTION_CLIP}", joints, axes.vec_to_y_up(rm_pos), rot_y
        ),
    }
    binding = UsdSkel.BindingAPI.Apply(skel.GetPrim())
    variants = skel.GetPrim().GetVariantSets().AddVariantSet(CLIP_VARIANT_SET)
    for name, anim in clips.items():
        variants.AddVariant(name)
        variants.SetVariantSelection(name)
        with variants.GetVariantEditContext():
            binding.CreateAnimationSourceRel().SetTargets([anim.GetPath()])
    variants.SetVariantSelection(IN_PLACE_CLIP)

    _body(stage, f"{root_path}/Body", skel, skeleton, skin)
    layer.Save()
    return path


def write_herd_stage(
    horses: Sequence[tuple[str, Path, tuple[float, float, float]]], path: str | Path, fps: float
) -> Path:
    """A stage `/herd` referencing each horse file (id, file, Y-up position in metres), paths relative."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    layer = Sdf.Layer.CreateNew(str(path)) if not path.exists() else Sdf.Layer.FindOrOpen(str(path))
    layer.Clear()
    stage = Usd.Stage.Open(layer)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(fps)
    stage.SetFramesPerSecond(fps)
    herd = UsdGeom.Xform.Define(stage, "/herd")
    stage.SetDefaultPrim(herd.GetPrim())
    Usd.ModelAPI(herd.GetPrim()).SetKind(Kind.Tokens.assembly)
    for horse_id, file, position in horses:
        # No type of its own: the prim is the horse's SkelRoot, brought in by the reference.
        prim = stage.DefinePrim(f"/herd/{_prim_name(horse_id)}")
        rel = Path(os.path.relpath(file, path.parent)).as_posix()
        prim.GetReferences().AddReference(rel if rel.startswith(".") else f"./{rel}")
        UsdGeom.Xformable(prim).AddTranslateOp().Set(Gf.Vec3d(*position))
    layer.Save()
    return path


def write_herd_usda(
    horses: Sequence[tuple[str, Path, tuple[float, float]]], folder: str | Path, fps: float
) -> Path:
    """`folder/herd.usda` referencing each horse (id, .usd file, (length, width) footprint in metres).

    The horses stand side by side in rows (`layout.herd_layout`), spaced for the longest and widest
    of them, in the given order: the same places as the browser viewer gives them.
    """
    if not horses:
        raise ValueError("a herd stage needs at least one horse")
    length = max(h[2][0] for h in horses)
    width = max(h[2][1] for h in horses)
    places = herd_layout(len(horses), length, width)
    return write_herd_stage(
        [(hid, path, place) for (hid, path, _), place in zip(horses, places, strict=True)],
        Path(folder) / HERD_STAGE,
        fps,
    )
