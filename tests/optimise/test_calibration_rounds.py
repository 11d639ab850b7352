"""Each calibration round's answer is its final selection's, and the base gait is the best round's."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from equigait.ge import load_params
from equigait.optimise.calibrate import calibrate
from equigait.optimise.calibration_data import data_path
from equigait.optimise.phenotype import gait_of, parse_phenotype


def test_calibration_rounds_take_their_final_selections_answer(tmp_path: Path) -> None:
    params = replace(load_params(data_path("table1.toml")), generations=1, population_size=6, elite_size=1)
    # 2 ms and 3-cycle checks: the round logic does not depend on the timestep
    c = calibrate(tmp_path / "cal", params, rounds=2, cycles=2.0, timestep=0.002, validation_cycles=3.0)
    doc = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    rounds = doc["round_selections"]
    assert [r["round"] for r in rounds] == [1, 2]
    answers = []
    for r in rounds:
        sel = json.loads(
            (
                tmp_path / "cal" / "phases" / f"{r['round'] - 1}_gait_{r['round']}" / "selection.json"
            ).read_text()
        )
        assert sel["validation_cycles"] == 3.0
        # the friction, the kicks, the pushes and the 1 ms and 0.5 ms timesteps were all asked
        assert len(sel["conditions"]) == 7
        pick = sel["candidates"][sel["chosen_rank"]]
        assert r["walks"] == pick["walks_validation"]
        assert r["conditions_passed"] == sum(bool(x) for x in pick["conditions_passed"])
        assert r["fitness"] == pick["fitness"] == sel["outcome"]["best_fitness"]
        answers.append(
            (
                (0 if r["walks"] else 1),
                -r["conditions_passed"],
                r["fitness"],
                sel["outcome"]["best_phenotype"],
            )
        )
    best = min(answers)
    assert c.best_fitness == best[2] == doc["best_fitness"]
    ph = parse_phenotype(best[3])
    assert c.base_gait.curves == gait_of(ph, limb_phases=c.base_gait.limb_phases).curves
