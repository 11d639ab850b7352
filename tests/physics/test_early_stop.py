"""Early stop against the full-length rollout, on real MuJoCo: a batch mixing walkers, fallers
(huge amplitudes, tiny gains) and a blow-up (absurd gains), periods all different.

Early stop simulates each candidate in chunks that carry its state and warm start, and stops it
once it fell or diverged (or reached its window's end plus the metrics' look-ahead): every Metrics
field must equal the full-length run's bit for bit, at 1 and 2 threads, so the fitness does too."""

from __future__ import annotations

from dataclasses import fields

import mujoco
import numpy as np
import pytest
from mujoco import rollout as mj_rollout

from equigait.anatomy import build_spec
from equigait.fitness import GaitFitnessConfig, SDFitnessConfig, gait_fitness, sd_fitness
from equigait.gait import Curve, Gait, Term
from equigait.optimise.calibration_data import load_base_gait
from equigait.physics.metrics_types import Metrics
from equigait.physics.model import default_gains
from equigait.physics.rollout import CTRL, BatchSimulator
from equigait.physics.sim_config import SimConfig

CYCLES = 3.0


def scaled(base: Gait, amplitude: float, period: float, name: str) -> Gait:
    curves = {
        ch: Curve(
            c.offset_deg,
            tuple(Term(t.amplitude_deg * amplitude, t.harmonic, t.phase_rad, t.kind) for t in c.terms),
        )
        for ch, c in base.curves.items()
    }
    return Gait(period_s=base.period_s * period, curves=curves, limb_phases=base.limb_phases, name=name)


@pytest.fixture(scope="module")
def spec():
    return build_spec(300)


@pytest.fixture(scope="module")
def batch(spec):
    """(gaits, kp, kv, kind): four walkers, four fallers, one blow-up."""
    kp, kv = (np.asarray(g, dtype=np.float64) for g in default_gains(spec))
    base = load_base_gait()
    rows = [
        (scaled(base, 1.0, 1.0, "walk"), 1.0, "walker"),
        (scaled(base, 0.9, 0.93, "walk_short"), 1.0, "walker"),
        (scaled(base, 1.05, 1.06, "walk_long"), 1.2, "walker"),
        (scaled(base, 0.8, 0.97, "walk_soft"), 0.8, "walker"),
        (scaled(base, 6.0, 1.0, "huge"), 1.0, "faller"),
        (scaled(base, 4.0, 0.9, "big_short"), 1.0, "faller"),
        (scaled(base, 1.0, 1.02, "limp"), 0.03, "faller"),
        (scaled(base, 1.0, 0.95, "floppy"), 0.01, "faller"),
        (scaled(base, 1.0, 1.01, "absurd"), 1e9, "blowup"),
    ]
    gaits = [g for g, _, _ in rows]
    kp_b = np.stack([kp * s for _, s, _ in rows])
    kv_b = np.stack([kv * (s if s < 1e6 else 1.0) for _, s, _ in rows])
    return gaits, kp_b, kv_b, [k for _, _, k in rows]


def assert_same(a: Metrics, b: Metrics) -> None:
    for f in fields(Metrics):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, float) or f.name == "footfall_order":
            assert va == vb, f.name
        else:
            assert va.dtype == vb.dtype and va.shape == vb.shape, f.name
            assert np.asarray(va).tobytes() == np.asarray(vb).tobytes(), f.name


@pytest.mark.parametrize("nthread", [1, 2])
def test_early_stop_gives_the_full_runs_metrics_and_fitness_bit_for_bit(spec, batch, nthread):
    gaits, kp_b, kv_b, kind = batch
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=nthread), early_stop=False) as full_sim:
        full = full_sim.run(gaits, kp_b, kv_b).metrics
        full_steps = full_sim.steps.simulated
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=nthread)) as sim:
        early = sim.run(gaits, kp_b, kv_b).metrics
        counted = sim.steps
    # the batch is what it says: otherwise equality below proves little
    walkers = np.array([k == "walker" for k in kind])
    assert (~full.fallen & ~full.diverged).tolist() == walkers.tolist()
    assert full.fallen[[k == "faller" for k in kind]].all()
    assert full.diverged[kind.index("blowup")]
    assert len(set(full.energy_j[walkers].tolist())) == walkers.sum()
    assert len(set(full.upright_fraction[full.fallen].tolist())) == full.fallen.sum()

    assert_same(early, full)
    for score in (
        gait_fitness(early, GaitFitnessConfig(), cycles=2),
        sd_fitness(early, SDFitnessConfig()),
    ):
        assert np.all(score[~walkers] > score[walkers].max())
    np.testing.assert_array_equal(
        gait_fitness(early, GaitFitnessConfig(), cycles=2), gait_fitness(full, GaitFitnessConfig(), cycles=2)
    )
    # and it did stop: the fallers ran far less past their fall, the batch fewer steps in all
    assert counted.full == full_steps
    assert counted.simulated < 0.85 * counted.full
    assert counted.fallen_after < 0.25 * counted.fallen_after_full
    # the per-candidate rows of that run: they add up to the count, the fallers' are the fewer
    assert counted.last_rows.shape == (len(gaits),) and int(counted.last_rows.sum()) == counted.simulated
    fallers = np.array([k == "faller" for k in kind])
    assert counted.last_rows[fallers].max() < counted.last_rows[walkers].min()


def test_sub_batches_report_the_whole_batchs_rows(spec, batch):
    gaits, kp_b, kv_b, _ = batch
    with BatchSimulator(spec, SimConfig(cycles=CYCLES)) as sim:
        sim.run(gaits, kp_b, kv_b)
        whole = sim.steps.last_rows
        sim.max_batch_bytes = 1  # one candidate per sub-batch
        assert sim.batch_limit(sim.schedule(gaits)[1]) == 1
        sim.run(gaits, kp_b, kv_b)
        split = sim.steps.last_rows
    assert split.shape == whole.shape
    # the blow-up (last) runs to its batch's end, which alone is its own: compare the others
    np.testing.assert_array_equal(split[:-1], whole[:-1])


def test_a_candidate_gets_the_same_metrics_alone_and_in_a_mixed_early_stopped_batch(spec, batch):
    gaits, kp_b, kv_b, _ = batch
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=2), chunk_cycles=0.3) as sim:
        together = sim.run(gaits, kp_b, kv_b).metrics
        for i in (0, 2, 5):
            alone = sim.run([gaits[i]], kp_b[i : i + 1], kv_b[i : i + 1]).metrics
            for f in fields(Metrics):
                va, vb = getattr(together, f.name), getattr(alone, f.name)
                if isinstance(va, float):
                    assert va == vb
                elif f.name == "footfall_order":
                    assert va[i] == vb[0]
                else:
                    assert np.asarray(va[i]).tobytes() == np.asarray(vb[0]).tobytes(), (i, f.name)


def test_recording_runs_full_length(spec, batch):
    gaits, kp_b, kv_b, _ = batch
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=1)) as sim:
        rec = sim.run(gaits[4:6], kp_b[4:6], kv_b[4:6], record_trajectory=True)
        assert sim.steps.simulated == sim.steps.full
    assert rec.trajectory is not None and rec.metrics.fallen.all()


def test_the_warm_start_must_be_carried_across_chunks(spec, batch):
    """Why chunks pass qacc_warmstart: mjSTATE_FULLPHYSICS alone restarts the solver cold and the
    trajectory drifts in the last bits (if MuJoCo ever made this equal, the carry would be moot)."""
    gaits, kp_b, kv_b, _ = batch
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=1)) as sim:
        _, nstep = sim.schedule(gaits[:1])
        model = sim.models_for(kp_b[:1], kv_b[:1])[0]
        control = sim.control_table(gaits[:1], nstep)
        init = sim.initial_state[None, :]
    roll = mj_rollout.Rollout(nthread=0)
    whole, _ = roll.rollout(model, mujoco.MjData(model), init, control, control_spec=CTRL)
    half = nstep // 2
    d = mujoco.MjData(model)
    first, _ = roll.rollout(model, d, init, control[:, :half], control_spec=CTRL)
    warm = d.qacc_warmstart[None, :].copy()
    carried, _ = roll.rollout(
        model, d, first[:, -1], control[:, half:], control_spec=CTRL, initial_warmstart=warm
    )
    cold, _ = roll.rollout(model, d, first[:, -1], control[:, half:], control_spec=CTRL)
    assert np.array_equal(np.concatenate([first, carried], axis=1), whole)
    assert not np.array_equal(cold, whole[:, half:])


def test_a_stop_that_the_metrics_do_not_confirm_is_simulated_again_in_full(spec, batch, monkeypatch):
    """The safety net: stop every candidate after its first chunk, as a wrong fall test would; the
    walkers are then rerun full length and every Metrics field still equals the full run's."""
    gaits, kp_b, kv_b, _ = batch
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=2), early_stop=False) as full_sim:
        full = full_sim.run(gaits, kp_b, kv_b).metrics
    with BatchSimulator(spec, SimConfig(cycles=CYCLES, nthread=2)) as sim:
        monkeypatch.setattr(sim._chunks, "settled", lambda *a: True)
        early = sim.run(gaits, kp_b, kv_b).metrics
    assert_same(early, full)


def test_early_stop_is_bit_identical_with_kicks_and_pushes(spec, batch):
    """Perturbed runs drive applied body forces through the control rows too (CTRL | XFRC)."""
    gaits, kp_b, kv_b, _ = batch
    cfg = SimConfig(cycles=CYCLES, nthread=2, kick_mps=0.3, kick_cycle=1.5, push_n=400.0, push_cycle=2.0)
    with BatchSimulator(spec, cfg, early_stop=False) as full_sim:
        full = full_sim.run(gaits, kp_b, kv_b).metrics
    with BatchSimulator(spec, cfg) as sim:
        early = sim.run(gaits, kp_b, kv_b).metrics
        assert sim.steps.simulated < sim.steps.full
    assert full.fallen.any() and not (full.fallen | full.diverged).all()
    assert_same(early, full)
