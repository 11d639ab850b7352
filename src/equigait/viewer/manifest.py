"""The herd manifest (`herd.json`) the viewer loads, read from a file or made for a plain run dir.

Format: {"horses": [{"id", "age_days", "mass_kg", "speed_mps", "duty_factors": {"LF": ..},
"footfall_phases": {..}, "files": {"glb": "relative/path.glb", "bvh": .., "csv": ..}, ..}]};
paths are relative to the manifest's folder. A folder without herd.json is viewable too: every
.glb under it becomes a horse, described by the metadata its exporter stored in the asset extras.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Any

from equigait.errors import InputError

MANIFEST_NAME = "herd.json"
_GLB_MAGIC = b"glTF"
_JSON_CHUNK = 0x4E4F534A

# Asset extras written by equigait.export.gltf -> manifest fields.
_EXTRAS_FIELDS = {
    "horse_id": "id",
    "age_days": "age_days",
    "mass_kg": "mass_kg",
    "root_speed_mps": "speed_mps",
    "duty_factors": "duty_factors",
    "footfall_phases": "footfall_phases",
    "loop_closure_error": "loop_closure_error",
    "cost_of_transport": "cost_of_transport",
    "seed": "seed",
    "fallen": "fallen",
}


def load_manifest(path: Path) -> dict[str, Any]:
    """Read and check a herd.json; InputError naming the file and field on a bad one."""
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read herd manifest: {exc}", source=str(path)) from exc
    except json.JSONDecodeError as exc:
        raise InputError(f"line {exc.lineno}: not valid JSON ({exc.msg})", source=str(path)) from exc
    horses = data.get("horses") if isinstance(data, dict) else None
    if not isinstance(horses, list) or not horses:
        raise InputError('expected an object {"horses": [...]} with at least one horse', source=str(path))
    for i, horse in enumerate(horses):
        files = horse.get("files") if isinstance(horse, dict) else None
        if not isinstance(files, dict) or not isinstance(files.get("glb"), str):
            raise InputError(f"horses[{i}].files.glb: expected the path of a .glb file", source=str(path))
        glb = path.parent / files["glb"]
        if not glb.is_file():
            raise InputError(f"horses[{i}].files.glb: no such file {glb}", source=str(path))
    return data


def glb_extras(path: Path) -> dict[str, Any]:
    """The asset `extras` of a .glb (its JSON chunk only; the binary chunk is not read)."""
    with path.open("rb") as f:
        header = f.read(20)
        if len(header) < 20 or header[:4] != _GLB_MAGIC:
            raise InputError("not a binary glTF (.glb) file", source=str(path))
        length, kind = struct.unpack_from("<II", header, 12)
        if kind != _JSON_CHUNK:
            raise InputError("the first GLB chunk is not JSON", source=str(path))
        try:
            doc = json.loads(f.read(length))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InputError(f"bad JSON chunk ({exc})", source=str(path)) from exc
    asset = doc.get("asset") if isinstance(doc, dict) else None
    if not isinstance(asset, dict):
        raise InputError("the JSON chunk is not a glTF object with an 'asset' object", source=str(path))
    extras = asset.get("extras", {})
    return extras if isinstance(extras, dict) else {}


def manifest_for_dir(folder: Path) -> dict[str, Any]:
    """A manifest listing every .glb under folder (a run dir, or a herd without herd.json)."""
    glbs = sorted(folder.rglob("*.glb"))
    if not glbs:
        raise InputError(f"no {MANIFEST_NAME} and no .glb files to show", source=str(folder))
    horses = []
    for glb in glbs:
        extras = glb_extras(glb)
        entry: dict[str, Any] = {"id": glb.stem}
        entry.update({out: extras[key] for key, out in _EXTRAS_FIELDS.items() if key in extras})
        files = {"glb": glb.relative_to(folder).as_posix()}
        for ext in ("bvh", "csv", "mp4"):
            sibling = glb.with_suffix(f".{ext}")
            if sibling.is_file():
                files[ext] = sibling.relative_to(folder).as_posix()
        entry["files"] = files
        horses.append(entry)
    return {"horses": horses}


def manifest_of(folder: Path) -> tuple[dict[str, Any], bool]:
    """(manifest, whether it came from a herd.json file) for a herd or run dir."""
    path = folder / MANIFEST_NAME
    if path.is_file():
        return load_manifest(path), True
    return manifest_for_dir(folder), False
