"""Engine: determinism, elitism, cache, invalid handling, ask/tell, params, checkpoints, resume."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from equigait.errors import InputError
from equigait.ge import (
    INVALID_FITNESS,
    Engine,
    GEParams,
    load_checkpoint,
    load_params,
    map_genome,
    open_run,
    parse_grammar,
    run_ge,
)
from equigait.ge.problems import quartic_fitness, table1_params_path
from equigait.ge.stats import read_stats_csv

GRAMMAR = parse_grammar(
    "<expr> ::= <expr> <op> <expr> | ( <expr> <op> <expr> ) | <var>\n<op> ::= + | - | * | /\n<var> ::= x\n"
)
SMALL = dataclasses.replace(
    load_params(table1_params_path()), generations=8, population_size=30, elite_size=3
)


def test_table1_file_matches_paper():
    p = load_params(table1_params_path())
    assert (p.generations, p.population_size, p.max_wraps, p.replacement_type, p.elite_size) == (
        50,
        75,
        3,
        "generational",
        7,
    )
    assert (p.tournament_size, p.initialiser, p.max_depth, p.grow_probability) == (
        3,
        "ramped_full_grow",
        10,
        0.5,
    )
    assert (p.crossover_probability, p.fixed_point_crossover, p.mutation_probability) == (0.9, True, 0.02)


@pytest.mark.parametrize(
    ("body", "key"),
    [
        ("generation = 5", "generation"),
        ("population_size = 1", "population_size"),
        ("mutation_probability = 1.5", "mutation_probability"),
        ('max_wraps = "3"', "max_wraps"),
        ("fixed_point_crossover = 1", "fixed_point_crossover"),
        ('replacement_type = "elitist"', "replacement_type"),
        ('initialiser = "sensible"', "initialiser"),
        ('crossover_operation = "geva.Operator.Operations.TwoPoint"', "crossover_operation"),
        ("generations = true", "generations"),
    ],
)
def test_load_params_rejects_bad_keys_and_values(tmp_path, body, key):
    f = tmp_path / "p.toml"
    f.write_text(body + "\n")
    with pytest.raises(InputError) as ei:
        load_params(f)
    assert key in str(ei.value) and str(f) in str(ei.value)


def test_params_overrides_are_validated():
    assert dataclasses.replace(SMALL, generations=3).generations == 3
    with pytest.raises(InputError, match="population_size"):
        dataclasses.replace(SMALL, population_size=0)


def test_same_seed_same_run_different_seed_different_run():
    a = run_ge(GRAMMAR, SMALL, quartic_fitness, seed=11)
    b = run_ge(GRAMMAR, SMALL, quartic_fitness, seed=11)
    c = run_ge(GRAMMAR, SMALL, quartic_fitness, seed=12)
    strip = [dataclasses.replace(s, wall_s=0.0) for s in a.stats]
    assert strip == [dataclasses.replace(s, wall_s=0.0) for s in b.stats]
    assert (a.best_genome, a.best_fitness) == (b.best_genome, b.best_fitness)
    assert [s.best for s in a.stats] != [s.best for s in c.stats] or a.best_genome != c.best_genome


def test_elitist_generational_run_never_loses_its_best():
    for seed in range(4):
        res = run_ge(GRAMMAR, dataclasses.replace(SMALL, generations=12), quartic_fitness, seed=seed)
        best = [s.best for s in res.stats]
        assert all(b2 <= b1 for b1, b2 in zip(best, best[1:], strict=False))
        assert len(res.stats) == 13  # generation 0 plus 12


def test_invalid_never_evaluated_and_cache_counts():
    calls: list[str] = []

    def fit(ph):
        calls.extend(ph)
        return quartic_fitness(ph)

    params = dataclasses.replace(SMALL, max_wraps=0, initialiser="random", initial_chromosome_size=6)
    eng = Engine(GRAMMAR, params, seed=3)
    res = eng.run(fit)
    assert "" not in calls
    assert len(calls) == len(set(calls)) == res.total_evaluations  # cache: each phenotype once per run
    assert sum(s.invalids for s in res.stats) > 0
    n_offspring_valid = sum(30 - s.invalids for s in res.stats)
    assert sum(s.cache_hits for s in res.stats) > 0
    assert res.total_evaluations < n_offspring_valid
    assert np.all(eng.fitness[[not m.valid for m in eng.maps]] == INVALID_FITNESS)


def test_nan_and_inf_fitness_become_worst():
    eng = Engine(GRAMMAR, SMALL, seed=5)
    ph = eng.ask()
    vals = [math.nan if i % 3 == 0 else (math.inf if i % 3 == 1 else 1.0) for i in range(len(ph))]
    eng.tell(vals)
    fit = {m.phenotype: f for m, f in zip(eng.maps, eng.fitness, strict=True) if m.valid}
    assert fit[ph[0]] == INVALID_FITNESS and fit[ph[1]] == INVALID_FITNESS and fit[ph[2]] == 1.0


def test_ask_tell_equals_run_and_batches_whole_population():
    sizes: list[int] = []

    def fit(ph):
        sizes.append(len(ph))
        return quartic_fitness(ph)

    r1 = run_ge(GRAMMAR, SMALL, fit, seed=21)
    eng = Engine(GRAMMAR, SMALL, seed=21)
    while not eng.done:
        ph = eng.ask()
        assert eng.ask() == ph  # idempotent until tell
        eng.tell(quartic_fitness(ph))
    assert eng.result().best_genome == r1.best_genome
    assert max(sizes) > 10  # one call per generation with all its new phenotypes


def test_steady_state_runs_and_keeps_best():
    p = dataclasses.replace(SMALL, replacement_type="steady_state", generations=6)
    res = run_ge(GRAMMAR, p, quartic_fitness, seed=2)
    best = [s.best for s in res.stats]
    assert len(best) == 7 and all(b2 <= b1 for b1, b2 in zip(best, best[1:], strict=False))
    assert all(s.evaluations <= 30 for s in res.stats[1:])


def test_checkpoint_is_plain_json_and_resume_continues(tmp_path):
    out = tmp_path / "run"
    full = run_ge(GRAMMAR, SMALL, quartic_fitness, seed=8)
    eng, observers = open_run(GRAMMAR, SMALL, 8, out)
    for _ in range(4):  # ask/tell: the caller hands each finished generation to the observers
        row = eng.tell(quartic_fitness(eng.ask()))
        assert row is not None
        for ob in observers:
            ob.on_generation(eng, row)
    ck = json.loads((out / "checkpoint.json").read_text())
    assert ck["generation"] == 3 and isinstance(ck["rng"]["state"]["state"], int)
    assert load_checkpoint(out / "checkpoint.json")["genomes"] == [g.tolist() for g in eng.genomes]
    with pytest.raises(InputError, match="already holds"):
        open_run(GRAMMAR, SMALL, 8, out)
    with pytest.raises(InputError, match="different seed"):
        open_run(GRAMMAR, SMALL, 9, out, resume=True)
    resumed = run_ge(GRAMMAR, SMALL, quartic_fitness, seed=8, out_dir=out, resume=True)
    assert (resumed.best_genome, resumed.best_fitness, resumed.total_evaluations) == (
        full.best_genome,
        full.best_fitness,
        full.total_evaluations,
    )
    rows = read_stats_csv(out / "stats.csv")
    assert [r["generation"] for r in rows] == list(range(9))
    assert [r["best"] for r in rows] == [s.best for s in full.stats]
    assert json.loads((out / "best.json").read_text())["phenotype"] == full.best_phenotype


def test_sigkill_mid_run_then_resume_gives_the_uninterrupted_result(tmp_path):
    target = Path(__file__).with_name("_kill_target.py")
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    ref = subprocess.run(
        [sys.executable, str(target), str(tmp_path / "ref"), "4", "0"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    killed_dir = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, str(target), str(killed_dir), "4", "0.15"], stdout=subprocess.PIPE, env=env
    )
    deadline = time.time() + 60
    while time.time() < deadline:
        ck = killed_dir / "checkpoint.json"
        if ck.exists() and json.loads(ck.read_text())["generation"] >= 3:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    gen_at_kill = json.loads((killed_dir / "checkpoint.json").read_text())["generation"]
    assert gen_at_kill == 3
    res = subprocess.run(
        [sys.executable, str(target), str(killed_dir), "4", "0"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    assert json.loads(res.stdout) == json.loads(ref.stdout)
    rows = read_stats_csv(killed_dir / "stats.csv")
    ref_rows = read_stats_csv(tmp_path / "ref" / "stats.csv")
    assert [r["best"] for r in rows] == [r["best"] for r in ref_rows]
    assert [r["generation"] for r in rows] == list(range(13))


def test_geparams_defaults_are_gevas():
    p = GEParams()
    assert (p.max_wraps, p.initial_chromosome_size, p.grow_probability, p.elite_size) == (3, 200, 0.5, -1)


def test_seed_genomes_join_generation_zero_without_changing_the_random_stream() -> None:
    plain = Engine(GRAMMAR, SMALL, seed=11)
    plain.ask()
    seeded = Engine(GRAMMAR, SMALL, seed=11, seed_genomes=[[1, 1]])
    seeded.ask()
    phen_plain, phen_seeded = plain._pending.maps, seeded._pending.maps  # type: ignore[union-attr]
    assert phen_seeded[0].phenotype == map_genome(GRAMMAR, [1, 1], max_wraps=SMALL.max_wraps).phenotype
    assert [m.phenotype for m in phen_seeded[1:]] == [m.phenotype for m in phen_plain[1:]]
    assert plain.rng.bit_generator.state == seeded.rng.bit_generator.state


def test_the_engine_writes_nothing_and_observers_see_every_generation(tmp_path, monkeypatch):
    """Persistence is the observers' job: a run without them leaves the directory empty, and
    `run` calls each observer once per finished generation, before the callbacks."""
    monkeypatch.chdir(tmp_path)
    seen: list[tuple[str, int]] = []

    class Recorder:
        def on_generation(self, engine, stats):
            assert engine.stats[-1] is stats
            seen.append(("observer", stats.generation))

    res = Engine(GRAMMAR, SMALL, seed=4).run(
        quartic_fitness,
        observers=[Recorder()],
        callbacks=[lambda _e, s: seen.append(("callback", s.generation))],
    )
    assert list(tmp_path.iterdir()) == []
    assert seen == [(who, g) for g in range(9) for who in ("observer", "callback")]
    assert len(res.stats) == 9


def test_from_state_continues_bit_for_bit():
    full = run_ge(GRAMMAR, SMALL, quartic_fitness, seed=13)
    eng = Engine(GRAMMAR, SMALL, seed=13)
    for _ in range(3):
        eng.tell(quartic_fitness(eng.ask()))
    state = json.loads(json.dumps(eng.state()))  # through JSON, as a checkpoint goes
    again = Engine.from_state(GRAMMAR, SMALL, state, 13).run(quartic_fitness)
    assert (again.best_genome, again.best_fitness, again.total_evaluations) == (
        full.best_genome,
        full.best_fitness,
        full.total_evaluations,
    )
    assert [dataclasses.replace(s, wall_s=0.0) for s in again.stats] == [
        dataclasses.replace(s, wall_s=0.0) for s in full.stats
    ]
    with pytest.raises(InputError, match="different seed"):
        Engine.from_state(GRAMMAR, SMALL, state, 14)
