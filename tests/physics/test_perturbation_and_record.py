"""Ground friction and its cone, the lateral kick and push, and `simulate --record`: real MuJoCo."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from equigait.anatomy import build_spec, names
from equigait.cli.main import main
from equigait.optimise.default_walk import default_walk
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import SimConfig

AGE = 300.0


@pytest.fixture(scope="module")
def walk():  # type: ignore[no-untyped-def]
    spec = build_spec(AGE)
    return spec, default_walk(spec)


def _run(spec, w, **kw):  # type: ignore[no-untyped-def]
    sim = BatchSimulator(spec, SimConfig(nthread=1, cycles=3.0, **kw))
    try:
        return sim, sim.run([w.gait], w.kp, w.kv, record_trajectory=True)
    finally:
        sim.close()


def test_friction_is_set_on_floor_and_soles(walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = walk
    sim, _ = _run(spec, w, friction=0.6)
    for geom in ["floor"] + [f"{names.hoof_body(h)}_sole" for h in names.HOOVES]:
        assert sim.model.geom(geom).friction[0] == 0.6


def test_kick_changes_the_lateral_velocity_by_dv(walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = walk
    dv = 0.1
    sim, plain = _run(spec, w)
    _, kicked = _run(spec, w, kick_mps=dv, kick_cycle=2.0)
    k = int(round(2.0 * w.gait.period_s / sim.config.timestep))

    # the whole horse's centre-of-mass velocity jumps by dv in y: compare momentum just after the kick
    def com_vy(traj, t):  # type: ignore[no-untyped-def]
        d = mujoco.MjData(sim.model)
        d.qpos[:] = traj.qpos[0, t]
        d.qvel[:] = traj.qvel[0, t]
        mujoco.mj_forward(sim.model, d)
        mujoco.mj_subtreeVel(sim.model, d)
        return float(d.subtree_linvel[0][1])

    before = com_vy(kicked.trajectory, k) - com_vy(plain.trajectory, k)
    after = com_vy(kicked.trajectory, k + 1) - com_vy(plain.trajectory, k + 1)
    assert before == pytest.approx(0.0, abs=1e-9)
    assert after == pytest.approx(dv, rel=0.05)


def test_push_is_an_impulse_on_the_trunk(walk) -> None:  # type: ignore[no-untyped-def]
    spec, w = walk
    sim, plain = _run(spec, w)
    _, pushed = _run(spec, w, push_n=300.0, push_cycle=1.5)
    assert not np.array_equal(pushed.trajectory.qpos, plain.trajectory.qpos)
    k = int(round(1.5 * w.gait.period_s / sim.config.timestep))
    assert np.array_equal(pushed.trajectory.qpos[0, :k], plain.trajectory.qpos[0, :k])


# Replayed from a sample alone (no solver warm start), the pyramidal cone's contact forces come back
# exactly; the elliptic cone's Newton solve stops at its tolerance, which leaves ~1e-5 of the force.
@pytest.mark.parametrize("cone, rtol", [("pyramidal", 1e-6), ("elliptic", 1e-4)])
def test_record_writes_a_model_and_trajectory_any_mujoco_user_can_replay(
    tmp_path: Path, capsys, cone: str, rtol: float
) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "rec"
    code = main(
        ["simulate", "--age", str(AGE), "--cycles", "2", "--friction", "0.7", "--cone", cone, "--json",
         "--record", str(out)]
    )  # fmt: skip
    assert code == 0
    json.loads(capsys.readouterr().out)
    model = mujoco.MjModel.from_xml_path(str(out / "model.xml"))
    assert model.geom("floor").friction[0] == 0.7
    assert model.opt.cone == getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")
    with np.load(out / "trajectory.npz") as z:
        data = {k: z[k] for k in z.files}
    assert set(data) == {"time", "qpos", "qvel", "ctrl", "hoof_force"}
    nt = data["time"].shape[0]
    assert data["qpos"].shape == (nt, model.nq)
    assert data["qvel"].shape == (nt, model.nv)
    assert data["ctrl"].shape == (nt, model.nu)
    assert data["hoof_force"].shape == (nt, 4, 3)
    # replay: the recorded hoof force is the model's own contact sensor at that state
    d = mujoco.MjData(model)
    loaded = np.flatnonzero(data["hoof_force"][:, 0, 2] > 100.0)
    t = int(loaded[len(loaded) // 2])
    d.qpos[:] = data["qpos"][t]
    d.qvel[:] = data["qvel"][t]
    d.ctrl[:] = data["ctrl"][t]
    mujoco.mj_forward(model, d)
    adr = model.sensor("contact_LF").adr[0]
    np.testing.assert_allclose(d.sensordata[adr : adr + 3], data["hoof_force"][t, 0], rtol=rtol, atol=1e-6)
    # over the measured cycle the ground carries the horse's weight on average (no net vertical motion)
    mass = float(model.body_subtreemass[0])
    meta = json.loads((out / "recording.json").read_text())
    assert meta["cone"] == cone and meta["friction"] == 0.7
    window = data["hoof_force"][meta["window_start_sample"] : meta["window_end_sample"], :, 2]
    assert window.sum(axis=1).mean() == pytest.approx(mass * 9.81, rel=0.05)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--kick", "abc"], "--kick"),
        (["--push", "1e9@2"], "--push"),
        (["--friction", "0"], "--friction"),
        (["--cone", "round"], "--cone"),
        (["--cycles", "1e9"], "--cycles"),
    ],
)
def test_bad_perturbations_get_one_line(args: list[str], needle: str, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["simulate", "--age", "300", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def _box_slides(cone: str, pull_deg: float) -> float:
    """Distance (m) a 1 kg box on the floor slides in 0.5 s, pulled at 0.85 mu m g horizontally."""
    mu, g = 0.8, 9.81
    xml = f"""<mujoco><option timestep="0.001" cone="{cone}" gravity="0 0 -{g}"/><worldbody>
      <geom type="plane" size="0 0 1" friction="{mu} 0.005 0.0001"/>
      <body pos="0 0 0.05"><freejoint/><geom type="box" size="0.05 0.05 0.05" mass="1" friction="{mu} 0.005 0.0001"/></body>
      </worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    for _ in range(200):  # settle
        mujoco.mj_step(m, d)
    start = d.qpos[:2].copy()
    a = np.deg2rad(pull_deg)
    d.xfrc_applied[1, :2] = 0.85 * mu * g * np.array([np.cos(a), np.sin(a)])
    for _ in range(500):
        mujoco.mj_step(m, d)
    return float(np.linalg.norm(d.qpos[:2] - start))


def test_the_pyramid_is_the_square_inside_coulombs_circle() -> None:
    # pyramidal (condim 3): |f_t1| + |f_t2| <= mu f_n, so a diagonal pull above mu f_n / sqrt 2 slides
    # the box; the elliptic cone is Coulomb's |f_t| <= mu f_n and holds it. Along an axis both hold (soft
    # contacts creep a few mm). Known answer: the pyramid passes mu m g / sqrt 2 diagonally, so the
    # box accelerates at (0.85 - 1 / sqrt 2) mu g: 0.14 m in 0.5 s.
    expected = 0.5 * (0.85 - 2**-0.5) * 0.8 * 9.81 * 0.5**2
    assert _box_slides("pyramidal", 45.0) == pytest.approx(expected, rel=0.1)
    assert _box_slides("elliptic", 45.0) < 0.01
    assert _box_slides("pyramidal", 0.0) < 0.01
    assert _box_slides("elliptic", 0.0) < 0.01


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_the_cone_reaches_the_simulated_model(walk, cone: str) -> None:  # type: ignore[no-untyped-def]
    spec, w = walk
    sim, res = _run(spec, w, cone=cone)
    assert sim.model.opt.cone == getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")
    assert not res.metrics.fallen[0]
    with pytest.raises(ValueError, match="cone"):
        SimConfig(cone="round")
