"""Reproduce the paper's experiments (Sections 6-7, Figs. 3-5) with statistics and a report.

`equigait experiment paper` runs every (model, approach, run) of a design as its own resumable
optimisation-pipeline run, then writes `all_generations.csv`, the figures, `summary.json` and a
self-contained `report.html`. See README.md in this folder for the design, the choices and how
to run the paper scale on a Ray cluster.
"""

from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
from equigait.experiments.models import MODELS, ModelInfo, model_info
from equigait.experiments.runner import run_experiment

__all__ = ["MODELS", "ExperimentConfig", "ModelInfo", "RunSpec", "model_info", "run_experiment", "run_specs"]
