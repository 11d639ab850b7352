"""A floor of another friction is the same floor with another grip (physics/sim_config.py): real MuJoCo.

Coulomb friction does not change how deep a body at rest sinks: its weight is held by the normal
force whatever mu is. MuJoCo's pyramidal cone softens the contact as mu grows (the edge rows'
regulariser is 2 mu^2 (1 + mu^2) w (1 - d)/d / impratio); the project's `floor_impratio` undoes that
factor, so the standing sink is the default floor's at any friction, and the grip is still mu.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from equigait.anatomy import build_spec
from equigait.physics.model import build_model, set_ground_friction
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import DEFAULT_FRICTION, SimConfig, floor_impratio

AGE = 10000.0


def _sink_mm(model: mujoco.MjModel) -> float:
    """The deepest sole penetration after 1 s held in the stand pose (targets q = 0)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "stand"))
    d.ctrl[:] = 0.0
    for _ in range(round(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, d)
    return -1000.0 * min(d.contact[i].dist for i in range(d.ncon))


@pytest.fixture(scope="module")
def spec():  # type: ignore[no-untyped-def]
    return build_spec(AGE)


def test_floor_impratio_is_one_at_the_default_and_on_the_ellipse() -> None:
    assert floor_impratio(DEFAULT_FRICTION, "pyramidal") == 1.0  # exactly: default runs are unchanged
    assert floor_impratio(1.2, "elliptic") == floor_impratio(0.6, "elliptic") == 1.0
    assert floor_impratio(1.2, "pyramidal") == pytest.approx(1.44 * 2.44 / (0.64 * 1.64), rel=1e-12)


def test_the_held_floor_sinks_as_the_default_floor_whatever_the_friction(spec) -> None:  # type: ignore[no-untyped-def]
    ref = _sink_mm(build_model(spec, timestep=0.002))
    for mu in (0.6, 1.2):
        held = build_model(spec, timestep=0.002, friction=mu)
        assert held.opt.impratio == pytest.approx(floor_impratio(mu, "pyramidal"), rel=1e-12)
        assert _sink_mm(held) == pytest.approx(ref, rel=0.05)
    raw = build_model(spec, timestep=0.002, friction=1.2)
    raw.opt.impratio = 1.0  # MuJoCo's own pyramid: the floor more than twice as soft at mu 1.2
    assert _sink_mm(raw) > 2.0 * ref
    # Coulomb's cone: the sink does not depend on mu at all
    e = [_sink_mm(build_model(spec, timestep=0.002, friction=mu, cone="elliptic")) for mu in (0.6, 1.2)]
    assert e[0] == pytest.approx(e[1], rel=0.01)


def test_a_friction_set_on_a_built_model_rescales_from_its_own(spec) -> None:  # type: ignore[no-untyped-def]
    built = build_model(spec, friction=0.6)
    with BatchSimulator(built, SimConfig(friction=1.2)) as sim:  # 0.6 -> 1.2: the floor held
        assert sim.model.opt.impratio == pytest.approx(floor_impratio(1.2, "pyramidal"), rel=1e-12)
    with BatchSimulator(build_model(spec), SimConfig()) as sim:
        assert sim.model.opt.impratio == 1.0


def _box_slides(mu: float, pull: float) -> float:
    """Distance (m) a 1 kg flat box (20 x 20 x 2 cm: a pull at its centre does not tip it below
    10 m g) slides in 0.5 s, pulled along x at `pull` mu m g, on a floor whose friction
    set_ground_friction set from 0.8 to mu (pyramidal cone, the floor held)."""
    g = 9.81
    xml = f"""<mujoco><option timestep="0.001" cone="pyramidal" gravity="0 0 -{g}"/><worldbody>
      <geom name="floor" type="plane" size="0 0 1" friction="0.8 0.005 0.0001"/>
      <body pos="0 0 0.01"><freejoint/><geom type="box" size="0.1 0.1 0.01" mass="1" friction="0.01 0.005 0.0001"/></body>
      </worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    set_ground_friction(m, mu)
    assert m.opt.impratio == pytest.approx(floor_impratio(mu, "pyramidal"), rel=1e-12)
    d = mujoco.MjData(m)
    for _ in range(200):
        mujoco.mj_step(m, d)
    start = d.qpos[:2].copy()
    d.xfrc_applied[1, 0] = pull * mu * g
    for _ in range(500):
        mujoco.mj_step(m, d)
    return float(np.linalg.norm(d.qpos[:2] - start))


@pytest.mark.parametrize("mu", [0.5, 2.0])
def test_the_held_floor_still_grips_at_its_own_friction(mu: float) -> None:
    # known answer: below mu m g the box holds (soft contacts creep a few mm); at 1.2 mu m g it
    # accelerates at 0.2 mu g: 0.5 * 0.2 mu g * 0.5^2 m in 0.5 s
    assert _box_slides(mu, 0.85) < 0.01
    assert _box_slides(mu, 1.2) == pytest.approx(0.5 * 0.2 * mu * 9.81 * 0.25, rel=0.1)
