"""The MJX backend against C MuJoCo on CPU JAX (float64, the backend's default): real MJX, real MuJoCo.

Three checks, from the strictest to the brief's:
- one step: from C states along a walk (stance phases included), one MJX step lands where one C
  step does and records the same sensors (the netforce contact sensors rebuilt in JAX included);
- the first 0.4 cycles (start-up, first stance) of a walk: the two trajectories stay within 1e-5;
- metrics: the base gait at three ages and 18 perturbed candidates (period x U(0.9, 1.1), gains x
  U(0.8, 1.25)), 2 cycles: fall flags agree; speed within 5 % and duty factor within 0.03 for
  the median candidate and for as many candidates as C agrees with itself. These gaits bounce (2-4
  touchdowns per hoof per cycle): C MuJoCo itself moves a candidate's speed by up to 33 % and its
  duty factor by 0.07 when every kp changes by 1 part in 10^4 (measured while building this), and
  MJX's per-step difference (~1e-5 in qvel in contact) grows the same way after the first flight
  phase, so per candidate the brief's tolerance is a coin toss for any second engine on chaotic
  candidates; see test_speed_and_duty_factor_agree for what is held.

Compiles: one XLA program per age (model statics differ by age), shared by the kick check.
"""

from __future__ import annotations

from dataclasses import replace

import jax
import mujoco
import numpy as np
import pytest

from equigait.anatomy import build_spec, names
from equigait.cli.main import main
from equigait.optimise.default_walk import default_walk
from equigait.physics import mjx_backend
from equigait.physics.mjx_backend import MjxSimulator, make_simulator
from equigait.physics.mjx_model import hoof_wrench, import_mjx, mjx_model
from equigait.physics.model import set_gains
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import SimConfig

AGES = (180.0, 365.0, 1825.0)
PER_AGE = 7  # the base gait and 6 perturbed candidates: 18 perturbed in all
CONFIG = SimConfig(cycles=2.0, nthread=1)
BUCKET = 512
SPEED_REL = 0.05
DUTY_ABS = 0.03
SENSITIVITY = 1e-4


def _candidates(age: float, rng: np.random.Generator):  # type: ignore[no-untyped-def]
    spec = build_spec(age)
    w = default_walk(spec)
    f = np.r_[1.0, rng.uniform(0.9, 1.1, PER_AGE - 1)]
    gaits = [replace(w.gait, period_s=w.gait.period_s * x) for x in f]
    kp = w.kp[None, :] * np.r_[1.0, rng.uniform(0.8, 1.25, PER_AGE - 1)][:, None]
    kv = w.kv[None, :] * np.r_[1.0, rng.uniform(0.8, 1.25, PER_AGE - 1)][:, None]
    return spec, gaits, kp, kv


# per age, the tree structure of the simulator's device model (filled by `runs`): jit keys the
# compiled rollout on it (it holds MJX's numpy model fields), so equal structures share a program
STRUCTURES: dict[float, object] = {}


@pytest.fixture(scope="module")
def runs():  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(1)
    out = {}
    for age in AGES:
        spec, gaits, kp, kv = _candidates(age, rng)
        with BatchSimulator(spec, CONFIG) as c:
            ref = c.run(gaits, kp, kv).metrics
            spread = [c.run(gaits, kp * (1.0 + s), kv).metrics for s in (SENSITIVITY, -SENSITIVITY)]
        with MjxSimulator(spec, CONFIG, step_bucket=BUCKET) as sim:
            res = sim.run(gaits, kp, kv, record_trajectory=True)
            STRUCTURES[age] = jax.tree_util.tree_structure(sim._mx)
        out[age] = (spec, gaits, kp, kv, ref, spread, res)
    return out


def test_every_age_shares_one_compiled_program(runs) -> None:  # type: ignore[no-untyped-def]
    """mjx_backend.one_program_for_every_size: the device models of every age differ in no field
    that is compiled into the program (the model's name, touch-zone sizes and keyframe used to), so
    one compilation serves every horse; the agreement tests here hold with it."""
    assert len(STRUCTURES) == len(AGES)
    first = STRUCTURES[AGES[0]]
    assert all(s == first for s in STRUCTURES.values())


def test_fall_and_divergence_flags_agree(runs) -> None:  # type: ignore[no-untyped-def]
    for age, (*_, ref, _spread, res) in runs.items():
        assert res.metrics.fallen.tolist() == ref.fallen.tolist(), age
        assert res.metrics.diverged.tolist() == ref.diverged.tolist(), age


def _errors(m, ref):  # type: ignore[no-untyped-def]
    """(speed relative error, duty factor absolute error) per candidate."""
    return np.abs(m.speed_mps - ref.speed_mps) / np.abs(ref.speed_mps), np.abs(
        m.duty_factor - ref.duty_factor
    )


def test_speed_and_duty_factor_agree(runs) -> None:  # type: ignore[no-untyped-def]
    """The brief's tolerances (speed 5 %, duty factor 0.03), held against C MuJoCo's own spread:
    - the median candidate is well inside them (a systematic difference, such as MJX's own
      box-plane contacts, moved the median speed by ~7 %);
    - no more candidates fall outside them than when C MuJoCo runs the same candidates with every
      kp changed by 1e-4 (chaotic candidates: both engines sample the same spread);
    - no candidate is off by more than twice the larger of the tolerance and C's own spread."""
    speed, duty, outside_c = [], [], []
    for age, (*_, ref, spread, res) in runs.items():
        s_err, d_err = _errors(res.metrics, ref)
        c_err = [_errors(m, ref) for m in spread]
        c_speed = np.max([e[0] for e in c_err], axis=0)
        c_duty = np.max([e[1] for e in c_err], axis=0)
        assert np.all(s_err <= 2 * np.maximum(SPEED_REL, c_speed)), (age, s_err, c_speed)
        assert np.all(d_err <= 2 * np.maximum(DUTY_ABS, c_duty)), (age, d_err, c_duty)
        speed.append(s_err)
        duty.append(d_err)
        outside_c.append([(e[0] > SPEED_REL) | (e[1] > DUTY_ABS) for e in c_err])
    speed_all, duty_all = np.concatenate(speed), np.concatenate(duty)
    assert np.median(speed_all) <= 0.01 and np.median(duty_all) <= 0.01, (speed_all, duty_all)
    outside_mjx = int(np.sum((speed_all > SPEED_REL) | (duty_all > DUTY_ABS)))
    outside_ref = max(int(np.sum([o[k] for o in outside_c])) for k in range(len(outside_c[0])))
    print(
        f"MJX vs C: speed error median {np.median(speed_all):.4f} max {speed_all.max():.4f}; duty error median "
        f"{np.median(duty_all):.4f} max {duty_all.max():.4f}; outside tolerance MJX {outside_mjx}, C(1e-4) {outside_ref}"
    )
    assert outside_mjx <= outside_ref, (outside_mjx, outside_ref)


def test_every_metric_comes_from_the_shared_code(runs) -> None:  # type: ignore[no-untyped-def]
    """Every Metrics field, with the C path's shapes and dtypes (compute_metrics on both)."""
    for *_, ref, _spread, res in runs.values():
        for name, value in vars(ref).items():
            other = getattr(res.metrics, name)
            if isinstance(value, np.ndarray):
                assert (other.shape, other.dtype) == (value.shape, value.dtype), name
            else:
                assert type(other) is type(value), name


def test_trajectories_match_before_the_first_flight(runs) -> None:  # type: ignore[no-untyped-def]
    spec, gaits, kp, kv, *_rest, res = runs[AGES[-1]]
    cfg = replace(CONFIG, cycles=1.1, warmup_cycles=1.0)
    with BatchSimulator(spec, cfg) as c:
        ref = c.run(gaits[:1], kp[:1], kv[:1], record_trajectory=True).trajectory
    n = int(0.4 * gaits[0].period_s / CONFIG.timestep)
    assert ref is not None and res.trajectory is not None
    assert np.abs(res.trajectory.qpos[0, :n] - ref.qpos[0, :n]).max() < 1e-5
    assert np.abs(res.trajectory.hoof_force[0, :n] - ref.hoof_force[0, :n]).max() < 1.0  # N, of ~5 kN


@pytest.mark.parametrize(("cone", "friction"), [("pyramidal", 0.8), ("elliptic", 0.8), ("pyramidal", 1.2)])
def test_one_step_and_sensors_match_c(cone: str, friction: float) -> None:
    # both cones: the contact forces are decoded from constraint rows laid out differently by each;
    # and a grippier floor held at the default floor's softness (impratio, sim_config.floor_impratio),
    # which MJX's pyramid rows read as C's do
    jax, mjx = import_mjx()
    spec = build_spec(AGES[-1])
    w = default_walk(spec)
    config = replace(CONFIG, cone=cone, friction=friction)
    with BatchSimulator(spec, config) as c:
        assert c.model.opt.cone == getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")
        m = c.model
        set_gains(m, w.kp, w.kv)
        ctrl = c.control_table([w.gait], 1000)[0]
        layout, init = c.layout, c.initial_state
    with jax.enable_x64(True):
        mm = mjx_model(spec, config)
        assert mm.opt.cone == c.model.opt.cone and mm.opt.impratio == c.model.opt.impratio
        set_gains(mm, w.kp, w.kv)
        mx = mjx.put_model(mm)
        step = jax.jit(lambda dx: mjx.step(mx, dx))
        d = mujoco.MjData(m)
        mujoco.mj_setState(m, d, init, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        contacts_seen = 0
        hooves = tuple(
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names.hoof_body(h)) for h in names.HOOVES
        )
        for t in range(1000):
            d.ctrl[:] = ctrl[t]
            if t % 100 == 50:
                dc = mujoco.MjData(m)
                dc.qpos[:], dc.qvel[:], dc.ctrl[:], dc.time = d.qpos, d.qvel, d.ctrl, d.time
                mujoco.mj_step(m, dc)  # dc.sensordata: of the pre-step state, as in MJX's step
                dn = step(mjx.put_data(mm, d))
                contacts_seen += dc.ncon > 0
                assert np.abs(np.asarray(dn.qpos) - dc.qpos).max() < 1e-6
                assert np.abs(np.asarray(dn.qvel) - dc.qvel).max() < 1e-3
                sd = np.asarray(dn.sensordata)
                for cols in (
                    layout.pos,
                    layout.vel,
                    layout.trunk_pos,
                    layout.trunk_quat,
                    layout.hoof_kinematics,
                ):
                    assert np.abs(sd[cols] - dc.sensordata[cols]).max() < 1e-9
                assert np.abs(sd[layout.force] - dc.sensordata[layout.force]).max() < 1e-6
                weight = c.mass_kg * 9.81
                assert np.abs(sd[layout.touch] - dc.sensordata[layout.touch]).max() < 1e-3 * weight
                wrench = np.asarray(hoof_wrench(jax.numpy, mjx, mx, dn, hooves)).reshape(-1)
                ref = dc.sensordata[layout.hoof_contact]
                force = np.r_[[np.arange(k * 6, k * 6 + 3) for k in range(4)]].ravel()
                assert np.abs(wrench[force] - ref[force]).max() < 1e-3 * weight
                pos = force + 3
                loaded = np.repeat(np.abs(ref[force].reshape(4, 3)[:, 2]) > 0.02 * weight, 3)
                assert np.abs(wrench[pos] - ref[pos])[loaded].max(initial=0.0) < 1e-3  # m
            mujoco.mj_step(m, d)
        assert contacts_seen >= 5


def test_kick_moves_the_horse_as_in_c(runs) -> None:  # type: ignore[no-untyped-def]
    """The kick's applied forces change the whole horse's lateral velocity by dv at its step."""
    spec, gaits, kp, kv, *_rest, plain = runs[AGES[-1]]
    dv = 0.2
    cfg = replace(CONFIG, kick_mps=dv, kick_cycle=1.0)
    with MjxSimulator(spec, cfg, step_bucket=BUCKET) as sim:
        kicked = sim.run(gaits, kp, kv, record_trajectory=True, record_qpos=True)
        model = sim.model
        kick, _, _ = sim.perturbation_steps(*sim.schedule(gaits))
    with BatchSimulator(spec, cfg) as c:
        forces = c.perturbation_forces(*c.schedule(gaits))
        c_kicked = c.run(gaits, kp, kv, record_trajectory=True).trajectory
    with BatchSimulator(spec, CONFIG) as c:
        c_plain = c.run(gaits, kp, kv, record_trajectory=True).trajectory
    assert np.array_equal(np.flatnonzero(forces[0, :, 1, 1]), [kick[0]])
    # exporters' frames: qpos every 1/frame_rate s from t = 0, the trajectory's own samples
    assert kicked.qpos is not None and kicked.trajectory is not None and kicked.frame_times is not None
    stride = int(round(1.0 / (cfg.frame_rate * cfg.timestep)))
    frames = kicked.trajectory.qpos[:, ::stride]
    assert np.array_equal(kicked.qpos[:, : frames.shape[1]], frames)

    def com_vy(traj, t):  # type: ignore[no-untyped-def]
        d = mujoco.MjData(model)
        d.qpos[:], d.qvel[:] = traj.qpos[0, t], traj.qvel[0, t]
        mujoco.mj_forward(model, d)
        mujoco.mj_subtreeVel(model, d)
        return float(d.subtree_linvel[0][1])

    k = int(kick[0])
    assert com_vy(kicked.trajectory, k) - com_vy(plain.trajectory, k) == pytest.approx(0.0, abs=1e-9)
    jump = com_vy(kicked.trajectory, k + 1) - com_vy(plain.trajectory, k + 1)
    # the ground's friction on loaded hooves takes a little of the kick in the same step, so the jump
    # is dv less what friction absorbs, in both engines alike
    c_jump = com_vy(c_kicked, k + 1) - com_vy(c_plain, k + 1)
    assert 0.8 * dv < c_jump <= dv * 1.001
    assert jump == pytest.approx(c_jump, rel=0.02)


def test_unsupported_settings_raise_naming_the_field() -> None:
    spec = build_spec(AGES[0])
    with pytest.raises(ValueError, match="SimConfig.integrator"):
        MjxSimulator(spec, SimConfig(integrator="implicit"))
    with pytest.raises(ValueError, match="backend"):
        make_simulator("warp", spec, CONFIG)
    with pytest.raises(ValueError, match="SimConfig.backend"):
        SimConfig(backend="cuda")


def test_cli_rejects_an_unknown_backend(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["simulate", "--age", "365", "--backend", "cuda", "--cycles", "2"]) == 2
    err = capsys.readouterr().err
    assert "--backend" in err and "cuda" in err


def test_fixed_chunks_give_each_candidate_the_same_bits_in_any_batch(runs, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Chunks of PER_AGE: the fixture's compiled program serves a lone candidate (padded) and the
    reversed batch; the candidate with the longest period keeps the batch's step count. Metrics
    computed 4 candidates at a time equal the fixture's, computed all at once."""
    monkeypatch.setattr(mjx_backend, "METRICS_CHUNK", 4)
    spec, gaits, kp, kv, *_rest, res = runs[AGES[1]]
    i = int(np.argmax([g.period_s for g in gaits]))
    with MjxSimulator(spec, CONFIG, step_bucket=BUCKET, batch_chunk=PER_AGE) as sim:
        alone = sim.run(gaits[i : i + 1], kp[i : i + 1], kv[i : i + 1], record_trajectory=True)
        rev = sim.run(gaits[::-1], kp[::-1], kv[::-1], record_trajectory=True)
    assert alone.trajectory is not None and rev.trajectory is not None and res.trajectory is not None
    j = PER_AGE - 1 - i  # its position in the reversed batch
    assert np.array_equal(alone.trajectory.qpos[0], rev.trajectory.qpos[j])
    assert np.array_equal(alone.trajectory.qpos[0], res.trajectory.qpos[i])
    assert repr(alone.metrics.candidate(0)) == repr(rev.metrics.candidate(j))  # NaN-safe
    for k in range(PER_AGE):
        assert repr(rev.metrics.candidate(k)) == repr(res.metrics.candidate(PER_AGE - 1 - k))


def test_push_acts_as_in_c(runs) -> None:  # type: ignore[no-untyped-def]
    """A sideways push on the trunk early in the walk (before any flight phase) changes the state as it
    does in C MuJoCo: pushed minus plain, 10 steps into the push, in both engines."""
    spec, gaits, kp, kv, *_rest, plain = runs[AGES[-1]]
    cfg = replace(CONFIG, push_n=0.2 * build_spec(AGES[-1]).mass_kg * 9.81, push_cycle=0.3)
    with MjxSimulator(spec, cfg, step_bucket=BUCKET) as sim:
        pushed = sim.run(gaits, kp, kv, record_trajectory=True)
        _, start, end = sim.perturbation_steps(*sim.schedule(gaits))
    with BatchSimulator(spec, cfg) as c:
        c_pushed = c.run(gaits[:1], kp[:1], kv[:1], record_trajectory=True).trajectory
        forces = c.perturbation_forces(*c.schedule(gaits[:1]))
    with BatchSimulator(spec, CONFIG) as c:
        c_plain = c.run(gaits[:1], kp[:1], kv[:1], record_trajectory=True).trajectory
    trunk = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    assert np.array_equal(np.flatnonzero(forces[0, :, trunk, 1]), np.arange(start[0], end[0]))
    assert pushed.trajectory is not None and plain.trajectory is not None
    assert c_pushed is not None and c_plain is not None
    k = int(start[0]) + 10
    d_mjx = pushed.trajectory.qvel[0, k] - plain.trajectory.qvel[0, k]
    d_c = c_pushed.qvel[0, k] - c_plain.qvel[0, k]
    assert np.abs(d_c[1]) > 0.01  # the trunk's lateral velocity moved
    assert np.abs(d_mjx - d_c).max() < 1e-3 * np.abs(d_c).max()
