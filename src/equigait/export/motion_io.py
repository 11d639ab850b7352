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


# A fixed member date: np.savez stamps each member with the current time, so the same motion
# saved twice gave different files. 1980-01-01 is the earliest date a zip can hold.
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


def save_motion(path: str | Path, motion: Motion) -> Path:
    """An .npz (what np.load reads) whose bytes depend only on the motion: no time stamps."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {
        "qpos": np.asarray(motion.qpos, dtype=np.float64),
        "fps": np.float64(motion.fps),
        "root_speed_mps": np.float64(motion.root_speed_mps),
        "period_s": np.float64(motion.period_s),
        "metadata": np.array(json.dumps(jsonable(dict(motion.metadata)), sort_keys=True)),
    }
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED) as z:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_DATE)
            with z.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)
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
