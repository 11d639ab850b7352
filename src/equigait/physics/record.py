"""`--record DIR`: the exact model simulated and every step of the run, for any MuJoCo user.

DIR/model.xml loads in plain MuJoCo (`mujoco.MjModel.from_xml_path`) with the run's timestep,
integrator, friction, friction cone and gains; DIR/trajectory.npz holds `time` (T,), `qpos`
(T, nq), `qvel` (T, nv), `ctrl` (T, nu) and `hoof_force` (T, 4, 3) (world-frame ground reaction
force on each hoof's sole, order LF, RF, LH, RH), sample k at time k dt, up to the end of the
measured window. Setting qpos/qvel of a sample and calling `mj_forward` reproduces every sensor
(with the elliptic cone to its Newton solve's tolerance, ~1e-5 of a contact force: the run had the
solver's warm start, a replay has not), so each metric can be recomputed from the file. Plain
arrays only (no pickle).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from equigait.anatomy import HorseSpec
from equigait.errors import InputError
from equigait.physics.model import build_mjcf
from equigait.physics.rollout import BatchResult
from equigait.physics.sim_config import SimConfig


def write_recording(
    out: Path, spec: HorseSpec, kp: np.ndarray, kv: np.ndarray, config: SimConfig, result: BatchResult
) -> None:
    traj = result.trajectory
    if traj is None:
        raise ValueError("the run was not recorded (record_trajectory=True)")
    try:
        out.mkdir(parents=True, exist_ok=True)
        xml = build_mjcf(
            spec, kp=kp, kv=kv, timestep=config.timestep, friction=config.friction, cone=config.cone
        )
        xml = xml.replace('integrator="implicitfast"', f'integrator="{config.integrator}"')
        (out / "model.xml").write_text(xml, encoding="utf-8")
        n = int(traj.end[0]) + 1
        with (out / "trajectory.npz").open("wb") as f:
            np.savez_compressed(
                f,
                time=traj.time[:n],
                qpos=traj.qpos[0, :n],
                qvel=traj.qvel[0, :n],
                ctrl=traj.ctrl[0, :n],
                hoof_force=traj.hoof_force[0, :n],
            )
        meta = {
            "timestep": config.timestep,
            "integrator": config.integrator,
            "friction": config.friction,
            "cone": config.cone,
            "kick_mps": config.kick_mps,
            "kick_cycle": config.kick_cycle,
            "push_n": config.push_n,
            "push_cycle": config.push_cycle,
            "push_duration_s": config.push_duration_s,
            "window_start_sample": int(traj.start[0]),
            "window_end_sample": int(traj.end[0]),
            "hoof_order": ["LF", "RF", "LH", "RH"],
        }
        (out / "recording.json").write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write the recording: {exc.strerror}", source=str(out)) from None
