"""The herd.json entry of an exported horse (the herd code collects these into the manifest)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from equigait.export.jsonsafe import jsonable
from equigait.export.motion import Motion

# Metadata keys copied to the entry when the Motion carries them (what a delivered horse reports).
ENTRY_KEYS = (
    "age_days",
    "mass_kg",
    "hip_height_m",
    "seed",
    "cost_of_transport",
    "duty_factors",
    "footfall_phases",
    "froude",
    "fallen",
    "loop_closure_error",
    "fps",
    "travel_heading_deg",
    "trunk_heading_error_deg",
)


def manifest_entry(
    motion: Motion, files: Mapping[str, Path], manifest_dir: str | Path, **extra: Any
) -> dict[str, Any]:
    """{"id", "speed_mps", "period_s", <ENTRY_KEYS found in metadata>, **extra, "files": {fmt: relpath}}."""
    entry: dict[str, Any] = {
        "id": motion.horse_id,
        "speed_mps": motion.root_speed_mps,
        "period_s": motion.period_s,
    }
    entry.update({k: motion.metadata[k] for k in ENTRY_KEYS if k in motion.metadata})
    entry.update(extra)
    entry["files"] = {fmt: Path(os.path.relpath(p, manifest_dir)).as_posix() for fmt, p in files.items()}
    return jsonable(entry)
