"""The MuJoCo model: names contract, sensor order, muscles, keyframe, options, geometry at standing."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from equigait.anatomy import build_spec, load_base_model, load_growth, names
from equigait.physics.model import C_KP, STAND_KEY, ZETA_S, build_mjcf, build_model, default_gains, set_gains

GROWTH = load_growth()
BASE = load_base_model()
SPEC = build_spec(300, growth=GROWTH, base=BASE)
MODEL = build_model(SPEC)


def _name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, obj, i)


def test_bodies_joints_actuators_follow_the_names_contract() -> None:
    m = MODEL
    assert tuple(_name(m, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(1, m.nbody)) == names.body_names()
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert tuple(_name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(1, m.njnt)) == names.joint_names()
    assert tuple(_name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)) == names.joint_names()
    assert np.all(m.actuator_trnid[:, 0] == np.arange(1, m.njnt))
    assert np.all(m.jnt_type[1:] == mujoco.mjtJoint.mjJNT_HINGE)
    assert np.all(m.jnt_limited[1:])


def test_sensors_in_contract_order() -> None:
    joints = names.joint_names()
    expected = (
        [names.pos_sensor(j) for j in joints]
        + [names.vel_sensor(j) for j in joints]
        + [names.force_sensor(j) for j in joints]
        + [names.touch_sensor(h) for h in names.HOOVES]
        + [names.TRUNK_POS_SENSOR, names.TRUNK_QUAT_SENSOR, names.TRUNK_VEL_SENSOR]
        + [names.hoof_contact_sensor(h) for h in names.HOOVES]
        + [
            f(h)
            for h in names.HOOVES
            for f in (names.hoof_pos_sensor, names.hoof_linvel_sensor, names.hoof_angvel_sensor)
        ]
    )
    m = MODEL
    assert [_name(m, mujoco.mjtObj.mjOBJ_SENSOR, i) for i in range(m.nsensor)] == expected
    types = mujoco.mjtSensor
    trunk = slice(3 * len(joints) + 4, 3 * len(joints) + 7)
    assert m.sensor_type[trunk].tolist() == [
        types.mjSENS_FRAMEPOS,
        types.mjSENS_FRAMEQUAT,
        types.mjSENS_FRAMELINVEL,
    ]
    assert np.all(m.sensor_reftype[trunk] == mujoco.mjtObj.mjOBJ_UNKNOWN)  # world frame
    hooves = len(names.HOOVES)
    assert m.sensor_type[trunk.stop : trunk.stop + hooves].tolist() == [types.mjSENS_CONTACT] * hooves
    assert (
        m.sensor_type[trunk.stop + hooves :].tolist()
        == [
            types.mjSENS_FRAMEPOS,
            types.mjSENS_FRAMELINVEL,
            types.mjSENS_FRAMEANGVEL,
        ]
        * hooves
    )
    # joints (pos, vel, force), touch, trunk pos/quat/linvel; per hoof contact force + point, and
    # the hoof frame's position, linear and angular velocity
    assert m.nsensordata == 3 * len(joints) + 4 + 3 + 4 + 3 + hooves * 6 + hooves * 9


def test_options_and_keyframe() -> None:
    m = MODEL
    assert m.opt.timestep == 0.002
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    assert m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert np.allclose(m.opt.gravity, [0, 0, -9.81])
    key = m.key(STAND_KEY)
    assert key.qpos[2] == pytest.approx(SPEC.hip_height_m)
    assert np.all(key.qpos[7:] == 0) and np.all(key.ctrl == 0)
    assert build_model(SPEC, timestep=0.001).opt.timestep == 0.001


def test_standing_geometry_in_the_model() -> None:
    m = MODEL
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(STAND_KEY).id)
    mujoco.mj_forward(m, d)
    assert float(d.sensordata[m.sensor(names.TRUNK_POS_SENSOR).adr[0] + 2]) == pytest.approx(
        SPEC.hip_height_m
    )
    hip = d.xanchor[m.joint("left_hind_hip").id]
    assert hip[2] == pytest.approx(SPEC.hip_height_m)
    assert d.xanchor[m.joint("left_fore_shoulder").id][1] == pytest.approx(SPEC.stance_half_width_m)
    assert d.xanchor[m.joint("right_fore_shoulder").id][1] == pytest.approx(-SPEC.stance_half_width_m)
    for hoof in names.HOOVES:
        g = m.geom(f"{names.hoof_body(hoof)}_sole")
        bottom = d.geom_xpos[g.id][2] - m.geom_size[g.id][2]
        assert bottom == pytest.approx(0.0, abs=1e-9)
    # Zig-zag limbs: femur forward, gaskin back, cannons vertical, pasterns forward.
    x = {b: d.xpos[m.body(b).id][0] for b in ("left_hind_thigh", "left_hind_gaskin", "left_hind_cannon")}
    assert x["left_hind_gaskin"] > x["left_hind_thigh"] > x["left_hind_cannon"]
    assert d.xpos[m.body("left_fore_hoof").id][0] > d.xpos[m.body("left_fore_pastern").id][0]
    assert d.xpos[m.body("left_fore_pastern").id][0] == pytest.approx(
        d.xpos[m.body("left_fore_cannon").id][0]
    )
    # Total mass in MuJoCo is the spec's mass: no mass from the drawn geoms.
    assert m.body_subtreemass[0] == pytest.approx(SPEC.mass_kg, rel=1e-9)


def test_only_hoof_soles_touch_the_ground() -> None:
    m = MODEL
    colliding = {
        _name(m, mujoco.mjtObj.mjOBJ_GEOM, i)
        for i in range(m.ngeom)
        if m.geom_contype[i] or m.geom_conaffinity[i]
    }
    assert colliding == {"floor", *(f"{names.hoof_body(h)}_sole" for h in names.HOOVES)}
    sole = m.geom("left_fore_hoof_sole")
    assert sole.type == mujoco.mjtGeom.mjGEOM_BOX


def test_flexion_signs() -> None:
    """q > 0 flexes: shoulder/hip protract (hoof forward), carpus/fetlock swing the hoof back."""
    m = MODEL
    d = mujoco.MjData(m)

    def hoof_x(joint: str, q: float) -> float:
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qpos[m.joint(joint).qposadr[0]] = q
        mujoco.mj_kinematics(m, d)
        return float(d.xpos[m.body(names.hoof_body(names.hoof_of_joint(joint) or "LF")).id][0])

    for joint, forward in [
        ("left_fore_shoulder", True),
        ("left_fore_elbow", True),
        ("left_fore_carpus", False),
        ("left_fore_fetlock", False),
        ("right_hind_hip", True),
        ("right_hind_stifle", False),
        ("right_hind_hock", True),
        ("right_hind_fetlock", False),
    ]:
        moved = hoof_x(joint, 0.2) - hoof_x(joint, 0.0)
        assert (moved > 0) == forward, joint
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_kinematics(m, d)
    head_z = d.xpos[m.body("head").id][2]
    d.qpos[m.joint("neck").qposadr[0]] = 0.2
    mujoco.mj_kinematics(m, d)
    assert d.xpos[m.body("head").id][2] < head_z  # neck q > 0 lowers the head


def test_default_gain_formula_scales_with_size() -> None:
    young, adult = build_spec(14, growth=GROWTH, base=BASE), build_spec(5000, growth=GROWTH, base=BASE)
    for spec in (young, adult):
        kp, kv = default_gains(spec)
        mgh = spec.mass_kg * 9.81 * spec.hip_height_m
        expect = [C_KP[names.channel_of_joint(j)] * mgh for j in names.joint_names()]
        assert np.allclose(kp, expect) and np.allclose(kv, ZETA_S * kp)
    kp_adult = default_gains(adult)[0]
    assert kp_adult.min() > 1000 and kp_adult.max() < 12000  # 2-2.8 x of 500-4000 N m/rad (walking-notes)
    assert np.all(default_gains(young)[0] < 0.1 * kp_adult)


def test_muscle_torque_is_exactly_the_spring_damper() -> None:
    rng = np.random.default_rng(7)
    m = build_model(SPEC)
    d = mujoco.MjData(m)
    kp = rng.uniform(500, 5000, m.nu)
    kv = rng.uniform(10, 300, m.nu)
    for gains in (default_gains(SPEC), (kp, kv)):
        set_gains(m, *gains)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qpos[7:] = rng.uniform(-0.3, 0.3, m.nu)
        d.qvel[6:] = rng.uniform(-2, 2, m.nu)
        d.ctrl[:] = rng.uniform(-0.5, 0.5, m.nu)
        mujoco.mj_forward(m, d)
        expected = -gains[0] * (d.qpos[7:] - d.ctrl) - gains[1] * d.qvel[6:]
        assert np.allclose(d.actuator_force, expected, rtol=1e-12, atol=1e-9)
        force_adr = m.sensor(names.force_sensor(names.joint_names()[0])).adr[0]
        assert np.allclose(d.sensordata[force_adr : force_adr + m.nu], expected, rtol=1e-12, atol=1e-9)
    assert np.all(m.actuator_ctrllimited == 0) and np.all(m.actuator_forcelimited == 0)


def test_gains_given_at_build_time_and_mjcf_text() -> None:
    kp = np.full(len(names.joint_names()), 1234.0)
    text = build_mjcf(SPEC, kp=kp, kv=0.1 * kp)
    assert 'name="stand"' in text and "implicitfast" in text
    m = mujoco.MjModel.from_xml_string(text)
    assert np.allclose(m.actuator_gainprm[:, 0], 1234.0)
    assert np.allclose(m.actuator_biasprm[:, 2], -123.4)
    with pytest.raises(ValueError):
        build_mjcf(SPEC, kp=-kp)
