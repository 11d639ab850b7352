"""Write a motion in several formats at once, named after the horse."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

import mujoco

from equigait.errors import InputError
from equigait.export.bvh import export_bvh
from equigait.export.csv_export import export_csv
from equigait.export.gltf import export_glb
from equigait.export.motion import Motion
from equigait.export.video import render_video

Exporter = Callable[[mujoco.MjModel, Motion, Path], Path]
EXPORTERS: dict[str, Exporter] = {
    "glb": export_glb,
    "bvh": export_bvh,
    "csv": export_csv,
    "mp4": render_video,
}
DEFAULT_FORMATS = ("glb", "bvh", "csv")


def parse_formats(text: str) -> tuple[str, ...]:
    """`"glb,bvh"` -> ("glb", "bvh"); an unknown name is an InputError naming the known ones."""
    formats = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    unknown = [f for f in formats if f not in EXPORTERS]
    if unknown or not formats:
        raise InputError(
            f"--formats: unknown format(s) {unknown or [text]}; expected a comma list of {sorted(EXPORTERS)}"
        )
    return formats


def export_all(
    model: mujoco.MjModel, motion: Motion, out_dir: str | Path, formats: Iterable[str] = DEFAULT_FORMATS
) -> dict[str, Path]:
    """Write `<out_dir>/<horse_id>.<format>` for each format; returns format -> path."""
    formats = tuple(formats)
    parse_formats(",".join(formats))
    out_dir = Path(out_dir)
    return {f: EXPORTERS[f](model, motion, out_dir / f"{motion.horse_id}.{f}") for f in formats}
