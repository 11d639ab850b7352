"""Ground friction, the lateral kick and push, and `simulate --record`: real MuJoCo."""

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


def test_record_writes_a_model_and_trajectory_any_mujoco_user_can_replay(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "rec"
    code = main(
        ["simulate", "--age", str(AGE), "--cycles", "2", "--friction", "0.7", "--json", "--record", str(out)]
    )
    assert code == 0
    json.loads(capsys.readouterr().out)
    model = mujoco.MjModel.from_xml_path(str(out / "model.xml"))
    assert model.geom("floor").friction[0] == 0.7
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
    np.testing.assert_allclose(d.sensordata[adr : adr + 3], data["hoof_force"][t, 0], rtol=1e-6, atol=1e-6)
    # over the measured cycle the ground carries the horse's weight on average (no net vertical motion)
    mass = float(model.body_subtreemass[0])
    meta = json.loads((out / "recording.json").read_text())
    window = data["hoof_force"][meta["window_start_sample"] : meta["window_end_sample"], :, 2]
    assert window.sum(axis=1).mean() == pytest.approx(mass * 9.81, rel=0.05)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--kick", "abc"], "--kick"),
        (["--push", "1e9@2"], "--push"),
        (["--friction", "0"], "--friction"),
        (["--cycles", "1e9"], "--cycles"),
    ],
)
def test_bad_perturbations_get_one_line(args: list[str], needle: str, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["simulate", "--age", "300", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err
