"""Where a gait's target angles put each hoof relative to the trunk: kinematics only, no dynamics.

With the trunk held at its standing pose and every joint at its target angle, the sole of each
hoof traces a closed path over the cycle. In a steady walk a loaded hoof stays put on the ground
while the trunk moves on, so seen from the trunk its sole moves straight back, at the walking
speed, at one height, flat, and every limb's stance sweep is the same length (speed x stance time).
A gait whose fore and hind stance sweeps differ, or whose stance path bobs, makes the limbs of one
stance fight each other through the ground: the hooves slide or the horse is thrown.

`limb_paths` evaluates those paths; `StanceSummary` names what they say. The trunk-fixed view
ignores trunk pitch and heave (a few cm and degrees in a walk), so it is a diagnosis and a start
point for the dynamics, not a prediction of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.gait.model import Gait

STAND_KEY = "stand"


@dataclass(frozen=True)
class LimbPath:
    """One hoof's sole over one cycle of its own curve phase u in [0, 1) (u = 0: its touchdown)."""

    hoof: str
    phase: np.ndarray  # (N,)
    x_m: np.ndarray  # (N,) forward, world frame, trunk at its standing pose
    z_m: np.ndarray  # (N,) sole centre height
    pitch_deg: np.ndarray  # (N,) sole tilt about the lateral axis (0: flat)
    standing_z_m: float  # the sole centre's height in square standing (q = 0)


@dataclass(frozen=True)
class StanceSummary:
    """What one limb's path does over the stance window u in [0, duty)."""

    sweep_m: float  # forward extent of the sole's path over the stance
    height_range_m: float  # how much the sole rises and falls during the stance
    max_pitch_deg: float  # largest |sole tilt| over the first 80 % of the stance
    swing_clearance_m: float  # lowest sole height above its stance level in mid swing


def stand_data(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, STAND_KEY)
    if key < 0:
        raise ValueError(f"model has no {STAND_KEY!r} keyframe")
    mujoco.mj_resetDataKeyframe(model, data, key)
    return data


def limb_joint_names(hoof: str) -> tuple[str, ...]:
    """The hinges of the limb that ends in `hoof`, proximal to distal."""
    side, limb = names.HOOF_OF[hoof]
    return tuple(f"{names.limb_prefix(side, limb)}_{j}" for j in names.limb_joints(limb))


def limb_paths(
    model: mujoco.MjModel,
    angles_deg: dict[str, np.ndarray],
    phase: np.ndarray,
    hoof: str,
    data: mujoco.MjData | None = None,
) -> LimbPath:
    """The sole path of `hoof` for joint angles `angles_deg[joint]` (N,) at curve phases `phase`.

    `data`: a `stand_data(model)` to reuse across calls (a fit evaluates paths hundreds of times);
    only this limb's joints are moved, and they are set from scratch on every call."""
    data = stand_data(model) if data is None else data
    joints = limb_joint_names(hoof)
    qadr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in joints]
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{names.hoof_body(hoof)}_sole")
    data.qpos[qadr] = 0.0
    mujoco.mj_kinematics(model, data)
    z_stand = float(data.geom_xpos[geom][2])
    n = phase.shape[0]
    x, z, pitch = np.empty(n), np.empty(n), np.empty(n)
    q = np.deg2rad(np.stack([angles_deg[j] for j in joints], axis=1))
    for i in range(n):
        data.qpos[qadr] = q[i]
        mujoco.mj_kinematics(model, data)
        x[i], _, z[i] = data.geom_xpos[geom]
        r = data.geom_xmat[geom]
        pitch[i] = np.degrees(np.arctan2(r[6], r[0]))  # R[2,0], R[0,0]: the sole's forward axis
    return LimbPath(hoof, phase, x, z, pitch, z_stand)


def gait_limb_path(model: mujoco.MjModel, gait: Gait, hoof: str, samples: int = 100) -> LimbPath:
    """`limb_paths` for the gait's own curves of the limb of `hoof`."""
    phase = np.arange(samples) / samples
    angles = {j: gait.curve(names.channel_of_joint(j)).evaluate_deg(phase) for j in limb_joint_names(hoof)}
    return limb_paths(model, angles, phase, hoof)


def stance_summary(path: LimbPath, duty: float) -> StanceSummary:
    stance = path.phase < duty
    early = path.phase < 0.8 * duty
    swing_mid = (path.phase > duty + 0.1) & (path.phase < 0.9)
    level = float(np.median(path.z_m[stance]))
    return StanceSummary(
        sweep_m=float(np.ptp(path.x_m[stance])),
        height_range_m=float(np.ptp(path.z_m[stance])),
        max_pitch_deg=float(np.max(np.abs(path.pitch_deg[early]))),
        swing_clearance_m=float(np.min(path.z_m[swing_mid]) - level) if swing_mid.any() else float("nan"),
    )
