"""A small capsule horse with the project's body and joint names, and a recorded walk of it.

Stands in for `equigait.physics.model.build_model` in the export tests: the same structure (trunk on
a free joint, neck, head, four five-segment legs on lateral hinges, Z up, +X forward), plus a few
things a generic exporter must cope with (a rotated body frame, a box hoof, an ellipsoid head).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.export import Motion, motion_from_qpos

FORE_LENGTHS = (0.30, 0.34, 0.24, 0.10, 0.07)
HIND_LENGTHS = (0.32, 0.32, 0.24, 0.10, 0.07)
TRUNK_HALF = 0.55
TRUNK_Z = 1.16
PERIOD_S = 1.1  # the test walks' gait period
SPEED = 1.4  # the scripted walks' forward speed, m/s


def _leg(side: str, limb: str) -> str:
    lengths = FORE_LENGTHS if limb == "fore" else HIND_LENGTHS
    x = TRUNK_HALF if limb == "fore" else -TRUNK_HALF
    y = 0.18 if side == "left" else -0.18
    prefix = names.limb_prefix(side, limb)
    xml, close = "", ""
    pos = f"{x} {y} -0.1"
    for seg, joint, length in zip(names.limb_segments(limb), names.limb_joints(limb), lengths, strict=True):
        if seg == "hoof":
            geom = (
                f'<geom type="box" size="0.05 0.05 {length / 2}" pos="0 0 {-length / 2}" rgba=".1 .1 .1 1"/>'
            )
        else:
            geom = f'<geom type="capsule" fromto="0 0 0 0 0 {-length}" size="0.045"/>'
        xml += (
            f'<body name="{prefix}_{seg}" pos="{pos}">'
            f'<joint name="{prefix}_{joint}" type="hinge" axis="0 1 0" range="-80 80"/>{geom}'
        )
        close += "</body>"
        pos = f"0 0 {-length}"
    return xml + close


def fixture_xml() -> str:
    legs = "".join(_leg(s, limb) for limb in names.LIMBS for s in names.SIDES)
    # The neck frame is pitched up 45 degrees so exporters meet a body whose rest rotation is not identity.
    neck_quat = f"{math.cos(math.pi / 8)} 0 {-math.sin(math.pi / 8)} 0"
    actuators = "".join(
        f'<position name="act_{j}" joint="{j}" kp="3000" kv="150"/>' for j in names.joint_names()
    )
    return f"""
<mujoco model="fixture_horse">
  <option timestep="0.002" integrator="implicitfast"/>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="20 20 0.1" rgba=".7 .75 .7 1"/>
    <body name="trunk" pos="0 0 {TRUNK_Z}">
      <freejoint name="root"/>
      <geom type="capsule" fromto="{-TRUNK_HALF} 0 0 {TRUNK_HALF} 0 0" size="0.25" mass="300"/>
      <body name="neck" pos="{TRUNK_HALF + 0.1} 0 0.05" quat="{neck_quat}">
        <joint name="neck" type="hinge" axis="0 1 0" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.55 0 0" size="0.1"/>
        <body name="head" pos="0.6 0 0">
          <joint name="head" type="hinge" axis="0 1 0" range="-60 60"/>
          <geom type="ellipsoid" size="0.25 0.1 0.1" pos="0.15 0 -0.1" euler="0 60 0"/>
        </body>
      </body>
      {legs}
    </body>
  </worldbody>
  <actuator>{actuators}</actuator>
</mujoco>"""


def fixture_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(fixture_xml())


def walk_targets(model: mujoco.MjModel, t: np.ndarray, period_s: float) -> np.ndarray:
    """Joint targets (T, nu): each limb swings with the walk's limb phase, shoulders/hips most."""
    phases = {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75}
    amp = {"shoulder": 0.35, "hip": 0.35, "elbow": 0.3, "stifle": 0.25, "carpus": 0.4, "hock": 0.3}
    ctrl = np.zeros((t.size, model.nu))
    for a, joint in enumerate(names.joint_names()):
        hoof = names.hoof_of_joint(joint)
        phase = 0.0 if hoof is None else phases[hoof]
        key = joint.split("_")[-1]
        ctrl[:, a] = amp.get(key, 0.15) * np.sin(2 * np.pi * (t / period_s - phase))
    return ctrl


def record_walk(
    model: mujoco.MjModel, period_s: float = 1.0, cycles: float = 2.0, every: int = 5, scale: float = 0.3
) -> tuple[np.ndarray, np.ndarray]:
    """Really simulate the fixture (mj_step) driven by walk targets; qpos recorded every `every` steps."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    steps = round(cycles * period_s / model.opt.timestep)
    t = np.arange(steps) * model.opt.timestep
    ctrl = scale * walk_targets(model, t, period_s)
    times, rows = [], []
    for k in range(steps):
        data.ctrl[:] = ctrl[k]
        if k % every == 0:
            times.append(data.time)
            rows.append(data.qpos.copy())
        mujoco.mj_step(model, data)
    return np.array(times), np.array(rows)


def kinematic_walk(
    model: mujoco.MjModel, period_s: float = 1.2, cycles: float = 2.0, speed: float = 1.3, dt: float = 0.01
) -> tuple[np.ndarray, np.ndarray]:
    """A scripted (not simulated) walk: trunk advancing at `speed` with a bob, joints on walk targets."""
    t = np.arange(0.0, cycles * period_s + 1e-9, dt)
    qpos = np.tile(model.qpos0, (t.size, 1))
    qpos[:, 0] = speed * t
    qpos[:, 2] += 0.02 * np.sin(4 * np.pi * t / period_s)
    pitch = 0.03 * np.sin(2 * np.pi * t / period_s)
    qpos[:, 3], qpos[:, 5] = np.cos(pitch / 2), np.sin(pitch / 2)
    qpos[:, 7:] = walk_targets(model, t, period_s)
    return t, qpos


def scripted_motion(model: mujoco.MjModel, horse_id: str = "horse") -> Motion:
    t, q = kinematic_walk(model, period_s=PERIOD_S, cycles=2.0, speed=SPEED)
    return motion_from_qpos(model, t, q, PERIOD_S, metadata={"horse_id": horse_id, "age_days": 1460})
