"""BVH (Biovision hierarchy) of the walk cycle: the same skeleton and bone names as the glTF.

- Y up, metres (offsets and positions), degrees (rotations); axes converted as in `axes`.
- ROOT is the trunk with OFFSET 0 0 0 and channels `Xposition Yposition Zposition Zrotation
  Yrotation Xrotation` holding its world position and rotation (a zero offset means readers that
  add the offset and readers that do not agree on where the root is).
- Each JOINT has its rest offset from its parent (MuJoCo body position at model.qpos0, in the
  parent's frame) and channels `Zrotation Yrotation Xrotation`: its rotation relative to its
  parent, R = Rz(z) Ry(y) Rx(x). The lateral (flexion) axis of the legs is X, so it is the outer
  angle of the decomposition, free of the +-90 degree limit of the middle angle.
- Leaf bones end in an `End Site` at the far end of their geometry.
- Frames at the motion's exact rate (`Frame Time` = 1/fps, written to full double precision, so a
  reader set to 24/25/30/50/60 fps plays it at speed); the in-place cycle by default, first and
  last frame identical, or the root-motion cycle.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from equigait.export import axes, quat
from equigait.export.motion import Motion, root_motion_qpos
from equigait.export.skeleton import Skeleton, local_poses, skeleton_from_model

ROTATION_CHANNELS = ("Zrotation", "Yrotation", "Xrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
_EULER_ORDER = "ZYX"  # scipy intrinsic order matching ROTATION_CHANNELS
_MOVING_OFFSET_M = 1e-7


def _end_site(skeleton: Skeleton, bone: int) -> np.ndarray:
    """The point of the bone's geometry farthest from its origin (capsule/cylinder ends, geom centres)."""
    candidates = [np.zeros(3)]
    for geom in skeleton.geoms[bone]:
        candidates.append(geom.pos)
        if geom.type in (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)):
            reach = geom.size[1] + (geom.size[0] if geom.type == int(mujoco.mjtGeom.mjGEOM_CAPSULE) else 0.0)
            axis = quat.rotate(geom.quat, np.array([0.0, 0.0, 1.0]))
            candidates += [geom.pos + reach * axis, geom.pos - reach * axis]
    points = np.array(candidates)
    return points[np.argmax(np.linalg.norm(points, axis=1))]


def _name(name: str) -> str:
    return "_".join(name.split())


def _fmt(v: np.ndarray) -> str:
    # Rounding first (and adding 0.0) keeps "-0.000000" out of the file.
    return " ".join(f"{x:.6f}" for x in np.round(v, 6) + 0.0)


def _hierarchy(skeleton: Skeleton, moving: np.ndarray) -> list[str]:
    offsets = axes.vec_to_y_up(skeleton.rest_pos)
    lines: list[str] = ["HIERARCHY"]

    def joint(bone: int, depth: int) -> None:
        pad = "\t" * depth
        is_root = skeleton.parents[bone] < 0
        channels = (POSITION_CHANNELS if is_root or moving[bone] else ()) + ROTATION_CHANNELS
        lines.append(f"{pad}{'ROOT' if is_root else 'JOINT'} {_name(skeleton.names[bone])}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET {_fmt(np.zeros(3) if is_root else offsets[bone])}")
        lines.append(f"{pad}\tCHANNELS {len(channels)} {' '.join(channels)}")
        children = skeleton.children(bone)
        for child in children:
            joint(child, depth + 1)
        if not children:
            lines.extend(
                [
                    f"{pad}\tEnd Site",
                    f"{pad}\t{{",
                    f"{pad}\t\tOFFSET {_fmt(axes.vec_to_y_up(_end_site(skeleton, bone)))}",
                    f"{pad}\t}}",
                ]
            )
        lines.append(f"{pad}}}")

    joint(int(np.flatnonzero(skeleton.parents < 0)[0]), 0)
    return lines


def _depth_first(skeleton: Skeleton) -> list[int]:
    order: list[int] = []

    def visit(bone: int) -> None:
        order.append(bone)
        for child in skeleton.children(bone):
            visit(child)

    visit(int(np.flatnonzero(skeleton.parents < 0)[0]))
    return order


def bvh_text(model: mujoco.MjModel, motion: Motion, *, root_motion: bool = False) -> str:
    skeleton = skeleton_from_model(model)
    qpos = root_motion_qpos(model, motion) if root_motion else motion.qpos
    pos, rot = local_poses(model, skeleton, qpos)
    moving = np.ptp(pos, axis=0).max(axis=1) > _MOVING_OFFSET_M
    pos_y = axes.vec_to_y_up(pos)
    rot_y = axes.wxyz_to_xyzw(axes.quat_to_y_up(rot))
    frames, bones = rot_y.shape[:2]
    euler = Rotation.from_quat(rot_y.reshape(-1, 4)).as_euler(_EULER_ORDER, degrees=True)
    euler = np.unwrap(euler.reshape(frames, bones, 3), period=360.0, axis=0)

    columns = []
    for bone in _depth_first(skeleton):
        if skeleton.parents[bone] < 0 or moving[bone]:
            columns.append(pos_y[:, bone])
        columns.append(euler[:, bone])
    table = np.concatenate(columns, axis=1)
    if not root_motion:
        table[-1] = table[0]  # the in-place cycle closes exactly; keep the text identical too

    lines = _hierarchy(skeleton, moving)
    # repr: the shortest text that reads back as exactly the float 1/fps (0.041666666666666664 at 24).
    lines += ["MOTION", f"Frames: {frames}", f"Frame Time: {1.0 / motion.fps!r}"]
    lines += [_fmt(row) for row in table]
    return "\n".join(lines) + "\n"


def export_bvh(model: mujoco.MjModel, motion: Motion, path: str | Path, *, root_motion: bool = False) -> Path:
    """Write the cycle as BVH (in place unless root_motion); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(bvh_text(model, motion, root_motion=root_motion))
    return path
