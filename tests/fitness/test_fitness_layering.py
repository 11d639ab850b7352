"""`equigait.fitness` stays below ge/optimise and off the simulator; its configs travel to workers."""

from __future__ import annotations

import pickle
import subprocess
import sys

from equigait.fitness import GaitFitnessConfig, SDFitnessConfig


def test_imports_only_the_allowed_layers() -> None:
    code = (
        "import sys, equigait.fitness\n"
        "bad = [m for m in sys.modules if m.split('.')[0] == 'mujoco' or m.startswith(('equigait.gait',"
        " 'equigait.ge', 'equigait.optimise', 'equigait.physics.rollout'))]\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_configs_pickle() -> None:
    for cfg in (GaitFitnessConfig(w_footfall=0.2), SDFitnessConfig(w_energy=0.1)):
        assert pickle.loads(pickle.dumps(cfg)) == cfg
