"""The start from standing: which side steps first sets the early duty factors, and it passes.

The horse is mirror-symmetric and the gait plays one curve per limb pair, so swapping the limb
phases of the left and right side (the right side starting first) mirrors every per-hoof figure.
A walk measured from cycle 1 carries the start's asymmetry (on the adult's default walk the left
fore's duty factor is 0.018 below the right fore's over cycles 1-11); after five start-up cycles the
two agree (bench/start_up.py, bench/results/start_up_2026-12-24.md). Those figures are the default
walk of the calibration shipped until 2026-12-24, pinned in tests/data/calibration_aefa186 (today's
faster walk keeps 0.006 of it at 2 ms: bench/results/lever_search_2026-12-24.md).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from equigait.anatomy import build_spec
from equigait.cli.main import main
from equigait.optimise.default_walk import default_walk
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig

AGE = 10000.0
PINNED = Path(__file__).resolve().parents[1] / "data" / "calibration_aefa186"
MIRROR = {"LH": 0.5, "LF": 0.75, "RH": 0.0, "RF": 0.25}


def per_hoof(d: dict[str, float]) -> np.ndarray:
    return np.array([d[h] for h in ("LF", "RF", "LH", "RH")])


@pytest.fixture(scope="module")
def runs():  # type: ignore[no-untyped-def]
    spec = build_spec(AGE)
    w = default_walk(
        spec, base_gait_file=PINNED / "base_gait.toml", base_range_file=PINNED / "sd_base_range.toml"
    )
    mirrored = replace(w.gait, limb_phases=MIRROR)
    out = {}
    for name, gait, warmup in (("early", w.gait, 1.0), ("mirror", mirrored, 1.0), ("settled", w.gait, 5.0)):
        cfg = SimConfig(cycles=warmup + 10.0, warmup_cycles=warmup, timestep=0.002)
        out[name] = simulate(spec, [gait], w.kp[None], w.kv[None], cfg).metrics.candidate(0)
    return out


def test_the_mirrored_start_mirrors_every_hoof(runs) -> None:  # type: ignore[no-untyped-def]
    early, mirror = runs["early"], runs["mirror"]
    assert not early["fallen"] and not mirror["fallen"]
    swap = [1, 0, 3, 2]  # LF, RF, LH, RH -> RF, LF, RH, LH
    for key in ("duty_factors", "planted_duty_factors"):
        a, b = per_hoof(early[key]), per_hoof(mirror[key])
        np.testing.assert_allclose(b, a[swap], atol=1e-6)
    assert mirror["lateral_drift_m"] == pytest.approx(-early["lateral_drift_m"], abs=1e-6)
    assert mirror["speed_mps"] == pytest.approx(early["speed_mps"], rel=1e-9)


def test_the_start_asymmetry_is_gone_after_five_cycles(runs) -> None:  # type: ignore[no-untyped-def]
    early, settled = (per_hoof(runs[k]["duty_factors"]) for k in ("early", "settled"))
    assert early[1] - early[0] > 0.01  # the left fore, second to land, stands shorter at first
    assert abs(settled[1] - settled[0]) < 0.003 and abs(settled[3] - settled[2]) < 0.003
    assert runs["settled"]["speed_mps"] > runs["early"]["speed_mps"]  # the start's acceleration is out


def test_simulate_measures_after_the_warmup_it_is_given(capsys) -> None:  # type: ignore[no-untyped-def]
    argv = ["simulate", "--age", str(AGE), "--timestep", "0.002", "--json"]
    assert main([*argv, "--cycles", "15", "--warmup", "5"]) == 0
    got = json.loads(capsys.readouterr().out)
    spec = build_spec(AGE)
    w = default_walk(spec)  # simulate plays the shipped calibration's default walk
    cfg = SimConfig(cycles=15.0, warmup_cycles=5.0, timestep=0.002)
    settled = simulate(spec, [w.gait], w.kp[None], w.kv[None], cfg).metrics.candidate(0)
    assert got["duty_factors"] == pytest.approx(settled["duty_factors"], rel=1e-12)
    assert got["speed_mps"] == pytest.approx(settled["speed_mps"], rel=1e-12)
    # the ramp is start-up, and a window must remain: one line naming the flag, exit 2
    for bad in ("0.2", "15", "nan"):
        assert main([*argv, "--cycles", "15", "--warmup", bad]) == 2
        err = capsys.readouterr().err
        assert "--warmup" in err and len(err.strip().splitlines()) == 1
