"""Numerical margin of the spring-damper muscles at a timestep.

For a joint with spring k and effective inertia I (the joint-space inertia matrix's diagonal at the
stand pose, `mj_fullM`, which includes the joint's armature), omega = sqrt(k / I). implicitfast
integrates the damper implicitly but the spring explicitly, so omega * dt must stay well under 2;
under 1 leaves margin (walking-notes.md). The light distal joints (coffin, fetlock) reach it first.
"""

from __future__ import annotations

import mujoco
import numpy as np

from equigait.anatomy import HorseSpec, names
from equigait.physics.model import build_model

STAND_KEY = "stand"


def joint_inertia(model: mujoco.MjModel) -> np.ndarray:
    """(nj,) diagonal joint-space inertia (kg m^2, armature included) at the stand pose, joint_names() order."""
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, STAND_KEY)
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    dof = np.array([model.joint(j).dofadr[0] for j in names.joint_names()])
    return full[dof, dof].copy()


def max_k_multiplier(model: mujoco.MjModel, kp: np.ndarray, timestep: float, bound: float = 1.0) -> float:
    """The largest uniform multiplier s of the springs kp (joint_names() order) that keeps every
    joint's omega * dt <= bound: omega * dt grows as sqrt(s), so s <= (bound / omega_dt(kp))^2."""
    w = omega_dt(model, kp, timestep)
    live = w > 0
    return float(np.min((bound / w[live]) ** 2)) if live.any() else float("inf")


def spring_limit(spec: HorseSpec, kp: np.ndarray, timestep: float) -> float:
    """`max_k_multiplier` of the horse's own model: how far a uniform double may stiffen kp."""
    return max_k_multiplier(build_model(spec), kp, timestep)


def omega_dt(model: mujoco.MjModel, kp: np.ndarray, timestep: float) -> np.ndarray:
    """(nj,) omega * dt of every joint's spring at gains kp (joint_names() order)."""
    return np.sqrt(np.asarray(kp, dtype=np.float64) / joint_inertia(model)) * timestep
