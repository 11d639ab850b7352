"""Standing limb geometry chained from the standing joint angles, in the sagittal plane.

A direction is an angle alpha from straight down, positive pointing forward (+X):
d(alpha) = (sin alpha, 0, -cos alpha). A joint with flexion sign s (+1: flexion swings the distal
segment backward, hinge axis +Y; -1: forward, axis -Y) and standing angle theta (flexor side,
180 = straight) turns the limb by alpha_child = alpha_parent - s * (180 - theta).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from equigait.anatomy.base_model import BaseModel

# Flexion sign per joint (see the module docstring); q > 0 is flexion, protraction for shoulder/hip.
FLEX_SIGN: Mapping[str, int] = {
    "neck": 1,
    "head": 1,
    "fore_shoulder": -1,
    "fore_elbow": -1,
    "fore_carpus": 1,
    "fore_fetlock": 1,
    "fore_coffin": 1,
    "hind_hip": -1,
    "hind_stifle": 1,
    "hind_hock": -1,
    "hind_fetlock": 1,
    "hind_coffin": 1,
}


def direction(alpha_deg: float) -> tuple[float, float]:
    """(x, z) unit vector of a segment at alpha degrees from straight down."""
    a = math.radians(alpha_deg)
    return math.sin(a), -math.cos(a)


def _turn(alpha: float, joint: str, theta: float) -> float:
    return alpha - FLEX_SIGN[joint] * (180.0 - theta)


def fore_alphas(base: BaseModel) -> dict[str, float]:
    """Standing directions of the forelimb pieces: scapula, humerus (both in the arm), forearm, ..."""
    j = base.joints
    scapula = 90.0 - base.segments["fore_arm"].extra["scapula_slope_deg"]
    # The scapulohumeral angle is fixed in this model (the shoulder hinge is the scapula's rotation
    # on the thorax), so the humerus turns back from the scapula by 180 - theta.
    humerus = scapula - (180.0 - j["fore_shoulder"].standing_angle_deg)
    forearm = _turn(humerus, "fore_elbow", j["fore_elbow"].standing_angle_deg)
    cannon = _turn(forearm, "fore_carpus", j["fore_carpus"].standing_angle_deg)
    pastern = _turn(cannon, "fore_fetlock", j["fore_fetlock"].standing_angle_deg)
    hoof = _turn(pastern, "fore_coffin", j["fore_coffin"].standing_angle_deg)
    return {
        "scapula": scapula,
        "arm": humerus,
        "forearm": forearm,
        "cannon": cannon,
        "pastern": pastern,
        "hoof": hoof,
    }


def hind_alphas(base: BaseModel) -> dict[str, float]:
    j = base.joints
    pelvis = 90.0 + base.trunk["pelvis_slope_deg"]  # hip joint -> tuber coxae, pointing up and forward
    thigh = pelvis - j["hind_hip"].standing_angle_deg
    gaskin = _turn(thigh, "hind_stifle", j["hind_stifle"].standing_angle_deg)
    cannon = _turn(gaskin, "hind_hock", j["hind_hock"].standing_angle_deg)
    pastern = _turn(cannon, "hind_fetlock", j["hind_fetlock"].standing_angle_deg)
    hoof = _turn(pastern, "hind_coffin", j["hind_coffin"].standing_angle_deg)
    return {"thigh": thigh, "gaskin": gaskin, "cannon": cannon, "pastern": pastern, "hoof": hoof}


def axial_alphas(base: BaseModel) -> dict[str, float]:
    neck = 90.0 + base.joints["neck"].standing_angle_deg  # elevation above the trunk's horizontal
    head = _turn(neck, "head", base.joints["head"].standing_angle_deg)
    return {"neck": neck, "head": head}
