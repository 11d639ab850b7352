"""`equigait herd` end to end on real simulations: the manifest, the files, and what they hold."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from equigait.anatomy import CONFORMATION_KEYS, names
from equigait.cli.main import main
from equigait.export.axes import vec_to_y_up
from equigait.export.motion_io import load_run
from equigait.gait.io import load_gait
from equigait.herd import DEFAULT_VARIATION, sample_herd
from equigait.optimise.horse import HorseRef
from equigait.physics.rollout import simulate
from equigait.physics.sd_io import load_sd
from equigait.physics.sim_config import SimConfig
from equigait.viewer import load_manifest
from export.gltf_check import validate

from .conftest import HERD_ARGS

ENTRY_FIELDS = (
    "id", "age_days", "dimensions", "mass_kg", "seed", "speed_mps", "mean_speed_mps", "cost_of_transport",
    "duty_factors", "footfall_phases", "loop_closure_error", "fallen", "files",
)  # fmt: skip


def _run_dir(herd_dir: Path, entry: dict) -> Path:
    return herd_dir / entry["run_dir"]


def test_manifest_lists_every_horse_consistent_with_its_run(herd_dir: Path, manifest: dict) -> None:
    assert load_manifest(herd_dir / "herd.json") == manifest  # the viewer accepts it
    assert manifest["count"] == 3 and manifest["seed"] == 7 and manifest["complete"] is True
    horses = manifest["horses"]
    assert [h["index"] for h in horses] == [0, 1, 2]
    assert len({h["age_days"] for h in horses}) == 3 and len({h["seed"] for h in horses}) == 3
    for h in horses:
        missing = [f for f in ENTRY_FIELDS if f not in h]
        assert not missing, missing
        assert 120 <= h["age_days"] <= 1500
        run = _run_dir(herd_dir, h)
        result = json.loads((run / "result.json").read_text())
        config = json.loads((run / "config.json").read_text())
        val = result["validation"]
        assert config["age_days"] == h["age_days"] and config["seed"] == h["seed"]
        assert config["conformation"] == h["dimensions"]["conformation"]
        assert set(h["dimensions"]["conformation"]) == set(CONFORMATION_KEYS)
        assert h["mass_kg"] == pytest.approx(result["mass_kg"], rel=1e-12)
        assert h["dimensions"]["hip_height_m"] == pytest.approx(result["hip_height_m"], rel=1e-12)
        # the recorded walk is the run's validation simulation, re-run: the same numbers exactly
        assert h["mean_speed_mps"] == val["speed_mps"]
        assert h["cost_of_transport"] == val["cost_of_transport"]
        assert h["duty_factors"] == val["duty_factors"] and set(h["duty_factors"]) == set(names.HOOVES)
        assert h["footfall_phases"] == val["footfall_phases"]
        assert h["fallen"] == val["fallen"]
        assert h["gait_fitness"] == result["gait_fitness"]
        assert math.isfinite(h["speed_mps"]) and h["loop_closure_error"] >= 0
        assert set(h["files"]) == {"glb", "bvh", "bvh_root_motion", "csv"}
        for fmt, rel in h["files"].items():
            stem = f"{h['id']}_root_motion" if fmt == "bvh_root_motion" else h["id"]
            assert (herd_dir / rel).is_file() and Path(rel).stem == stem


def test_glb_files_pass_the_khronos_validator(herd_dir: Path, manifest: dict) -> None:
    paths = [herd_dir / h["files"]["glb"] for h in manifest["horses"]]
    for report in validate(*paths):
        issues = report["issues"]
        assert issues["numErrors"] == 0, issues["messages"]
        assert issues["numWarnings"] == 0, issues["messages"]


def _bvh_hinge_angles(path: Path, model) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    """Per hinge: its angle (rad) per frame, read back by bvhio as the rotation of the joint's body
    about the hinge axis (bodies are parallel to their parents when standing, so that is q)."""
    # Only the BVH check needs bvhio: imported here so the other herd tests never skip with it.
    bvhio = pytest.importorskip("bvhio", reason="bvhio (test dependency) reads the BVH back")
    bvh = bvhio.readAsBvh(str(path))
    joints, stack = {}, [bvh.Root]
    while stack:
        j = stack.pop()
        joints[j.Name] = j
        stack.extend(j.Children)
    out = {}
    for joint in names.joint_names():
        jid = model.joint(joint).id
        body = model.body(int(model.jnt_bodyid[jid])).name
        axis = vec_to_y_up(model.jnt_axis[jid])
        quats = np.array(
            [[k.Rotation.x, k.Rotation.y, k.Rotation.z, k.Rotation.w] for k in joints[body].Keyframes]
        )
        out[joint] = Rotation.from_quat(quats).as_rotvec() @ axis
    return out


def test_bvh_reads_back_to_the_simulated_joint_angles(herd_dir: Path, manifest: dict) -> None:
    entry = manifest["horses"][2]
    run = _run_dir(herd_dir, entry)
    model, motion = load_run(run)
    angles = _bvh_hinge_angles(herd_dir / entry["files"]["bvh"], model)

    # The simulation itself, run again here from the run's files.
    config = json.loads((run / "config.json").read_text())
    horse = HorseRef(config["age_days"], tuple(sorted(config["conformation"].items())), config["breed_file"])
    gait = load_gait(run / "best_gait.toml")
    kp, kv = load_sd(run / "best_sd.toml")
    cycles = json.loads((run / "result.json").read_text())["validation_cycles"]
    res = simulate(
        horse.spec(),
        [gait],
        kp[None],
        kv[None],
        SimConfig(cycles=cycles, timestep=config.get("timestep", 0.002), nthread=1),
        record_qpos=True,
    )
    n = int(res.frames_valid[0])
    # Frame k of the clip is the simulation at k / N of the gait period (keys on whole frames).
    t = motion.metadata["cycle_start_s"] + motion.times / motion.metadata["time_scale"]
    closure = motion.metadata["loop_closure_error_angle_rad"]
    for joint in names.joint_names():
        adr = model.jnt_qposadr[model.joint(joint).id]
        sim = np.interp(t, res.frame_times[:n], res.qpos[0, :n, adr])
        bvh = angles[joint]
        assert bvh.shape == (motion.n_frames,)
        np.testing.assert_allclose(bvh, motion.qpos[:, adr], atol=1e-5, err_msg=joint)
        # frame 0 is the simulation; later frames differ by at most the spread loop-closure error
        assert bvh[0] == pytest.approx(sim[0], abs=1e-5), joint
        assert np.max(np.abs(bvh - sim)) <= closure + 1e-5, joint
    assert np.ptp(angles["left_fore_shoulder"]) > 0.01  # the leg swings


def test_rerun_does_nothing_and_keeps_the_manifest(herd_dir: Path, manifest: dict) -> None:
    glb = herd_dir / manifest["horses"][0]["files"]["glb"]
    before = glb.stat().st_mtime_ns
    assert main([*HERD_ARGS, "--out", str(herd_dir)]) == 0
    assert glb.stat().st_mtime_ns == before
    assert json.loads((herd_dir / "herd.json").read_text()) == manifest


def test_export_of_a_herd_keeps_the_herd_manifest(herd_dir: Path, manifest: dict) -> None:
    assert main(["export", str(herd_dir), "--formats", "csv"]) == 0
    assert json.loads((herd_dir / "herd.json").read_text()) == manifest


def test_sampling_is_seeded_distinct_and_prefix_stable() -> None:
    a = sample_herd(12, (120.0, 2000.0), DEFAULT_VARIATION, 7)
    assert a == sample_herd(12, (120.0, 2000.0), DEFAULT_VARIATION, 7)
    assert sample_herd(3, (120.0, 2000.0), DEFAULT_VARIATION, 7) == a[:3]
    assert sample_herd(12, (120.0, 2000.0), DEFAULT_VARIATION, 8) != a
    assert len({h.id for h in a}) == 12 and len({(h.age_days, h.conformation) for h in a}) == 12
    ages = np.array([h.age_days for h in a])
    assert ages.min() >= 120 and ages.max() <= 2000
    assert np.median(ages) < (120 + 2000) / 2  # log-uniform: the median is near sqrt(120 * 2000) = 490
    factors = np.array([[f for _, f in h.conformation] for h in a])
    assert np.all(np.abs(factors - 1) < 0.25) and factors.std(axis=0).min() > 0.005
