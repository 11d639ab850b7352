"""Exports of a horse and its recorded walk cycle: glTF (.glb), USD, BVH, CSV and MP4 video.

Bones are MuJoCo bodies with their stable names (`anatomy.names`); glTF and USD carry one skeleton
and one skinned horse-shaped mesh (`body_mesh`); files are Y-up metres (MuJoCo is Z-up: see
`axes`). Start from a `Motion` (`motion_from_qpos`: exact frame rate, heading-aligned, grounded).
"""

from equigait.export.bundle import DEFAULT_FORMATS, EXPORTERS, export_all, parse_formats
from equigait.export.bvh import export_bvh
from equigait.export.csv_export import export_csv
from equigait.export.gltf import export_glb
from equigait.export.motion import Motion, motion_from_qpos
from equigait.export.video import render_video

__all__ = [
    "DEFAULT_FORMATS",
    "EXPORTERS",
    "Motion",
    "export_all",
    "export_bvh",
    "export_csv",
    "export_glb",
    "motion_from_qpos",
    "parse_formats",
    "render_video",
]
