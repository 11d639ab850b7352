"""Fig. 4's marker: the s-d constants of a model's runs averaged, then scored once.

For each model, the best per-channel k and b of every sequential run (its `best_sd.toml`, per joint,
reduced to channels by `joint_gains_to_channels`) are averaged, and that one set is scored with the
s-d fitness on the model's base gait, with the evaluator the pipeline itself builds (so the horse,
simulation and fitness settings are exactly the runs').
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from equigait.experiments.collect import RunRecord
from equigait.experiments.layout import run_dir
from equigait.optimise.evaluate import Candidate
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.space import joint_gains_to_channels
from equigait.physics.sd_io import load_sd

SERIES = "sequential"


def averaged_sd_scores(out: Any, records: Sequence[RunRecord]) -> dict[str, dict[str, Any]]:
    scores: dict[str, dict[str, Any]] = {}
    for model in sorted({r.spec.model for r in records}, key=lambda m: (len(m), m)):
        runs = [r for r in records if r.spec.model == model and r.spec.approach == SERIES]
        if not runs:
            continue
        ks, bs = [], []
        for r in runs:
            kp, kv = load_sd(run_dir(out, r.spec) / "best_sd.toml")
            k, b = joint_gains_to_channels(kp.tolist(), kv.tolist())
            ks.append(k)
            bs.append(b)
        k_mean, b_mean = np.mean(ks, axis=0), np.mean(bs, axis=0)
        # Opening a finished run's directory only checks its config; nothing is rerun or rewritten.
        pipe = Pipeline(runs[0].spec.optimise_config(), run_dir(out, runs[0].spec), nthread=1)
        ev = pipe.evaluator("sd", pipe.base_gait, k_mean, b_mean)
        metrics = ev.simulate([Candidate(pipe.base_gait, k_mean, b_mean)]).metrics
        scores[model] = {
            "runs": len(runs),
            "k": k_mean.tolist(),
            "b": b_mean.tolist(),
            "sd_fitness": float(ev.score(metrics)[0]),
        }
    return scores
