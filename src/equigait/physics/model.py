"""HorseSpec -> MJCF text / mujoco.MjModel.

The model: trunk on a free joint ("root"), neck and head, four legs of capsule bones on sagittal
hinges (names from anatomy.names), a box sole under each coffin joint as the only geometry that
touches the ground plane, one `position` actuator per hinge (the spring-damper muscle: torque
exactly -kp (q - ctrl) - kv qdot, no force or control clamping), a keyframe `stand` and the
sensors of the names contract in this order: pos_*, vel_*, force_*, touch_LF/RF/LH/RH, trunk_pos,
trunk_quat, trunk_linvel (world frame; of the trunk body frame, so trunk_pos = qpos[0:3]), then per
hoof contact_<hoof> (world-frame ground reaction force on the sole and the force-weighted contact
point, 6 values) and hoof_pos/hoof_linvel/hoof_angvel_<hoof> (the hoof body frame, world frame), from
which the contact point's own sliding speed is computed.

Default gains (`default_gains`): kp_j = c_j * m * g * h_hip with the per-joint factors C_KP below
(adult 538 kg, h 1.34 m: m g h = 7.1 kN m, so kp 1.4-5.7 kN m/rad, the 2-2.8 x of 500-4000 N m/rad
that walked in walking-notes), kv_j = ZETA_S * kp_j. m g h scales gains like the torques that
gravity puts on the joints (mass x length), as the yearling test of walking-notes did.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from types import MappingProxyType

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.anatomy.spec import HorseSpec, SegmentSpec
from equigait.physics.sim_config import CONES, DEFAULT_CONE, DEFAULT_FRICTION, floor_impratio

STAND_KEY = "stand"
ROOT_JOINT = "root"
FLOOR_GEOM = "floor"
GRAVITY = 9.81

# kp_j / (m g h_hip) per gait channel (dimensionless). Chosen so every age holds its standing
# angles within a few degrees under its own weight (tests/physics/test_model_stand.py).
C_KP: Mapping[str, float] = MappingProxyType(
    {
        "neck": 0.8,
        "head": 0.3,
        "fore_shoulder": 0.6,
        "fore_elbow": 0.6,
        "fore_carpus": 0.5,
        "fore_fetlock": 0.5,
        "fore_coffin": 0.3,
        "hind_hip": 0.6,
        "hind_stifle": 0.6,
        "hind_hock": 0.6,
        "hind_fetlock": 0.5,
        "hind_coffin": 0.3,
    }
)
ZETA_S = 0.05  # kv / kp in seconds (mujoco-notes used kv = 0.05 kp)
# Numerical armature: implicitfast integrates the damper implicitly but the spring explicitly, and
# a hoof's own inertia (~0.003 kg m^2 about the coffin) gives a spring frequency near the 2 ms
# stability limit: the distal joints chatter and the standing horse creeps over the ground. Each
# hinge gets armature = kp_default / OMEGA_ARMATURE^2, capping its natural frequency at the
# default gains to 300 rad/s (omega dt = 0.6; still < 2 at 3x the default gains). It is inertia
# only: the muscle torque stays exactly -kp (q - ctrl) - kv qdot.
OMEGA_ARMATURE = 300.0

_BONE_RGBA = "0.55 0.40 0.28 1"
_HOOF_RGBA = "0.15 0.15 0.15 1"


def sole_geom(hoof: str) -> str:
    """Name of the colliding sole box of hoof `LF` etc."""
    return f"{names.hoof_body(hoof)}_sole"


def touch_site(hoof: str) -> str:
    return f"{names.hoof_body(hoof)}_touch"


def default_gains(spec: HorseSpec) -> tuple[np.ndarray, np.ndarray]:
    """(kp, kv) in anatomy.names.joint_names() order: kp_j = C_KP[j] m g h_hip, kv = ZETA_S kp."""
    mgh = spec.mass_kg * GRAVITY * spec.hip_height_m
    kp = np.array([C_KP[names.channel_of_joint(j)] for j in names.joint_names()], dtype=np.float64) * mgh
    return kp, ZETA_S * kp


def set_gains(model: mujoco.MjModel, kp: np.ndarray, kv: np.ndarray) -> None:
    """Set every muscle's spring (kp) and damper (kv) in place, actuators in joint_names() order."""
    kp_a, kv_a = _gain_arrays(kp, kv, model.nu)
    model.actuator_gainprm[:, 0] = kp_a
    model.actuator_biasprm[:, 0] = 0.0
    model.actuator_biasprm[:, 1] = -kp_a
    model.actuator_biasprm[:, 2] = -kv_a


def set_ground_friction(model: mujoco.MjModel, mu: float) -> None:
    """Sliding friction of the floor and of every hoof sole (MuJoCo uses the larger of a pair's).
    On the pyramidal cone impratio is rescaled from the floor's old friction to `mu` by
    sim_config.floor_impratio, so the floor's softness stays as it was (a factor of exactly 1 at
    the same friction)."""
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    if model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL and floor >= 0:
        old = float(model.geom_friction[floor, 0])
        if old != mu:
            model.opt.impratio *= floor_impratio(mu, "pyramidal") / floor_impratio(old, "pyramidal")
    ids = [floor] + [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{names.hoof_body(h)}_sole") for h in names.HOOVES
    ]
    for i in ids:
        if i >= 0:
            model.geom_friction[i, 0] = mu


def build_model(
    spec: HorseSpec,
    *,
    kp: np.ndarray | None = None,
    kv: np.ndarray | None = None,
    timestep: float = 0.002,
    friction: float = DEFAULT_FRICTION,
    cone: str = DEFAULT_CONE,
) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(
        build_mjcf(spec, kp=kp, kv=kv, timestep=timestep, friction=friction, cone=cone)
    )


def build_mjcf(
    spec: HorseSpec,
    *,
    kp: np.ndarray | None = None,
    kv: np.ndarray | None = None,
    timestep: float = 0.002,
    friction: float = DEFAULT_FRICTION,
    cone: str = DEFAULT_CONE,
) -> str:
    """MJCF text of the horse; kp/kv default to default_gains(spec); `friction` is the hoof-floor
    sliding friction (floor and soles) and `cone` MuJoCo's friction cone, pyramidal or elliptic
    (physics/sim_config.py says why each default)."""
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be > 0 s, got {timestep}")
    if not (math.isfinite(friction) and friction > 0):
        raise ValueError(f"friction must be > 0, got {friction}")
    if cone not in CONES:
        raise ValueError(f"cone must be pyramidal or elliptic, got {cone!r}")
    dkp, dkv = default_gains(spec)
    kp_a, kv_a = _gain_arrays(dkp if kp is None else kp, dkv if kv is None else kv, len(names.joint_names()))
    armature = dict(zip(names.joint_names(), dkp / OMEGA_ARMATURE**2, strict=True))

    root = ET.Element("mujoco", model=f"equigait_horse_{spec.age_days:g}d")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    option = ET.SubElement(
        root,
        "option",
        timestep=_f(timestep),
        integrator="implicitfast",
        solver="Newton",
        cone=cone,
        gravity=f"0 0 {-GRAVITY}",
    )
    if (impratio := floor_impratio(friction, cone)) != 1.0:  # the floor's softness kept (sim_config.py)
        option.set("impratio", repr(impratio))
    ET.SubElement(
        root, "statistic", center=f"0.5 0 {_f(spec.hip_height_m * 0.7)}", extent=_f(2.5 * spec.hip_height_m)
    )
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", rgba=_BONE_RGBA)
    asset = ET.SubElement(root, "asset")
    ET.SubElement(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        rgb1=".3 .35 .3",
        rgb2=".25 .3 .25",
        width="256",
        height="256",
    )
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="8 8", reflectance="0.05")

    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", name="sun", pos="0 0 6", dir="0 0 -1", directional="true")
    ET.SubElement(
        world, "geom", name=FLOOR_GEOM, type="plane", size="0 0 0.05", material="grid", contype="1", conaffinity="1",
        friction=f"{_f(friction)} 0.005 0.0001", rgba="1 1 1 1",
    )  # fmt: skip
    bodies: dict[str, ET.Element] = {"world": world}
    joint_of_child = {j.child: j for j in spec.joints}
    for seg in spec.segments:
        body = ET.SubElement(bodies[seg.parent], "body", name=seg.name, pos=_v(seg.pos_m))
        bodies[seg.name] = body
        if seg.name == "trunk":
            ET.SubElement(body, "freejoint", name=ROOT_JOINT)
        else:
            j = joint_of_child[seg.name]
            lo, hi = (math.radians(a) for a in j.range_deg)
            ET.SubElement(
                body, "joint", name=j.name, type="hinge", axis=_v(j.axis), range=f"{_f(lo)} {_f(hi)}",
                armature=_f(armature[j.name]),
            )  # fmt: skip
        _inertial(body, seg)
        for i, cap in enumerate(seg.capsules):
            ET.SubElement(
                body, "geom", name=f"{seg.name}_bone{i}", type="capsule", size=_f(cap.radius_m),
                fromto=f"{_v(cap.start_m)} {_v(cap.end_m)}", mass="0",
            )  # fmt: skip
        if seg.sole is not None:
            hoof = _hoof_label(seg.name)
            ET.SubElement(
                body, "geom", name=sole_geom(hoof), type="box", pos=_v(seg.sole.center_m),
                size=_v(seg.sole.half_size_m), contype="2", conaffinity="1", condim="3", mass="0", rgba=_HOOF_RGBA,
                friction=f"{_f(friction)} 0.005 0.0001",
            )  # fmt: skip
            hx, hy, hz = seg.sole.half_size_m
            cx, cy, cz = seg.sole.center_m
            # The touch site encloses the sole and the contact points just below it.
            ET.SubElement(
                body, "site", name=touch_site(hoof), type="box", pos=_v((cx, cy, cz - hz)),
                size=_v((hx * 1.2, hy * 1.2, hz * 2.0)), rgba="0 0 0 0",
            )  # fmt: skip

    act = ET.SubElement(root, "actuator")
    for i, joint in enumerate(names.joint_names()):
        ET.SubElement(act, "position", name=joint, joint=joint, kp=_f(kp_a[i]), kv=_f(kv_a[i]))

    sens = ET.SubElement(root, "sensor")
    for joint in names.joint_names():
        ET.SubElement(sens, "jointpos", name=names.pos_sensor(joint), joint=joint)
    for joint in names.joint_names():
        ET.SubElement(sens, "jointvel", name=names.vel_sensor(joint), joint=joint)
    for joint in names.joint_names():
        ET.SubElement(sens, "actuatorfrc", name=names.force_sensor(joint), actuator=joint)
    for hoof in names.HOOVES:
        ET.SubElement(sens, "touch", name=names.touch_sensor(hoof), site=touch_site(hoof))
    ET.SubElement(sens, "framepos", name=names.TRUNK_POS_SENSOR, objtype="xbody", objname="trunk")
    ET.SubElement(sens, "framequat", name=names.TRUNK_QUAT_SENSOR, objtype="xbody", objname="trunk")
    ET.SubElement(sens, "framelinvel", name=names.TRUNK_VEL_SENSOR, objtype="xbody", objname="trunk")
    for hoof in names.HOOVES:
        # Ground reaction on the sole (geom2 = sole: the force the floor exerts on the hoof), summed
        # over its contacts, world frame, at the force-weighted centroid of the contact points.
        ET.SubElement(
            sens, "contact", name=names.hoof_contact_sensor(hoof), geom2=sole_geom(hoof),
            data="force pos", reduce="netforce", num="1",
        )  # fmt: skip
    for hoof in names.HOOVES:
        hb = names.hoof_body(hoof)
        ET.SubElement(sens, "framepos", name=names.hoof_pos_sensor(hoof), objtype="xbody", objname=hb)
        ET.SubElement(sens, "framelinvel", name=names.hoof_linvel_sensor(hoof), objtype="xbody", objname=hb)
        ET.SubElement(sens, "frameangvel", name=names.hoof_angvel_sensor(hoof), objtype="xbody", objname=hb)

    key = ET.SubElement(root, "keyframe")
    n = len(names.joint_names())
    qpos = [0.0, 0.0, spec.trunk_height_m, 1.0, 0.0, 0.0, 0.0] + [0.0] * n
    ET.SubElement(key, "key", name=STAND_KEY, qpos=" ".join(_f(x) for x in qpos), ctrl=" ".join(["0"] * n))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _inertial(body: ET.Element, seg: SegmentSpec) -> None:
    ET.SubElement(
        body, "inertial", pos=_v(seg.com_m), mass=_f(seg.mass_kg), diaginertia=_v(seg.inertia_kgm2),
        quat=" ".join(_f(q) for q in seg.inertia_quat),
    )  # fmt: skip


def _hoof_label(body: str) -> str:
    for hoof in names.HOOVES:
        if names.hoof_body(hoof) == body:
            return hoof
    raise ValueError(f"{body} is not a hoof body")


def _gain_arrays(kp: np.ndarray, kv: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    kp_a = np.broadcast_to(np.asarray(kp, dtype=np.float64), (n,))
    kv_a = np.broadcast_to(np.asarray(kv, dtype=np.float64), (n,))
    if not (
        np.all(np.isfinite(kp_a)) and np.all(kp_a >= 0) and np.all(np.isfinite(kv_a)) and np.all(kv_a >= 0)
    ):
        raise ValueError("kp and kv must be finite and >= 0")
    return kp_a, kv_a


def _f(x: float) -> str:
    return repr(float(x))


def _v(v: tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)
