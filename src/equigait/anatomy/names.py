"""Stable names of bodies, joints, actuators and sensors: the same at every age.

Exports (glTF, BVH, CSV), gaits and metrics all key on these names, so they are part of the
public interface. Joint q = 0 is the square-standing pose; q > 0 means flexion (protraction for
shoulder and hip, lowering for neck and head).
"""

from __future__ import annotations

from typing import Final

SIDES: Final = ("left", "right")
LIMBS: Final = ("fore", "hind")

# Segment (body) names below the trunk for each limb, proximal to distal.
FORE_SEGMENTS: Final = ("arm", "forearm", "cannon", "pastern", "hoof")
HIND_SEGMENTS: Final = ("thigh", "gaskin", "cannon", "pastern", "hoof")
# The joint at the proximal end of each segment above.
FORE_JOINTS: Final = ("shoulder", "elbow", "carpus", "fetlock", "coffin")
HIND_JOINTS: Final = ("hip", "stifle", "hock", "fetlock", "coffin")

AXIAL_SEGMENTS: Final = ("neck", "head")
AXIAL_JOINTS: Final = ("neck", "head")

# Hoof labels used by metrics and exports, in the order duty factors are reported.
HOOVES: Final = ("LF", "RF", "LH", "RH")
HOOF_OF: Final = {
    "LF": ("left", "fore"),
    "RF": ("right", "fore"),
    "LH": ("left", "hind"),
    "RH": ("right", "hind"),
}


def limb_prefix(side: str, limb: str) -> str:
    return f"{side}_{limb}"


def limb_segments(limb: str) -> tuple[str, ...]:
    return FORE_SEGMENTS if limb == "fore" else HIND_SEGMENTS


def limb_joints(limb: str) -> tuple[str, ...]:
    return FORE_JOINTS if limb == "fore" else HIND_JOINTS


def body_names() -> tuple[str, ...]:
    """Every body, parents before children: trunk, neck, head, then each limb proximal to distal."""
    names = ["trunk", *AXIAL_SEGMENTS]
    for limb in LIMBS:
        for side in SIDES:
            names += [f"{limb_prefix(side, limb)}_{seg}" for seg in limb_segments(limb)]
    return tuple(names)


def joint_names() -> tuple[str, ...]:
    """Every actuated hinge, in actuator order: neck, head, then LF, RF, LH, RH limbs proximal to distal."""
    names = list(AXIAL_JOINTS)
    for limb in LIMBS:
        for side in SIDES:
            names += [f"{limb_prefix(side, limb)}_{j}" for j in limb_joints(limb)]
    return tuple(names)


def gait_channels() -> tuple[str, ...]:
    """Joint curves a gait defines: one fore and one hind limb, plus neck and head.

    The contralateral limb plays the same curve shifted by its limb phase.
    """
    return (
        *AXIAL_JOINTS,
        *(f"fore_{j}" for j in FORE_JOINTS),
        *(f"hind_{j}" for j in HIND_JOINTS),
    )


def channel_of_joint(joint: str) -> str:
    """`left_fore_elbow` -> `fore_elbow`; `neck` -> `neck`."""
    if joint in AXIAL_JOINTS:
        return joint
    side, limb, name = joint.split("_", 2)
    return f"{limb}_{name}"


def hoof_of_joint(joint: str) -> str | None:
    """`left_fore_elbow` -> `LF`; axial joints -> None."""
    if joint in AXIAL_JOINTS:
        return None
    side, limb, _ = joint.split("_", 2)
    return f"{side[0].upper()}{limb[0].upper()}"


def hoof_body(hoof: str) -> str:
    side, limb = HOOF_OF[hoof]
    return f"{limb_prefix(side, limb)}_hoof"


def touch_sensor(hoof: str) -> str:
    return f"touch_{hoof}"


def force_sensor(joint: str) -> str:
    return f"force_{joint}"


def vel_sensor(joint: str) -> str:
    return f"vel_{joint}"


def pos_sensor(joint: str) -> str:
    return f"pos_{joint}"


def hoof_contact_sensor(hoof: str) -> str:
    """Net ground contact of a hoof's sole: world-frame force and force-weighted contact point."""
    return f"contact_{hoof}"


def hoof_pos_sensor(hoof: str) -> str:
    return f"hoof_pos_{hoof}"


def hoof_linvel_sensor(hoof: str) -> str:
    return f"hoof_linvel_{hoof}"


def hoof_angvel_sensor(hoof: str) -> str:
    return f"hoof_angvel_{hoof}"


TRUNK_POS_SENSOR: Final = "trunk_pos"
TRUNK_QUAT_SENSOR: Final = "trunk_quat"
TRUNK_VEL_SENSOR: Final = "trunk_linvel"
