"""Write a motion in several formats at once, named after the horse."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

import mujoco

from equigait.errors import InputError
from equigait.export.bvh import export_bvh
from equigait.export.csv_export import export_csv
from equigait.export.gltf import MESH_KINDS, export_glb
from equigait.export.motion import DEFAULT_FPS, FPS_CHOICES, Motion, retime
from equigait.export.video import render_video

Exporter = Callable[[mujoco.MjModel, Motion, Path], Path]


def _usd(model: mujoco.MjModel, motion: Motion, path: Path, *, mesh: str = "horse") -> Path:
    # usd-core is imported only when a USD file is asked for: it is large and slow to load.
    from equigait.export.usd import write_horse_stage

    return write_horse_stage(model, motion, path, mesh=mesh)


EXPORTERS: dict[str, Exporter] = {
    "glb": export_glb,
    "usd": _usd,
    "bvh": export_bvh,
    "csv": export_csv,
    "mp4": render_video,
}
_TAKES_MESH = frozenset({"glb", "usd"})
ROOT_MOTION_BVH = "bvh_root_motion"  # the files key of `<id>_root_motion.bvh`, written with bvh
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
    model: mujoco.MjModel,
    motion: Motion,
    out_dir: str | Path,
    formats: Iterable[str] = DEFAULT_FORMATS,
    *,
    fps: float | None = None,
    mesh: str = "horse",
) -> dict[str, Path]:
    """Write `<out_dir>/<horse_id>.<format>` for each format; returns format -> path.

    With bvh, `<horse_id>_root_motion.bvh` too (key `ROOT_MOTION_BVH`): BVH has no clips.

    fps (one of `motion.FPS_CHOICES`; default: the motion's own when it is one, else 30) re-times
    the cycle so every file has its keys on integer frames; mesh is `horse` or `capsules`.
    """
    formats = tuple(formats)
    parse_formats(",".join(formats))
    if mesh not in MESH_KINDS:
        raise InputError(f"--mesh: unknown mesh {mesh!r}; expected one of {', '.join(MESH_KINDS)}")
    if fps is None:
        fps = motion.fps if motion.fps in FPS_CHOICES else DEFAULT_FPS
    motion = retime(model, motion, fps)
    out_dir = Path(out_dir)
    out: dict[str, Path] = {}
    for f in formats:
        path = out_dir / f"{motion.horse_id}.{f}"
        if f in _TAKES_MESH:
            out[f] = EXPORTERS[f](model, motion, path, mesh=mesh)  # type: ignore[call-arg]
        elif f == "mp4":
            out[f] = render_video(model, motion, path, fps=float(motion.fps))
        elif f == "bvh":
            out[f] = export_bvh(model, motion, path)
            # A BVH holds one take: the root-motion cycle (the trunk advancing at the walk's speed,
            # for placing a horse along a path) goes in a file of its own beside the in-place one.
            out[ROOT_MOTION_BVH] = export_bvh(
                model, motion, out_dir / f"{motion.horse_id}_root_motion.bvh", root_motion=True
            )
        else:
            out[f] = EXPORTERS[f](model, motion, path)
    return out
