"""The base (mature) horse read from a TOML data file: segment masses, lengths, radii, joints."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from equigait.anatomy import names
from equigait.anatomy.toml_fields import Num, load_data_file

DEFAULT_BASE_FILE = "base_warmblood.toml"

_SEGMENT = {
    "mass_kg": Num(1e-3, 2000.0),
    "length_m": Num(1e-3, 3.0),
    "radius_m": Num(1e-3, 1.0),
    "com_fraction": Num(0.0, 1.0),
    "k_over_length": Num(0.05, 1.0),
}
_ARM = {**_SEGMENT, "scapula_length_m": Num(0.01, 2.0), "scapula_slope_deg": Num(20.0, 89.0)}
_HOOF = {
    **_SEGMENT,
    "sole_length_m": Num(0.01, 0.5),
    "sole_width_m": Num(0.01, 0.5),
    "sole_thickness_m": Num(0.002, 0.2),
    "sole_forward_m": Num(-0.2, 0.2),
}
_TRUNK = {
    "mass_kg": Num(1.0, 5000.0),
    "length_m": Num(0.1, 5.0),
    "radius_m": Num(0.02, 2.0),
    "com_forward_of_hip_m": Num(-1.0, 3.0),
    "com_below_hip_m": Num(-1.0, 1.0),
    "hip_to_scapula_m": Num(0.1, 4.0),
    "stance_half_width_m": Num(0.02, 1.5),
    "withers_above_scapula_m": Num(0.0, 1.0),
    "pelvis_slope_deg": Num(0.0, 80.0),
    "neck_base_forward_of_hip_m": Num(0.0, 4.0),
    "neck_base_above_hip_m": Num(-1.0, 2.0),
}
_JOINT = {"standing_angle_deg": Num(0.0, 360.0), "min_deg": Num(-180.0, 0.0), "max_deg": Num(0.0, 180.0)}


def _limb_schema(limb: str) -> dict[str, Any]:
    segs = names.limb_segments(limb)
    return {s: (_ARM if s == "arm" else _HOOF if s == "hoof" else _SEGMENT) for s in segs}


_SCHEMA: dict[str, Any] = {
    "format_version": int,
    "breed": str,
    "mass_kg": Num(1.0, 5000.0),
    "trunk": _TRUNK,
    "neck": _SEGMENT,
    "head": _SEGMENT,
    "fore": _limb_schema("fore"),
    "hind": _limb_schema("hind"),
    "joints": {
        **{j: _JOINT for j in names.AXIAL_JOINTS},
        "fore": {j: _JOINT for j in names.FORE_JOINTS},
        "hind": {j: _JOINT for j in names.HIND_JOINTS},
    },
}


@dataclass(frozen=True)
class SegmentData:
    mass_kg: float
    length_m: float
    radius_m: float
    com_fraction: float
    k_over_length: float
    extra: Mapping[str, float]  # arm: scapula_*; hoof: sole_*


@dataclass(frozen=True)
class JointData:
    standing_angle_deg: float
    min_deg: float
    max_deg: float


@dataclass(frozen=True)
class BaseModel:
    """A mature horse as read from its data file. Segment masses are as written (not renormalised)."""

    breed: str
    mass_kg: float
    trunk: Mapping[str, float]
    segments: Mapping[str, SegmentData]  # keys "neck", "head", "fore_arm", ..., "hind_hoof"
    joints: Mapping[str, JointData]  # keys are gait channels: "neck", "head", "fore_shoulder", ...
    source: str

    @property
    def segment_mass_sum_kg(self) -> float:
        per_limb = sum(v.mass_kg for k, v in self.segments.items() if k.startswith(("fore_", "hind_")))
        return (
            self.trunk["mass_kg"]
            + self.segments["neck"].mass_kg
            + self.segments["head"].mass_kg
            + 2 * per_limb
        )

    @property
    def mass_scale(self) -> float:
        """Factor that renormalises the segment masses to sum to mass_kg (Buchner's sum 97.7 %)."""
        return self.mass_kg / self.segment_mass_sum_kg


def _segment(raw: Mapping[str, float]) -> SegmentData:
    core = {k: raw[k] for k in _SEGMENT}
    extra = MappingProxyType({k: v for k, v in raw.items() if k not in _SEGMENT})
    return SegmentData(**core, extra=extra)


def load_base_model(path: Path | None = None) -> BaseModel:
    """Read and validate a base-model TOML file (default: the shipped Dutch Warmblood)."""
    source, data = load_data_file(path, DEFAULT_BASE_FILE, _SCHEMA)
    segments: dict[str, SegmentData] = {"neck": _segment(data["neck"]), "head": _segment(data["head"])}
    for limb in names.LIMBS:
        for seg in names.limb_segments(limb):
            segments[f"{limb}_{seg}"] = _segment(data[limb][seg])
    joints: dict[str, JointData] = {j: JointData(**data["joints"][j]) for j in names.AXIAL_JOINTS}
    for limb in names.LIMBS:
        for j in names.limb_joints(limb):
            joints[f"{limb}_{j}"] = JointData(**data["joints"][limb][j])
    return BaseModel(
        breed=data["breed"],
        mass_kg=data["mass_kg"],
        trunk=MappingProxyType(dict(data["trunk"])),
        segments=MappingProxyType(segments),
        joints=MappingProxyType(joints),
        source=source,
    )
