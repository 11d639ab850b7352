"""glTF export: valid per the Khronos validator, and the nodes reproduce MuJoCo's body poses."""

from __future__ import annotations

import json

import numpy as np
import pygltflib
import pytest

from equigait.anatomy import names
from equigait.export import export_glb
from equigait.export.axes import Z_UP_TO_Y_UP
from equigait.export.skeleton import world_poses

from .gltf_check import validate
from .horse_fixture import scripted_motion


@pytest.fixture(scope="module")
def exported(tmp_path_factory, adult_model, foal_model, odd_model, adult_motion):
    """key -> (model, motion, .glb path): a simulated adult, a scripted foal, the odd fixture horse."""
    d = tmp_path_factory.mktemp("glb")
    cases = {
        "adult_sim": (adult_model, adult_motion),
        "foal": (foal_model, scripted_motion(foal_model, "foal")),
        "odd": (odd_model, scripted_motion(odd_model, "odd")),
    }
    return {k: (m, mo, export_glb(m, mo, d / f"{k}.glb")) for k, (m, mo) in cases.items()}


def test_validator_reports_no_errors_or_warnings(exported):
    paths = [p for _, _, p in exported.values()]
    for path, report in zip(paths, validate(*paths), strict=True):
        issues = report["issues"]
        print(
            path.name,
            json.dumps({k: issues[k] for k in ("numErrors", "numWarnings", "numInfos", "numHints")}),
        )
        assert issues["numErrors"] == 0, issues["messages"]
        assert issues["numWarnings"] == 0, issues["messages"]
        assert report["info"]["animationCount"] == 2
        assert report["info"]["drawCallCount"] >= len(names.body_names())


def _node_matrix(node: pygltflib.Node) -> np.ndarray:
    x, y, z, w = node.rotation or [0, 0, 0, 1]
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, node.translation or [0, 0, 0]
    return m


def _world_matrices(doc: pygltflib.GLTF2) -> dict[int, np.ndarray]:
    world: dict[int, np.ndarray] = {}

    def visit(i: int, parent: np.ndarray) -> None:
        world[i] = parent @ _node_matrix(doc.nodes[i])
        for c in doc.nodes[i].children:
            visit(c, world[i])

    visit(doc.scenes[0].nodes[0], np.eye(4))
    return world


def _accessor(doc: pygltflib.GLTF2, i: int) -> np.ndarray:
    acc = doc.accessors[i]
    view = doc.bufferViews[acc.bufferView]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc.type]
    blob = doc.binary_blob()
    data = np.frombuffer(blob, np.float32, acc.count * width, view.byteOffset + (acc.byteOffset or 0))
    return data.reshape(acc.count, width) if width > 1 else data


def _apply_clip(doc, clip_name: str, frame: int) -> None:
    clip = next(a for a in doc.animations if a.name == clip_name)
    for ch in clip.channels:
        value = _accessor(doc, clip.samplers[ch.sampler].output)[frame]
        setattr(doc.nodes[ch.target.node], ch.target.path, [float(v) for v in value])


@pytest.mark.parametrize("key", ["adult_sim", "odd"])
def test_node_world_poses_match_mujoco(exported, key):
    model, motion, path = exported[key]
    doc = pygltflib.GLTF2().load(str(path))
    root = doc.nodes[doc.scenes[0].nodes[0]]
    assert root.name == motion.horse_id
    assert root.extras["root_speed_mps"] == pytest.approx(motion.root_speed_mps)
    assert doc.asset.extras["loop_closure_error"] == pytest.approx(motion.metadata["loop_closure_error"])
    bone_names = [n.name for n in doc.nodes[1:]]
    if key == "adult_sim":
        assert bone_names == list(names.body_names())

    xpos, _ = world_poses(model, motion.qpos)
    for frame in (0, motion.n_frames // 3):
        _apply_clip(doc, "walk", frame)
        world = _world_matrices(doc)
        for n, name in enumerate(bone_names, start=1):
            body = model.body(name).id
            expected = Z_UP_TO_Y_UP @ xpos[frame, body]
            np.testing.assert_allclose(world[n][:3, 3], expected, atol=2e-5, err_msg=f"{name} frame {frame}")


def test_clips_loop_and_root_motion_advances(exported):
    model, motion, path = exported["adult_sim"]
    doc = pygltflib.GLTF2().load(str(path))
    walk = next(a for a in doc.animations if a.name == "walk")
    paths = {(ch.target.node, ch.target.path) for ch in walk.channels}
    assert all((n, "rotation") in paths for n in range(1, len(doc.nodes)))
    assert (1, "translation") in paths  # the trunk
    for s in walk.samplers:
        out = _accessor(doc, s.output)
        np.testing.assert_array_equal(out[0], out[-1])
        if out.shape[1] == 4:
            np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-6)
    times = _accessor(doc, walk.samplers[0].input)
    assert times[-1] == pytest.approx(motion.period_s, rel=1e-6)
    rm = next(a for a in doc.animations if a.name == "walk_root_motion")
    trunk = next(
        _accessor(doc, rm.samplers[c.sampler].output)
        for c in rm.channels
        if c.target.path == "translation" and c.target.node == 1
    )
    # MuJoCo +X (forward) is glTF +Z.
    assert trunk[-1, 2] - trunk[0, 2] == pytest.approx(motion.root_speed_mps * motion.period_s, abs=1e-5)
