"""BVH export, read back with an independent parser (bvhio) and compared with MuJoCo's poses."""

from __future__ import annotations

import numpy as np
import pytest

from equigait.anatomy import names
from equigait.export import export_bvh
from equigait.export.axes import Z_UP_TO_Y_UP
from equigait.export.motion import retime

from .horse_fixture import scripted_motion

bvhio = pytest.importorskip("bvhio", reason="bvhio (test dependency) reads the BVH back")


def _mujoco_relative(model, qpos):
    """Per frame: {body: (relative rotation matrix in Y-up axes, world position in Y-up)}, from MuJoCo."""
    import mujoco

    data = mujoco.MjData(model)
    out = []
    for row in qpos:
        data.qpos[:] = row
        mujoco.mj_kinematics(model, data)
        frame = {}
        for b in range(1, model.nbody):
            parent = model.body_parentid[b]
            rel = data.xmat[parent].reshape(3, 3).T @ data.xmat[b].reshape(3, 3)
            frame[model.body(b).name] = (Z_UP_TO_Y_UP @ rel @ Z_UP_TO_Y_UP.T, Z_UP_TO_Y_UP @ data.xpos[b])
        out.append(frame)
    return out


def _joints(joint):
    yield joint
    for c in joint.Children:
        yield from _joints(c)


@pytest.mark.parametrize("which", ["adult_sim", "odd"])
def test_bvh_reads_back_to_the_simulated_poses(tmp_path, which, adult_model, adult_motion, odd_model):
    model, motion = (
        (adult_model, adult_motion) if which == "adult_sim" else (odd_model, scripted_motion(odd_model))
    )
    path = export_bvh(model, motion, tmp_path / "walk.bvh")
    bvh = bvhio.readAsBvh(str(path))
    assert bvh.FrameCount == motion.n_frames
    assert bvh.FrameTime == pytest.approx(1.0 / motion.fps, rel=1e-6)
    joints = list(_joints(bvh.Root))
    assert bvh.Root.Name == "trunk"
    if which == "adult_sim":
        assert sorted(j.Name for j in joints) == sorted(names.body_names())

    expected = _mujoco_relative(model, motion.qpos)
    for frame in (0, motion.n_frames // 2, motion.n_frames - 1):
        for j in joints:
            q = j.Keyframes[frame].Rotation  # glm quat (w, x, y, z)
            w, x, y, z = q.w, q.x, q.y, q.z
            got = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                ]
            )
            np.testing.assert_allclose(
                got, expected[frame][j.Name][0], atol=1e-5, err_msg=f"{j.Name} {frame}"
            )

    # World positions through bvhio's own hierarchy maths (offsets + rotations) match MuJoCo's.
    root = bvhio.readAsHierarchy(str(path))
    for frame in (0, motion.n_frames // 2):
        root.loadPose(frame)
        for joint, _, _ in root.layout():
            p = joint.PositionWorld
            np.testing.assert_allclose([p.x, p.y, p.z], expected[frame][joint.Name][1], atol=1e-4)


def test_in_place_bvh_loops_and_root_motion_bvh_advances(tmp_path, adult_model, adult_motion):
    lines = export_bvh(adult_model, adult_motion, tmp_path / "a.bvh").read_text().splitlines()
    start = lines.index("MOTION") + 3
    assert lines[start] == lines[-1]
    assert "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation" in lines[4]
    rm = export_bvh(adult_model, adult_motion, tmp_path / "b.bvh", root_motion=True).read_text().splitlines()
    first, last = (np.array(rm[i].split()[:3], dtype=float) for i in (start, len(rm) - 1))
    assert last[2] - first[2] == pytest.approx(adult_motion.root_speed_mps * adult_motion.period_s, abs=2e-6)


@pytest.mark.parametrize("fps", [24, 25, 30, 50, 60])
def test_frame_time_is_exactly_one_over_fps(tmp_path, adult_model, adult_motion, fps):
    motion = retime(adult_model, adult_motion, fps)
    text = export_bvh(adult_model, motion, tmp_path / "w.bvh").read_text()
    line = next(x for x in text.splitlines() if x.startswith("Frame Time:"))
    assert float(line.split(":")[1]) == 1.0 / fps  # the very float, not 1/29.7 or a rounded 0.0416667
    frames = int(next(x for x in text.splitlines() if x.startswith("Frames:")).split(":")[1])
    assert frames == motion.n_frames == round(motion.period_s * fps) + 1
    assert bvhio.readAsBvh(str(tmp_path / "w.bvh")).FrameTime == pytest.approx(1.0 / fps, rel=1e-12)
