"""The exported skeleton: one bone per MuJoCo body, and each bone's parent-relative pose per frame.

The skeleton is the subtree of the root body: `trunk` where the model has one, else the first body
on a free joint, else the first child of the world. Static world bodies (floor, markers) are left
out. Bodies keep their MuJoCo names, which are the stable `anatomy.names` at every age.

Poses come from MuJoCo's own forward kinematics (`mj_kinematics`), so any joint type (hinge, ball,
slide, free) is exported as the physics placed it; nothing here re-implements the kinematic chain.
All arrays in this module are in MuJoCo world axes; `axes` converts them for the file formats.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from equigait.export import quat

ROOT_BODY_NAME = "trunk"


@dataclass(frozen=True)
class Geom:
    """A visible primitive geom of one bone, in the bone's (body's) frame."""

    type: int  # mujoco.mjtGeom value
    size: np.ndarray  # (3,) MuJoCo geom_size
    pos: np.ndarray  # (3,)
    quat: np.ndarray  # (4,) w, x, y, z
    name: str


@dataclass(frozen=True)
class Skeleton:
    names: tuple[str, ...]  # bone names, parents before children
    body_ids: np.ndarray  # (B,) MuJoCo body id of each bone
    parents: np.ndarray  # (B,) index into `names` of each bone's parent; -1 for the root
    rest_pos: np.ndarray  # (B, 3) parent-relative translation at model.qpos0
    rest_quat: np.ndarray  # (B, 4) parent-relative rotation at model.qpos0
    geoms: tuple[tuple[Geom, ...], ...]  # (B,) visible geoms of each bone
    root_free_qposadr: int | None  # qpos address of the root's free joint, if it has one

    @property
    def n_bones(self) -> int:
        return len(self.names)

    def children(self, bone: int) -> tuple[int, ...]:
        return tuple(int(i) for i in np.flatnonzero(self.parents == bone))


_DRAWN_GEOMS = frozenset(
    int(t)
    for t in (
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        mujoco.mjtGeom.mjGEOM_BOX,
    )
)


def _root_body(model: mujoco.MjModel) -> int:
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY_NAME)
    if root > 0:
        return int(root)
    free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    if free.size:
        return int(model.jnt_bodyid[free[0]])
    world_children = np.flatnonzero(model.body_parentid[1:] == 0) + 1
    if not world_children.size:
        raise ValueError("the model has no body to export (the world has no children)")
    return int(world_children[0])


def _body_name(model: mujoco.MjModel, body: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body_{body}"


def _bone_geoms(model: mujoco.MjModel, body: int) -> tuple[Geom, ...]:
    start, count = int(model.body_geomadr[body]), int(model.body_geomnum[body])
    out = []
    for g in range(start, start + count) if start >= 0 else ():
        # alpha 0 marks collision-only helpers that the physics hides from its own renderer.
        if int(model.geom_type[g]) not in _DRAWN_GEOMS or model.geom_rgba[g, 3] <= 0.0:
            continue
        out.append(
            Geom(
                type=int(model.geom_type[g]),
                size=model.geom_size[g].copy(),
                pos=model.geom_pos[g].copy(),
                quat=model.geom_quat[g].copy(),
                name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom_{g}",
            )
        )
    return tuple(out)


def skeleton_from_model(model: mujoco.MjModel) -> Skeleton:
    root = _root_body(model)
    # Body ids are topologically sorted, so one pass finds the root's subtree in order.
    in_tree = np.zeros(model.nbody, dtype=bool)
    in_tree[root] = True
    for b in range(root + 1, model.nbody):
        in_tree[b] = in_tree[model.body_parentid[b]]
    body_ids = np.flatnonzero(in_tree)
    index_of = {int(b): i for i, b in enumerate(body_ids)}
    parents = np.array([index_of.get(int(model.body_parentid[b]), -1) for b in body_ids])

    free_adr = None
    jnt = int(model.body_jntadr[root])
    if jnt >= 0 and model.jnt_type[jnt] == mujoco.mjtJoint.mjJNT_FREE:
        free_adr = int(model.jnt_qposadr[jnt])

    names = tuple(_body_name(model, int(b)) for b in body_ids)
    rest_pos, rest_quat = _local_poses(model, body_ids, model.qpos0[None, :])
    return Skeleton(
        names=names,
        body_ids=body_ids,
        parents=parents,
        rest_pos=rest_pos[0],
        rest_quat=rest_quat[0],
        geoms=tuple(_bone_geoms(model, int(b)) for b in body_ids),
        root_free_qposadr=free_adr,
    )


def world_poses(model: mujoco.MjModel, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World position (F, nbody, 3) and rotation (F, nbody, 4) of every body at each qpos row."""
    qpos = np.atleast_2d(np.asarray(qpos, dtype=np.float64))
    if qpos.shape[1] != model.nq:
        raise ValueError(f"qpos has {qpos.shape[1]} columns but the model has nq={model.nq}")
    data = mujoco.MjData(model)
    xpos = np.empty((qpos.shape[0], model.nbody, 3))
    xquat = np.empty((qpos.shape[0], model.nbody, 4))
    for f, row in enumerate(qpos):  # one C call per frame; a clip has tens of frames
        data.qpos[:] = row
        mujoco.mj_kinematics(model, data)
        xpos[f] = data.xpos
        xquat[f] = data.xquat
    return xpos, xquat


def _local_poses(
    model: mujoco.MjModel, body_ids: np.ndarray, qpos: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    xpos, xquat = world_poses(model, qpos)
    parent = model.body_parentid[body_ids]  # world (id 0) sits at the origin, unrotated
    inv_parent = quat.conj(xquat[:, parent])
    local_pos = quat.rotate(inv_parent, xpos[:, body_ids] - xpos[:, parent])
    local_quat = quat.normalize(quat.mul(inv_parent, xquat[:, body_ids]))
    return local_pos, local_quat


def local_poses(model: mujoco.MjModel, skeleton: Skeleton, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parent-relative translation (F, B, 3) and rotation (F, B, 4) of each bone at each qpos row.

    The root's pose is relative to the world. Rotations are sign-continuous along frames.
    """
    pos, rot = _local_poses(model, skeleton.body_ids, qpos)
    return pos, quat.make_continuous(rot, axis=0)
