"""A run folder's exportable content: `model.xml` (MJCF) and `motion.npz` (a Motion).

Until the optimiser and herd code hand motions over directly, this is the contract the `export`
and `render` commands read: any folder holding both files is a run. NPZ holds plain numeric
arrays and the metadata as a JSON string (no pickled objects).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import mujoco
import numpy as np

from equigait.errors import InputError
from equigait.export.jsonsafe import jsonable
from equigait.export.motion import Motion

MODEL_FILE = "model.xml"
MOTION_FILE = "motion.npz"


def save_motion(path: str | Path, motion: Motion) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as f:
        np.savez(
            f,
            qpos=motion.qpos,
            fps=np.float64(motion.fps),
            root_speed_mps=np.float64(motion.root_speed_mps),
            period_s=np.float64(motion.period_s),
            metadata=np.array(json.dumps(jsonable(dict(motion.metadata)))),
        )
    return path


def load_motion(path: str | Path) -> Motion:
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            missing = {"qpos", "fps", "root_speed_mps", "period_s", "metadata"} - set(z.files)
            if missing:
                raise InputError(f"missing arrays {sorted(missing)}", source=str(path))
            return Motion(
                fps=float(z["fps"]),
                qpos=np.asarray(z["qpos"], dtype=np.float64),
                root_speed_mps=float(z["root_speed_mps"]),
                period_s=float(z["period_s"]),
                metadata=json.loads(str(z["metadata"])),
            )
    except (OSError, ValueError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise InputError(f"not a readable motion file ({exc})", source=str(path)) from exc


def save_run(folder: str | Path, mjcf: str, motion: Motion) -> Path:
    """Write model.xml (MJCF text, e.g. `physics.model.build_mjcf(spec)`) and motion.npz into folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / MODEL_FILE).write_text(mjcf)
    save_motion(folder / MOTION_FILE, motion)
    return folder


def find_runs(folder: str | Path) -> list[Path]:
    """Every folder at or under `folder` holding a motion.npz and a model.xml, sorted."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("not a folder", source=str(folder))
    return sorted(p.parent for p in folder.rglob(MOTION_FILE) if (p.parent / MODEL_FILE).is_file())


def load_run(folder: str | Path) -> tuple[mujoco.MjModel, Motion]:
    folder = Path(folder)
    xml = folder / MODEL_FILE
    if not xml.is_file():
        raise InputError(
            f"no {MODEL_FILE}: expected a run folder with {MODEL_FILE} and {MOTION_FILE}", source=str(folder)
        )
    try:
        model = mujoco.MjModel.from_xml_path(str(xml))
    except ValueError as exc:
        raise InputError(f"cannot load the MuJoCo model ({exc})", source=str(xml)) from exc
    motion = load_motion(folder / MOTION_FILE)
    if motion.qpos.shape[1] != model.nq:
        raise InputError(
            f"qpos has {motion.qpos.shape[1]} columns, {MODEL_FILE} has nq={model.nq}",
            source=str(folder / MOTION_FILE),
        )
    return model, motion
