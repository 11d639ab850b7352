"""Turn a finished optimise run directory into an exportable run: `model.xml` + `motion.npz`.

`prepare_run` re-simulates the run's best gait with its best spring-damper gains over the run's
validation cycles (the same simulation the pipeline's validation check ran, so the metrics match
`result.json["validation"]`), records the joint positions, takes the last whole cycle (the most
settled one, after the start-up ramp and warm-up) as a looping `Motion` and writes the model and
the motion next to the run's other files. `equigait export RUN` and `equigait render RUN` read them.

It is idempotent: the motion's metadata carries a digest of the files it was made from, and a run
whose model.xml and motion.npz match that digest is left as it is.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from equigait.errors import EquigaitError, InputError
from equigait.export.motion import Motion, motion_from_qpos
from equigait.export.motion_io import MODEL_FILE, MOTION_FILE, load_motion, save_motion
from equigait.gait.io import load_gait
from equigait.io import atomic_write_text
from equigait.optimise.config import LEGACY_TIMESTEP_S
from equigait.optimise.horse import HorseRef
from equigait.physics.model import GRAVITY, build_mjcf
from equigait.physics.rollout import simulate
from equigait.physics.sd_io import load_sd
from equigait.physics.sim_config import LEGACY_CONE, SimConfig

# Files of a finished run the delivery is made from.
SOURCES = ("config.json", "result.json", "best_gait.toml", "best_sd.toml")
# What of them the digest covers: the whole files that determine the motion (horse, seed and sim
# settings; gait; spring-dampers), and of result.json only the fields the delivery reads. Never
# result.json whole: its wall times differ between two identical runs, so they would never export
# identical files.
DIGEST_FILES = ("config.json", "best_gait.toml", "best_sd.toml")
DIGEST_RESULT_KEYS = ("validation_cycles", "gait_fitness")
DELIVERY_VERSION = 2  # bump when the delivered motion changes for the same run (2: content digest)
FPS = 30.0


def default_horse_id(age_days: float) -> str:
    return f"horse_{age_days:g}d"


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read {path.name}: {exc.strerror}", source=str(path)) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"line {exc.lineno}: not valid JSON ({exc.msg})", source=str(path)) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", source=str(path)) from None
    if not isinstance(data, dict):
        raise InputError("expected a JSON object", source=str(path))
    return data


def source_digest(run_dir: Path, horse_id: str) -> str:
    """SHA-256 of what determines the delivered motion and its metadata (see DIGEST_FILES)."""
    h = hashlib.sha256(f"equigait-delivery-{DELIVERY_VERSION}\0{horse_id}\0".encode())
    for name in DIGEST_FILES:
        h.update(name.encode() + b"\0" + (run_dir / name).read_bytes() + b"\0")
    result = _read_json(run_dir / "result.json")
    used = {k: result.get(k) for k in DIGEST_RESULT_KEYS}
    h.update(b"result.json\0" + json.dumps(used, sort_keys=True).encode() + b"\0")
    return h.hexdigest()


def is_prepared(run_dir: str | Path, horse_id: str | None = None) -> bool:
    """Whether model.xml and motion.npz exist and were made from the run's current files."""
    run = Path(run_dir)
    if not all((run / n).is_file() for n in (*SOURCES, MODEL_FILE, MOTION_FILE)):
        return False
    hid = horse_id or default_horse_id(float(_read_json(run / "config.json")["age_days"]))
    try:
        meta = load_motion(run / MOTION_FILE).metadata
    except InputError:
        return False  # a motion file cut short by a kill: made again
    return bool(meta.get("source_digest") == source_digest(run, hid))


WALK_KEYS = (
    "planted_duty_factors",
    "slip_per_stance_m",
    "touchdowns_per_cycle",
    "peak_hoof_load_n_per_kg",
    "lateral_drift_m",
    "heading_change_deg",
    "crab_angle_deg",
    "positive_work_cot",
    "mechanical_power_w_per_kg",
)


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def horse_metadata(
    horse: HorseRef, config: dict[str, Any], result: dict[str, Any], metrics: dict[str, Any], horse_id: str
) -> dict[str, Any]:
    """What a delivered horse carries: who it is, its body, and how its validation walk went."""
    spec = horse.spec()
    speed = float(metrics["speed_mps"])
    return {
        "horse_id": horse_id,
        "age_days": spec.age_days,
        "breed": spec.breed,
        "mass_kg": spec.mass_kg,
        "hip_height_m": spec.hip_height_m,
        "withers_height_m": spec.withers_height_m,
        "body_length_m": spec.body_length_m,
        "stance_width_m": 2.0 * spec.stance_half_width_m,
        "conformation": dict(spec.conformation),
        "seed": int(config["seed"]),
        "approach": config.get("approach"),
        "optimiser": config.get("optimiser"),
        "mean_speed_mps": speed,
        "cost_of_transport": _finite_or_none(float(metrics["cost_of_transport"])),
        "duty_factors": metrics["duty_factors"],
        "footfall_phases": metrics["footfall_phases"],
        "footfall_order": metrics["footfall_order"],
        # credible-walk measures of the validation walk (definitions: physics/walk_metrics.py)
        **{key: metrics[key] for key in WALK_KEYS if key in metrics},
        "froude": speed**2 / (GRAVITY * spec.hip_height_m),
        "fallen": bool(metrics["fallen"]),
        "diverged": bool(metrics["diverged"]),
        "gait_fitness": result.get("gait_fitness"),
        "validation_cycles": float(result["validation_cycles"]),
    }


def record_motion(run_dir: str | Path, horse_id: str | None = None) -> tuple[str, Motion, dict[str, Any]]:
    """(MJCF text, one steady-state cycle, validation metrics) of a finished run, simulated afresh."""
    run = Path(run_dir)
    for name in SOURCES:
        if not (run / name).is_file():
            raise InputError(
                f"no {name}: not a finished optimise run (rerun `equigait optimise` with the same options "
                "to finish it)",
                source=str(run),
            )
    config = _read_json(run / "config.json")
    result = _read_json(run / "result.json")
    conformation = config.get("conformation") or {}
    horse = HorseRef(float(config["age_days"]), tuple(sorted(conformation.items())), config.get("breed_file"))
    hid = horse_id or default_horse_id(horse.age_days)
    spec = horse.spec()
    gait = load_gait(run / "best_gait.toml")
    kp, kv = load_sd(run / "best_sd.toml")
    # the run's own timestep and cone (config.json leaves out the 2 ms and the pyramidal cone of runs
    # made before the settings)
    sim = SimConfig(
        cycles=float(result["validation_cycles"]),
        timestep=float(config.get("timestep", LEGACY_TIMESTEP_S)),
        cone=str(config.get("cone", LEGACY_CONE)),
        nthread=1,
        frame_rate=FPS,
    )
    res = simulate(spec, [gait], kp[None], kv[None], sim, record_qpos=True)
    assert res.qpos is not None and res.frame_times is not None and res.frames_valid is not None
    n = int(res.frames_valid[0])
    times, qpos = res.frame_times[:n], res.qpos[0, :n]
    metrics = res.metrics.candidate(0)
    if not np.all(np.isfinite(qpos)):
        raise EquigaitError(f"{run}: the best gait's simulation diverged (non-finite joint positions)")
    mjcf = build_mjcf(spec, kp=kp, kv=kv, timestep=sim.timestep, cone=sim.cone)
    model = mujoco.MjModel.from_xml_string(mjcf)
    # The last whole cycle: the most settled one, after the start-up ramp and the warm-up cycles
    # (the validation run is at least 2 cycles long).
    start = float(times[-1] - gait.period_s)
    meta = horse_metadata(horse, config, result, metrics, hid)
    motion = motion_from_qpos(model, times, qpos, gait.period_s, fps=FPS, start_s=start, metadata=meta)
    return mjcf, motion, metrics


def prepare_run(run_dir: str | Path, *, horse_id: str | None = None) -> Path:
    """Write model.xml and motion.npz into a finished optimise run directory (skipped if up to date).

    horse_id names the horse in the exported files (default `horse_<age>d`). Returns the run dir.
    """
    run = Path(run_dir)
    if is_prepared(run, horse_id):
        return run
    mjcf, motion, _ = record_motion(run, horse_id)
    hid = str(motion.metadata["horse_id"])
    motion = replace(motion, metadata={**motion.metadata, "source_digest": source_digest(run, hid)})
    # Model first, motion last: the motion's digest is what marks the pair as complete.
    atomic_write_text(run / MODEL_FILE, mjcf)
    tmp = run / (MOTION_FILE + ".tmp")
    save_motion(tmp, motion)
    os.replace(tmp, run / MOTION_FILE)
    return run
