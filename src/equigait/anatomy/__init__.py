"""Anatomy: base-model and growth data files -> HorseSpec (pure data, no MuJoCo).

Public API: load_base_model, load_growth, build_spec, HorseSpec (and its parts), youngest_age_days,
mature_age_days. `names` is the stable names contract.
"""

from equigait.anatomy.base_model import BaseModel, JointData, SegmentData, load_base_model
from equigait.anatomy.build import CONFORMATION_KEYS, build_spec, check_conformation
from equigait.anatomy.growth import GrowthCurves, PowerLaw, load_growth, mature_age_days, youngest_age_days
from equigait.anatomy.spec import Box, Capsule, HorseSpec, JointSpec, SegmentSpec

__all__ = [
    "CONFORMATION_KEYS",
    "BaseModel",
    "Box",
    "Capsule",
    "GrowthCurves",
    "HorseSpec",
    "JointData",
    "JointSpec",
    "PowerLaw",
    "SegmentData",
    "SegmentSpec",
    "build_spec",
    "check_conformation",
    "load_base_model",
    "load_growth",
    "mature_age_days",
    "youngest_age_days",
]
