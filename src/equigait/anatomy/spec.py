"""HorseSpec: a horse of one age as pure data (no MuJoCo), ready to be turned into a model.

Frames: every body frame is parallel to the world frame in the standing pose (X forward, Y to the
horse's left, Z up). A segment's origin is its proximal joint; the trunk's origin is midway between
the hip joints at hip-joint height, so the trunk's standing height equals the hip height.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class Capsule:
    """A drawn (non-colliding) bone in its body's frame."""

    start_m: Vec3
    end_m: Vec3
    radius_m: float


@dataclass(frozen=True)
class Box:
    """The hoof sole: the only geometry that touches the ground. half_size_m as MuJoCo box sizes."""

    center_m: Vec3
    half_size_m: Vec3


@dataclass(frozen=True)
class SegmentSpec:
    name: str  # body name, anatomy.names.body_names()
    parent: str  # parent body name ("world" for the trunk)
    pos_m: Vec3  # body origin in the parent's frame at standing
    length_m: float  # proximal joint -> distal joint (arm: humerus; hoof: coffin joint -> sole)
    radius_m: float
    mass_kg: float
    com_m: Vec3  # centre of mass in the body frame
    inertia_kgm2: Vec3  # principal moments about the COM
    inertia_quat: Quat  # principal axes in the body frame (w, x, y, z)
    capsules: tuple[Capsule, ...]
    sole: Box | None = None  # hooves only


@dataclass(frozen=True)
class JointSpec:
    name: str  # anatomy.names.joint_names()
    parent: str  # body the joint hangs from
    child: str  # body it moves (the joint is at the child's origin)
    axis: Vec3  # hinge axis in the child frame; positive rotation = flexion
    standing_angle_deg: float  # anatomical angle at q = 0 (definition in the base data file)
    range_deg: tuple[float, float]  # q range relative to standing


@dataclass(frozen=True)
class HorseSpec:
    age_days: float
    breed: str  # "<base breed> base, <growth breed> growth"
    mass_kg: float
    hip_height_m: float  # hip-joint centre above ground, standing (Froude-number h)
    withers_height_m: float  # top of the withers above ground, from the scapula geometry
    body_length_m: float
    stance_half_width_m: float
    trunk_height_m: float  # standing height of the trunk frame origin (= hip height)
    segments: tuple[SegmentSpec, ...]  # anatomy.names.body_names() order
    joints: tuple[JointSpec, ...]  # anatomy.names.joint_names() order
    conformation: Mapping[str, float]  # scale factors used: mass, height, length, girth, width
    fractions: Mapping[str, float]  # growth fractions of mature at this age
    sources: Mapping[str, str]  # base and growth data files

    def segment(self, name: str) -> SegmentSpec:
        for s in self.segments:
            if s.name == name:
                return s
        raise KeyError(name)

    def joint(self, name: str) -> JointSpec:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(name)

    def summary(self) -> dict[str, Any]:
        """JSON-ready description (the `equigait model --json` payload)."""
        return {
            "age_days": self.age_days,
            "breed": self.breed,
            "mass_kg": self.mass_kg,
            "hip_height_m": self.hip_height_m,
            "withers_height_m": self.withers_height_m,
            "body_length_m": self.body_length_m,
            "stance_half_width_m": self.stance_half_width_m,
            "conformation": dict(self.conformation),
            "growth_fractions": dict(self.fractions),
            "segments": [
                {
                    "name": s.name,
                    "mass_kg": s.mass_kg,
                    "length_m": s.length_m,
                    "radius_m": s.radius_m,
                    "inertia_kgm2": list(s.inertia_kgm2),
                }
                for s in self.segments
            ],
            "joints": [
                {
                    "name": j.name,
                    "standing_angle_deg": j.standing_angle_deg,
                    "range_deg": list(j.range_deg),
                }
                for j in self.joints
            ],
            "sources": dict(self.sources),
        }
