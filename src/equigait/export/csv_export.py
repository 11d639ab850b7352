"""CSV of the walk cycle: one row per frame, for spreadsheets and plotting.

Columns: `time_s`; the root's position `root_x_m, root_y_m, root_z_m` and orientation
`root_roll_deg, root_pitch_deg, root_yaw_deg` in MuJoCo world axes (X forward, Y left, Z up; roll
about X, pitch about Y, yaw about Z); then every hinge angle `<joint>_deg` (q = 0 is square
standing, q > 0 flexion), in `anatomy.names.joint_names()` order, then any other hinges.
The in-place cycle by default (last row = first row), or the root-motion cycle.
"""

from __future__ import annotations

import csv
from pathlib import Path

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from equigait.anatomy import names
from equigait.export.motion import Motion, free_joint_qposadr, root_motion_qpos

ROOT_COLUMNS = ("root_x_m", "root_y_m", "root_z_m", "root_roll_deg", "root_pitch_deg", "root_yaw_deg")


def hinge_columns(model: mujoco.MjModel) -> list[tuple[str, int]]:
    """(name, qpos address) of every hinge, the stable joint names first in their order."""
    hinges = {}
    for j in np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(j)) or f"joint_{j}"
        hinges[name] = int(model.jnt_qposadr[j])
    first = [n for n in names.joint_names() if n in hinges]
    rest = [n for n in hinges if n not in set(first)]
    return [(n, hinges[n]) for n in first + rest]


def csv_table(
    model: mujoco.MjModel, motion: Motion, *, root_motion: bool = False
) -> tuple[list[str], np.ndarray]:
    qpos = root_motion_qpos(model, motion) if root_motion else motion.qpos
    hinges = hinge_columns(model)
    columns = [motion.times[:, None]]
    header = ["time_s"]
    free = free_joint_qposadr(model)
    if free is not None:
        wxyz = qpos[:, free + 3 : free + 7]
        # scipy extrinsic "xyz" = roll about X, then pitch about Y, then yaw about Z (world axes).
        rpy = Rotation.from_quat(np.concatenate((wxyz[:, 1:], wxyz[:, :1]), axis=1)).as_euler(
            "xyz", degrees=True
        )
        columns += [qpos[:, free : free + 3], np.unwrap(rpy, period=360.0, axis=0)]
        header += list(ROOT_COLUMNS)
    columns.append(np.degrees(qpos[:, [adr for _, adr in hinges]]))
    header += [f"{n}_deg" for n, _ in hinges]
    return header, np.concatenate(columns, axis=1)


def export_csv(model: mujoco.MjModel, motion: Motion, path: str | Path, *, root_motion: bool = False) -> Path:
    """Write the cycle as CSV (in place unless root_motion); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header, table = csv_table(model, motion, root_motion=root_motion)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows([[f"{v:.6f}" for v in row] for row in np.round(table, 6) + 0.0])
    return path
