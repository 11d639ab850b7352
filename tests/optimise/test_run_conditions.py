"""Run conditions of OptimiseConfig and HerdConfig: scoring on several floors (a walk should need
neither sliding hooves nor more grip than a field gives) and from several starts (a walk selected
from one start can fall from another), and the physics timestep."""

from __future__ import annotations

import json
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from equigait.cli.options import parse_frictions, parse_start_ramps
from equigait.errors import InputError
from equigait.ge import Engine, load_params, parse_grammar
from equigait.optimise.calibration_data import (
    calibration_fingerprint,
    data_path,
    load_base_gait,
    load_base_range,
)
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.default_walk import default_walk
from equigait.optimise.grammar_writer import gait_grammar
from equigait.optimise.lockstep import Lockstep
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.space import gait_space, joint_gains_to_channels

CAL = calibration_fingerprint(load_base_range(), load_base_gait())  # the shipped calibration's


def _params():  # type: ignore[no-untyped-def]
    return replace(load_params(data_path("table1.toml")), generations=1, population_size=8, elite_size=1)


def test_score_frictions_are_configuration_that_old_run_folders_do_not_see() -> None:
    off = OptimiseConfig(age_days=365.0, params=_params())
    on = replace(off, score_frictions=(0.6, 1.2))
    assert "score_frictions" not in off.to_json()  # older config.json files still match
    assert on.to_json()["score_frictions"] == (0.6, 1.2)
    assert OptimiseConfig.from_json(json.loads(json.dumps(on.to_json()))) == on
    # each floor is checked once by the final selection (0.6 is already its low-friction condition)
    frictions = [c["friction"] for c in on.selection_conditions() if "friction" in c]
    assert frictions == [0.6, 1.2]
    assert [c["friction"] for c in off.selection_conditions() if "friction" in c] == [0.6]
    with pytest.raises(InputError, match="--score-frictions"):
        replace(off, score_frictions=(-1.0,))
    assert parse_frictions("0.6,1.2") == (0.6, 1.2) and parse_frictions(None) == ()
    with pytest.raises(InputError, match="--score-frictions"):
        parse_frictions("0.6;1.2")


def test_a_candidate_scores_its_worst_floor() -> None:
    cfg = OptimiseConfig(age_days=365.0, params=_params(), cycles=4.0, score_frictions=(0.8, 1.2))
    pipe = Pipeline(cfg, Path(tempfile.mkdtemp()) / "run")
    gait = pipe.base_gait
    walk = default_walk(pipe.spec)  # the calibrated gains the default walk walks with
    k, b = joint_gains_to_channels(walk.kp, walk.kv)
    fitness = pipe.evaluator("gait", gait, k, b)
    phenotypes = Engine(parse_grammar(gait_grammar(gait_space(gait))), cfg.params, seed=3).ask()[:4]
    scores = np.array(fitness(phenotypes))
    cands = [fitness.candidate(p) for p in phenotypes]
    nominal = fitness.score(fitness.simulate(cands).metrics)  # SimConfig's own floor, 0.8
    grip = fitness.score(fitness.simulate(cands, sim_config=replace(fitness.sim, friction=1.2)).metrics)
    np.testing.assert_array_equal(scores, np.maximum(nominal, grip))
    assert np.any(grip > nominal)  # the grippier floor is a different, here harder, test
    plain = replace(fitness, score_frictions=())
    np.testing.assert_array_equal(np.array(plain(phenotypes)), nominal)


def test_score_start_ramps_are_configuration_that_old_run_folders_do_not_see() -> None:
    off = OptimiseConfig(age_days=365.0, params=_params())
    on = replace(off, score_start_ramps=(0.5, 1.0, 1.5))
    assert "score_start_ramps" not in off.to_json()  # older config.json files still match
    assert on.to_json()["score_start_ramps"] == (0.5, 1.0, 1.5)
    assert OptimiseConfig.from_json(json.loads(json.dumps(on.to_json()))) == on
    # the final selection checks each start once: 1 is already its slow start, 0.5 the searches' own
    ramps = [c["ramp_cycles"] for c in on.selection_conditions() if "ramp_cycles" in c]
    assert ramps == [0.25, 1.0, 1.5]
    assert [c["ramp_cycles"] for c in off.selection_conditions() if "ramp_cycles" in c] == [0.25, 1.0]
    with pytest.raises(InputError, match="--score-start-ramps"):
        replace(off, score_start_ramps=(3.5,))  # measured from cycle 4: past the search's 4 cycles
    assert parse_start_ramps("0.5,1", "--score-start-ramps") == (0.5, 1.0)
    with pytest.raises(InputError, match="--score-start-ramps"):
        parse_start_ramps("0.5;1", "--score-start-ramps")


def test_a_candidate_scores_its_worst_start() -> None:
    """Each start is measured over as many cycles as the searches' own (a 1-cycle ramp: measured from
    1.5 cycles, run to 4.5); the candidate scores the worse of its runs, in the lockstep as alone;
    with floors too, every floor from every start."""
    cfg = OptimiseConfig(age_days=365.0, params=_params(), cycles=4.0, score_start_ramps=(0.5, 1.0))
    pipe = Pipeline(cfg, Path(tempfile.mkdtemp()) / "run")
    walk = default_walk(pipe.spec)
    k, b = joint_gains_to_channels(walk.kp, walk.kv)
    fitness = pipe.evaluator("gait", pipe.base_gait, k, b)
    own, slow = fitness.scored_sims()
    assert own == fitness.sim  # the searches' start (0.5 cycle) is the nominal run itself
    assert (slow.ramp_cycles, slow.warmup_cycles, slow.cycles) == (1.0, 1.5, 4.5)
    phenotypes = Engine(parse_grammar(gait_grammar(gait_space(pipe.base_gait))), cfg.params, seed=3).ask()[:4]
    scores = np.array(fitness(phenotypes))
    cands = [fitness.candidate(p) for p in phenotypes]
    nominal = fitness.score(fitness.simulate(cands).metrics)
    late = fitness.score(fitness.simulate(cands, sim_config=slow).metrics)
    np.testing.assert_array_equal(scores, np.maximum(nominal, late))
    assert np.any(late != nominal)  # the slower start is another run, not the same one
    np.testing.assert_array_equal(np.array(replace(fitness, score_start_ramps=())(phenotypes)), nominal)
    np.testing.assert_array_equal(np.array(Lockstep(1).evaluate(fitness, phenotypes)), scores)
    both = replace(fitness, score_frictions=(0.8, 1.2))
    runs = [(s.friction, s.ramp_cycles, s.cycles) for s in both.scored_sims()]
    assert runs == [(0.8, 0.5, 4.0), (0.8, 1.0, 4.5), (1.2, 0.5, 4.0), (1.2, 1.0, 4.5)]


def test_run_timestep_is_configuration_that_old_run_folders_do_not_see() -> None:
    """`--timestep`: runs are at 1 ms, recorded in config.json; a config.json without the setting (every
    run before it) reads back as the 2 ms it ran at, and 2 ms is left out, so those folders resume
    with `--timestep 0.002`. The final selection asks the same walk only at its timesteps finer than
    the run's."""
    new = OptimiseConfig(age_days=365.0, params=_params(), cycles=4.0)
    assert new.timestep == 0.001 and new.to_json()["timestep"] == 0.001
    assert OptimiseConfig.from_json(new.to_json()) == new
    assert new.finer_timesteps() == (0.0005,)
    old = replace(new, timestep=0.002)
    assert "timestep" not in old.to_json() and old.finer_timesteps() == (0.001, 0.0005)
    legacy = {k: v for k, v in new.to_json().items() if k != "timestep"}  # a config.json of before
    assert OptimiseConfig.from_json(legacy).timestep == 0.002
    with pytest.raises(InputError, match="--timestep"):
        replace(new, timestep=0.5)


def test_hind_load_term_is_configuration_that_old_run_folders_do_not_see(tmp_path: Path) -> None:
    """The gait fitness's hind-load term (2026-12-23): off, it is left out of config.json, so
    every run folder made before it still reads back as made without it; on (the default since the
    base gait was calibrated with it), it is recorded, and a folder made without it refuses to
    resume under it."""
    from equigait.fitness import GaitFitnessConfig
    from equigait.optimise.rundir import RunDir

    default = OptimiseConfig(age_days=365.0, params=_params(), cycles=4.0)
    assert default.gait_fitness.w_hind_load == 0.5
    assert json.loads(json.dumps(default.to_json()))["gait_fitness"]["w_hind_load"] == 0.5
    off = replace(default, gait_fitness=GaitFitnessConfig(w_hind_load=0.0))
    doc = json.loads(json.dumps(off.to_json()))
    assert "w_hind_load" not in doc["gait_fitness"] and "hind_load_n_per_kg" not in doc["gait_fitness"]
    assert OptimiseConfig.from_json(doc) == off
    on = replace(off, gait_fitness=GaitFitnessConfig(w_hind_load=0.5, hind_load_n_per_kg=5.0))
    on_doc = json.loads(json.dumps(on.to_json()))
    assert (
        on_doc["gait_fitness"]["w_hind_load"] == 0.5 and on_doc["gait_fitness"]["hind_load_n_per_kg"] == 5.0
    )
    assert OptimiseConfig.from_json(on_doc) == on
    folder = tmp_path / "old"
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps(doc))
    RunDir(folder).prepare(off, calibration=CAL)  # resumes under its own fitness
    with pytest.raises(InputError, match="another configuration.*gait_fitness"):
        RunDir(folder).prepare(on, calibration=CAL)


def test_herd_hands_its_timestep_to_every_horse(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from equigait.herd import HerdConfig
    from equigait.herd.config import check_out_dir

    fine = HerdConfig(count=2, ages=(300.0, 400.0))
    assert {fine.optimise_config(h).timestep for h in fine.horses()} == {0.001}
    assert fine.to_json()["timestep"] == 0.001
    old = HerdConfig(count=2, ages=(300.0, 400.0), timestep=0.002)
    assert "timestep" not in old.to_json()  # herds made before the option resume with --timestep 0.002
    check_out_dir(tmp_path / "h0", old)
    with pytest.raises(InputError, match="another configuration.*timestep"):
        check_out_dir(tmp_path / "h0", fine)


def test_experiment_runs_carry_their_timestep_and_old_manifests_read_as_2_ms() -> None:
    from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs

    spec = run_specs(ExperimentConfig(runs=1, models=("I",), approaches=("sequential",)))[0]
    assert spec.timestep == 0.001 and spec.optimise_config().timestep == 0.001
    assert spec.to_json()["timestep"] == 0.001 and RunSpec.from_json(spec.to_json()) == spec
    old = replace(spec, timestep=0.002)
    assert "timestep" not in old.to_json()  # as manifest.json held it before the option
    assert RunSpec.from_json(old.to_json()).optimise_config().timestep == 0.002
    with pytest.raises(InputError, match="ExperimentConfig.timestep"):
        ExperimentConfig(timestep=1.0)


def test_selection_size_is_configuration_that_old_run_folders_read_as_8(tmp_path: Path) -> None:
    """`--selection-candidates` (24 by default): recorded in config.json, herd_config.json and
    manifest.json; a file without it (every run, herd and experiment before the option) reads back as
    the 8 candidates it checked, so a resumed run selects from the candidates it began with."""
    from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
    from equigait.herd import HerdConfig
    from equigait.herd.config import check_out_dir

    new = OptimiseConfig(age_days=365.0, params=_params())
    assert new.selection_candidates == 24 and new.to_json()["selection_candidates"] == 24
    assert OptimiseConfig.from_json(json.loads(json.dumps(new.to_json()))) == new
    legacy = {k: v for k, v in new.to_json().items() if k != "selection_candidates"}
    assert OptimiseConfig.from_json(legacy).selection_candidates == 8
    assert "selection_candidates" not in replace(new, selection_candidates=8).to_json()
    # likewise the walk checks the selection counts: on, written; a config.json without it, off
    assert new.selection_walk_checks and new.to_json()["selection_walk_checks"] is True
    old = {k: v for k, v in legacy.items() if k != "selection_walk_checks"}
    assert OptimiseConfig.from_json(old).selection_walk_checks is False
    assert "selection_walk_checks" not in replace(new, selection_walk_checks=False).to_json()
    with pytest.raises(InputError, match="--selection-walk-checks"):
        replace(new, selection_walk_checks=1)  # type: ignore[arg-type]
    for bad in (0, -3, 2.5, True):
        with pytest.raises(InputError, match="--selection-candidates"):
            replace(new, selection_candidates=bad)

    herd = HerdConfig(count=2, ages=(300.0, 400.0), selection_candidates=5)
    assert {herd.optimise_config(h).selection_candidates for h in herd.horses()} == {5}
    old_herd = replace(herd, selection_candidates=8, selection_walk_checks=False)
    assert (
        "selection_candidates" not in old_herd.to_json() and "selection_walk_checks" not in old_herd.to_json()
    )
    assert not any(old_herd.optimise_config(h).selection_walk_checks for h in old_herd.horses())
    check_out_dir(tmp_path / "h0", old_herd)
    with pytest.raises(InputError, match="another configuration.*selection_candidates"):
        check_out_dir(tmp_path / "h0", replace(herd, selection_candidates=24))
    with pytest.raises(InputError, match="HerdConfig.selection_candidates"):
        replace(herd, selection_candidates=0)

    spec = run_specs(
        ExperimentConfig(runs=1, models=("I",), approaches=("sequential",), selection_candidates=6)
    )[0]
    assert spec.optimise_config().selection_candidates == 6 and RunSpec.from_json(spec.to_json()) == spec
    assert RunSpec.from_json(replace(spec, selection_candidates=8).to_json()).selection_candidates == 8
    assert spec.selection_walk_checks and spec.to_json()["selection_walk_checks"] is True
    old_spec = RunSpec.from_json(replace(spec, selection_walk_checks=False).to_json())
    assert old_spec.optimise_config().selection_walk_checks is False
    with pytest.raises(InputError, match="ExperimentConfig.selection_candidates"):
        ExperimentConfig(selection_candidates=0)


def test_other_starts_are_selection_conditions_that_old_run_folders_do_not_see(tmp_path: Path) -> None:
    """`selection_start_ramps` (0.25 and 1 cycle): the final selection also starts each candidate
    from standing over each ramp (measured from ramp + 0.5); recorded in config.json, herd_config.json
    and manifest.json, and a file without it (every run, herd and experiment before the setting) reads
    back as none, so a resumed run selects as it began."""
    from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
    from equigait.herd import HerdConfig
    from equigait.herd.config import check_out_dir

    new = OptimiseConfig(age_days=365.0, params=_params())
    assert new.selection_start_ramps == (0.25, 1.0)
    starts = [c for c in new.selection_conditions() if "ramp_cycles" in c]
    assert starts == [{"ramp_cycles": 0.25, "warmup_cycles": 1.0}, {"ramp_cycles": 1.0, "warmup_cycles": 1.5}]
    assert new.to_json()["selection_start_ramps"] == (0.25, 1.0)
    assert OptimiseConfig.from_json(json.loads(json.dumps(new.to_json()))) == new
    legacy = {k: v for k, v in new.to_json().items() if k != "selection_start_ramps"}
    old = OptimiseConfig.from_json(legacy)
    assert old.selection_start_ramps == () and not any("ramp_cycles" in c for c in old.selection_conditions())
    assert "selection_start_ramps" not in old.to_json()
    for bad in (-0.1, 19.5, 1):  # negative, no measured cycle left, not a float
        with pytest.raises(InputError, match="--selection-start-ramps"):
            replace(new, selection_start_ramps=(bad,))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="at most 4"):
        replace(new, selection_start_ramps=(0.1, 0.2, 0.3, 0.4, 0.6))

    herd = HerdConfig(count=2, ages=(300.0, 400.0))
    assert {herd.optimise_config(h).selection_start_ramps for h in herd.horses()} == {(0.25, 1.0)}
    assert herd.to_json()["selection_start_ramps"] == [0.25, 1.0]
    old_herd = replace(herd, selection_start_ramps=())
    assert "selection_start_ramps" not in old_herd.to_json()
    check_out_dir(tmp_path / "h0", old_herd)
    with pytest.raises(InputError, match="another configuration.*selection_start_ramps"):
        check_out_dir(tmp_path / "h0", herd)

    spec = run_specs(ExperimentConfig(runs=1, models=("I",), approaches=("sequential",)))[0]
    assert spec.optimise_config().selection_start_ramps == (0.25, 1.0)
    assert RunSpec.from_json(json.loads(json.dumps(spec.to_json()))) == spec
    doc = {k: v for k, v in spec.to_json().items() if k != "selection_start_ramps"}
    assert RunSpec.from_json(doc).optimise_config().selection_start_ramps == ()


def test_a_start_passes_the_selection_as_the_same_walk_where_old_folders_asked_a_stand(
    tmp_path: Path,
) -> None:
    """`selection_start_same_walk` (2026-12-25): another start passes the final selection when the
    candidate walks the same walk from it, as the walk checks' start checks ask. Recorded where there
    are other starts; a file with ramps and without it (made 2026-12-24, when a start that stood
    passed) reads back as False, so a resumed run selects as it began; without ramps it is not
    written (it changes nothing), so older folders still match."""
    from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
    from equigait.herd import HerdConfig
    from equigait.herd.config import check_out_dir
    from equigait.optimise.rundir import RunDir

    new = OptimiseConfig(age_days=365.0, params=_params())
    assert new.selection_start_same_walk and new.to_json()["selection_start_same_walk"] is True
    assert OptimiseConfig.from_json(json.loads(json.dumps(new.to_json()))) == new
    day_before = {k: v for k, v in new.to_json().items() if k != "selection_start_same_walk"}
    stood = OptimiseConfig.from_json(json.loads(json.dumps(day_before)))
    assert stood == replace(new, selection_start_same_walk=False)
    one_start = replace(new, selection_start_ramps=())
    assert "selection_start_same_walk" not in one_start.to_json()
    assert OptimiseConfig.from_json(json.loads(json.dumps(one_start.to_json()))) == one_start
    # the searches' scored starts are the selection's other starts too, so the rule is kept for them
    scored = replace(one_start, score_start_ramps=(0.5, 1.0), selection_start_same_walk=False)
    assert [c["ramp_cycles"] for c in scored.selection_conditions() if "ramp_cycles" in c] == [1.0]
    assert OptimiseConfig.from_json(json.loads(json.dumps(scored.to_json()))) == scored
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps(day_before))
    RunDir(folder).prepare(stood, calibration=CAL)  # resumes with --no-selection-start-same-walk
    with pytest.raises(InputError, match="another configuration.*selection_start_same_walk"):
        RunDir(folder).prepare(new, calibration=CAL)

    herd = HerdConfig(count=2, ages=(300.0, 400.0))
    assert {herd.optimise_config(h).selection_start_same_walk for h in herd.horses()} == {True}
    assert herd.to_json()["selection_start_same_walk"] is True
    old_herd = replace(herd, selection_start_same_walk=False)
    assert "selection_start_same_walk" not in old_herd.to_json()
    assert "selection_start_same_walk" not in replace(herd, selection_start_ramps=()).to_json()
    check_out_dir(tmp_path / "h0", old_herd)
    with pytest.raises(InputError, match="another configuration.*selection_start_same_walk"):
        check_out_dir(tmp_path / "h0", herd)

    experiment = ExperimentConfig(runs=1, models=("I",), approaches=("sequential",))
    assert experiment.to_json()["selection_start_same_walk"] is True
    assert "selection_start_same_walk" not in replace(experiment, selection_start_ramps=()).to_json()
    spec = run_specs(experiment)[0]
    assert spec.optimise_config().selection_start_same_walk
    assert RunSpec.from_json(json.loads(json.dumps(spec.to_json()))) == spec
    doc = {k: v for k, v in spec.to_json().items() if k != "selection_start_same_walk"}
    assert not RunSpec.from_json(doc).optimise_config().selection_start_same_walk
