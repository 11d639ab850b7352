"""`equigait simulate` end to end: real spec, real model, real MuJoCo."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from equigait.anatomy import build_spec
from equigait.anatomy.names import HOOVES
from equigait.cli.main import main
from equigait.optimise.config import TIMESTEP_S
from equigait.optimise.default_walk import default_walk
from equigait.physics.sd_io import save_sd

KEYS = (
    "distance_m",
    "speed_mps",
    "cost_of_transport",
    "stride_length_m",
    "relative_stride_length",
    "duty_factor",
    "duty_factors",
    "footfall_order",
    "tracking_rms_deg",
    "fallen",
    "diverged",
)


def run_json(capsys, *args: str) -> dict:
    code = main(["simulate", "--age", "300", "--cycles", "2", "--json", *args])
    out = capsys.readouterr().out
    assert code == 0, out
    return json.loads(out)


def test_json_metrics_default_and_sd_file_agree(capsys, tmp_path: Path):
    payload = run_json(capsys)
    for key in KEYS:
        assert key in payload, key
    assert set(payload["duty_factors"]) == set(HOOVES)
    assert isinstance(payload["fallen"], bool)
    # the defaults (own mass-scaled gains x the calibrated multipliers) written out as a per-joint
    # file give the same numbers
    w = default_walk(build_spec(300))
    save_sd(tmp_path / "sd.toml", np.asarray(w.kp, float), np.asarray(w.kv, float))
    assert run_json(capsys, "--sd", str(tmp_path / "sd.toml")) == payload
    # the default timestep is the runs' own 1 ms (the base gait is calibrated there), not 2 ms
    assert TIMESTEP_S == 0.001
    assert run_json(capsys, "--timestep", "0.001") == payload
    assert run_json(capsys, "--timestep", "0.002") != payload
    # uniform, much softer joints walk differently
    softer = run_json(capsys, "--kp", "50", "--kv", "5")
    assert softer["tracking_rms_deg"] != payload["tracking_rms_deg"]


def test_table_output_and_bad_input(capsys, tmp_path: Path):
    assert main(["simulate", "--age", "300", "--cycles", "2"]) == 0
    assert "duty_factor" in capsys.readouterr().out
    bad = tmp_path / "sd.toml"
    bad.write_text("[joints.neck]\nk = 1.0\n")
    assert main(["simulate", "--age", "300", "--sd", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "sd.toml" in err and "joints.neck.b" in err and len(err.strip().splitlines()) == 1
    assert main(["simulate", "--age", "300", "--kp", "-3"]) == 2
    assert main(["simulate", "--age", "300", "--cycles", "1"]) == 2
