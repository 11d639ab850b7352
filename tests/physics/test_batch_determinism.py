"""A candidate's metrics are a pure function of the candidate: the same in any batch, on 1 or 2
threads (the process-pool and Ray paths are compared with in-process in tests/optimise)."""

from __future__ import annotations

import tempfile
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from equigait.anatomy import build_spec
from equigait.ge import Engine, load_params, parse_grammar
from equigait.optimise.calibration_data import data_path
from equigait.optimise.default_walk import default_walk
from equigait.optimise.evaluate import simulator
from equigait.optimise.grammar_writer import gait_grammar
from equigait.optimise.pipeline import OptimiseConfig, Pipeline
from equigait.optimise.space import channel_gains_to_joints, gait_space
from equigait.physics.metrics_types import Metrics
from equigait.physics.rollout import BatchSimulator
from equigait.physics.sim_config import SimConfig


def _row(m: Metrics, i: int) -> list[object]:
    out: list[object] = []
    for f in fields(m):
        v = getattr(m, f.name)
        out.append(
            v if isinstance(v, float) else (v[i] if isinstance(v, tuple) else np.asarray(v[i]).tobytes())
        )
    return out


def test_metrics_do_not_depend_on_the_batch_or_thread_count() -> None:
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=75)
    cfg = OptimiseConfig(age_days=300.0, params=params, cycles=2.0)
    pipe = Pipeline(cfg, Path(tempfile.mkdtemp()) / "run")
    gait = pipe.base_gait
    fitness = pipe.evaluator("gait", gait, np.full(12, 3000.0), np.full(12, 150.0))
    grammar = parse_grammar(gait_grammar(gait_space(gait)))
    cands = [fitness.candidate(p) for p in Engine(grammar, params, seed=3).ask()]
    periods = [c.gait.period_s for c in cands]
    # the candidate with the longest period sets a batch's length; it must not matter
    longest = int(np.argmax(periods))
    kp, kv = zip(*(channel_gains_to_joints(c.k, c.b) for c in cands), strict=True)
    kp_a, kv_a = np.array(kp), np.array(kv)
    reference = None
    for nthread in (1, 2):
        sim = BatchSimulator(fitness.horse.spec(), replace(fitness.sim, nthread=nthread))
        try:
            full = sim.run([c.gait for c in cands], kp_a, kv_a).metrics
            rows = {i: _row(full, i) for i in range(len(cands))}
            if reference is None:
                reference = rows
            assert rows == reference
            if nthread == 1:  # every candidate alone: its batch's length is its own
                for i in range(len(cands)):
                    alone = sim.run([cands[i].gait], kp_a[i : i + 1], kv_a[i : i + 1]).metrics
                    assert _row(alone, 0) == reference[i], ("alone", i)
            for size in (5, 6):
                for i0 in (0, 7):
                    idx = list(range(i0, i0 + size))
                    if size > 1 and longest not in idx:
                        idx[-1] = longest
                    part = sim.run([cands[i].gait for i in idx], kp_a[idx], kv_a[idx]).metrics
                    for j, i in enumerate(idx):
                        assert _row(part, j) == reference[i], (nthread, size, i)
        finally:
            sim.close()
    # a batch larger than the memory bound runs as balanced sub-batches: the same bits, and each
    # rollout's buffers stay within the bound
    small = BatchSimulator(fitness.horse.spec(), replace(fitness.sim, nthread=2), max_batch_bytes=40 * 2**20)
    try:
        limit = small.batch_limit(small.schedule([c.gait for c in cands])[1])
        assert 1 < limit < len(cands)  # a few sub-batches, not one and not one per candidate
        split = small.run([c.gait for c in cands], kp_a, kv_a).metrics
        assert {i: _row(split, i) for i in range(len(cands))} == reference
        assert small._state._flat.nbytes + small._sensordata._flat.nbytes <= 40 * 2**20
    finally:
        small.close()
    simulator.cache_clear()


def test_candidates_share_a_model_only_when_their_gains_are_equal_bit_for_bit() -> None:
    spec = build_spec(300.0)
    walk = default_walk(spec)
    a, b = np.asarray(walk.kp, float), np.asarray(walk.kv, float)
    kp = np.stack([a, a * 1.1, a, a * 1.1, a])
    kv = np.stack([b, b, b, b, b * 0.9])
    with BatchSimulator(spec, SimConfig(cycles=2.0, nthread=1)) as sim:
        models = sim.models_for(kp, kv)
        assert models[0] is models[2] and models[1] is models[3]
        assert len({id(m) for m in models}) == 3  # rows 0/2, 1/3 and 4
        gaits = [walk.gait] * len(kp)
        batch = sim.run(gaits, kp, kv).metrics
        for i in range(len(kp)):
            alone = sim.run([walk.gait], kp[i : i + 1], kv[i : i + 1]).metrics
            assert _row(alone, 0) == _row(batch, i), i
        assert _row(batch, 0) != _row(batch, 1) and _row(batch, 0) != _row(batch, 4)
