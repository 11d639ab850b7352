"""glTF export: valid per the Khronos validator, and the nodes reproduce MuJoCo's body poses."""

from __future__ import annotations

import json

import numpy as np
import pygltflib
import pytest

from equigait.anatomy import names
from equigait.export import export_glb, motion_from_qpos
from equigait.export import quat as Q
from equigait.export.axes import Z_UP_TO_Y_UP
from equigait.export.motion import retime
from equigait.export.skeleton import world_poses

from .gltf_check import validate
from .horse_fixture import PERIOD_S, SPEED, kinematic_walk, scripted_motion


def _crabbing_walk(model):
    """The scripted walk turned to head 20 deg off +x, as a simulation that wandered would."""
    t, q = kinematic_walk(model, period_s=PERIOD_S, speed=SPEED)
    c, s_ = np.cos(np.radians(20.0)), np.sin(np.radians(20.0))
    q[:, 0], q[:, 1] = c * q[:, 0] - s_ * q[:, 1], s_ * q[:, 0] + c * q[:, 1]
    q[:, 3:7] = Q.mul(np.array([np.cos(np.radians(10.0)), 0.0, 0.0, np.sin(np.radians(10.0))]), q[:, 3:7])
    return motion_from_qpos(model, t, q, PERIOD_S, fps=50, metadata={"horse_id": "crab"})


@pytest.fixture(scope="module")
def exported(tmp_path_factory, adult_model, foal_model, odd_model, adult_motion):
    """key -> (model, motion, .glb path): a simulated adult (24 fps), a scripted foal (30), the odd
    fixture horse (60), the adult's capsule preview (25) and a walk that headed 20 deg off +x (50)."""
    d = tmp_path_factory.mktemp("glb")
    cases = {
        "adult_sim": (adult_model, retime(adult_model, adult_motion, 24), "horse"),
        "foal": (foal_model, scripted_motion(foal_model, "foal"), "horse"),
        "odd": (odd_model, retime(odd_model, scripted_motion(odd_model, "odd"), 60), "horse"),
        "capsules": (adult_model, retime(adult_model, adult_motion, 25), "capsules"),
        "crab": (adult_model, _crabbing_walk(adult_model), "horse"),
    }
    return {k: (m, mo, export_glb(m, mo, d / f"{k}.glb", mesh=mesh)) for k, (m, mo, mesh) in cases.items()}


def test_validator_reports_no_errors_or_warnings(exported):
    paths = [p for _, _, p in exported.values()]
    for path, report in zip(paths, validate(*paths), strict=True):
        issues = report["issues"]
        print(
            path.name,
            json.dumps({k: issues[k] for k in ("numErrors", "numWarnings", "numInfos", "numHints")}),
            json.dumps(
                {k: report["info"][k] for k in ("totalTriangleCount", "maxInfluences", "drawCallCount")}
            ),
        )
        assert issues["numErrors"] == 0, issues["messages"]
        assert issues["numWarnings"] == 0, issues["messages"]
        assert report["info"]["animationCount"] == 2
        assert report["info"]["hasSkins"] is True
        assert 1 <= report["info"]["maxInfluences"] <= 4


def _skin_parts(doc: pygltflib.GLTF2):
    mesh_nodes = [i for i, n in enumerate(doc.nodes) if n.mesh is not None]
    assert mesh_nodes == [0]  # one mesh in the file, on the horse's root node
    node = doc.nodes[0]
    assert node.skin == 0 and len(doc.skins) == 1 and len(doc.meshes) == 1
    prims = doc.meshes[0].primitives
    attrs = prims[0].attributes
    # One vertex set shared by the material primitives: one skinned mesh.
    key = ("POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0")
    assert all([getattr(p.attributes, k) for k in key] == [getattr(attrs, k) for k in key] for p in prims)
    return doc.skins[0], attrs


@pytest.mark.parametrize("key", ["adult_sim", "foal", "capsules"])
def test_one_skin_with_the_bone_joints_and_one_skinned_mesh(exported, key):
    model, motion, path = exported[key]
    doc = pygltflib.GLTF2().load(str(path))
    skin, attrs = _skin_parts(doc)
    assert [doc.nodes[j].name for j in skin.joints] == list(names.body_names())  # the 23 stable bones
    assert len(skin.joints) == 23
    assert doc.nodes[skin.skeleton].name == "trunk"
    roots = [j for j in skin.joints if not any(j in doc.nodes[k].children for k in skin.joints)]
    assert [doc.nodes[j].name for j in roots] == ["trunk"]  # one root joint
    joints = _accessor(doc, attrs.JOINTS_0)
    weights = _accessor(doc, attrs.WEIGHTS_0)
    assert joints.shape[1] == 4 and weights.shape[1] == 4  # at most 4 influences
    np.testing.assert_array_equal(weights.astype(int).sum(axis=1), 255)  # sum to 1 exactly
    assert np.all(joints < len(skin.joints))
    if key == "capsules":
        assert np.all(weights[:, 0] == 255)  # the preview moves rigidly with its bones
    else:
        assert (
            2000
            <= doc.accessors[doc.meshes[0].primitives[0].indices].count // 3
            + sum(doc.accessors[p.indices].count // 3 for p in doc.meshes[0].primitives[1:])
            <= 10000
        )  # a few thousand triangles
        assert np.mean(weights[:, 1] > 0) > 0.2  # the surface bends smoothly at the joints
    # The inverse bind matrices undo each bone's rest pose: IBM @ rest world = identity.
    world = _world_matrices(doc)
    ibm = _accessor(doc, skin.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
    for j, inv in zip(skin.joints, ibm, strict=True):
        np.testing.assert_allclose(inv @ world[j], np.eye(4), atol=1e-5)


def _skinned_positions(doc: pygltflib.GLTF2) -> np.ndarray:
    """Linear blend skinning of the mesh at the nodes' current TRS, as a glTF viewer computes it."""
    skin, attrs = _skin_parts(doc)
    world = _world_matrices(doc)
    ibm = _accessor(doc, skin.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
    mats = np.stack([world[j] @ inv for j, inv in zip(skin.joints, ibm, strict=True)])
    pos = np.c_[_accessor(doc, attrs.POSITION), np.ones(doc.accessors[attrs.POSITION].count)]
    joints = _accessor(doc, attrs.JOINTS_0).astype(int)
    w = _accessor(doc, attrs.WEIGHTS_0).astype(float) / 255.0
    moved = np.einsum("vkij,vj->vki", mats[joints], pos)
    return np.einsum("vk,vki->vi", w, moved)[:, :3]


def test_the_skinned_horse_stands_on_the_ground_and_walks(exported):
    model, motion, path = exported["adult_sim"]
    doc = pygltflib.GLTF2().load(str(path))
    rest = _skinned_positions(doc)
    lowest = []
    for frame in range(0, motion.n_frames, 4):
        _apply_clip(doc, "walk", frame)
        pos = _skinned_positions(doc)
        lowest.append(pos[:, 1].min())
    # The hooves' flat soles are the physics' sole boxes: stance hooves are on the ground (y = 0) to
    # within the sole's rounding, never below it by more than the blend of the skin.
    assert np.all(np.abs(lowest) < 0.01), lowest
    assert np.abs(pos - rest).max() > 0.05  # the legs move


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
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    dtype = {
        pygltflib.FLOAT: np.float32,
        pygltflib.UNSIGNED_BYTE: np.uint8,
        pygltflib.UNSIGNED_SHORT: np.uint16,
    }[acc.componentType]
    blob = doc.binary_blob()
    data = np.frombuffer(blob, dtype, acc.count * width, view.byteOffset + (acc.byteOffset or 0))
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
    bone_names = [n.name for n in doc.nodes[1:]]  # node 0: the horse (skinned mesh), then the bones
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


@pytest.mark.parametrize("key", ["adult_sim", "foal", "odd", "crab"])
def test_keys_on_whole_frames_loops_closed_and_trunk_faces_its_travel(exported, key):
    model, motion, path = exported[key]
    doc = pygltflib.GLTF2().load(str(path))
    fps = doc.asset.extras["fps"]
    assert fps == motion.fps and fps in (24, 25, 30, 50, 60)
    for clip in doc.animations:
        for sampler in clip.samplers:
            times = _accessor(doc, sampler.input).astype(np.float64)
            frames = times * fps
            # Every key on an integer frame (to float32's precision), starting at frame 0.
            np.testing.assert_allclose(frames, np.arange(len(times)), atol=1e-4)
            if clip.name == "walk":
                out = _accessor(doc, sampler.output)
                np.testing.assert_array_equal(out[0], out[-1])
    rm = next(a for a in doc.animations if a.name == "walk_root_motion")
    trunk_node = 1 + list(names.body_names()).index("trunk") if key != "odd" else 1
    track = {
        c.target.path: _accessor(doc, rm.samplers[c.sampler].output)
        for c in rm.channels
        if c.target.node == trunk_node
    }
    travel = track["translation"][-1] - track["translation"][0]
    travel_deg = np.degrees(np.arctan2(travel[0], travel[2]))  # glTF: +Z forward, +X left
    x, y, z, w = track["rotation"].T.astype(np.float64)
    # The trunk's forward axis (body +x in MuJoCo, +Z here) in the world, each frame.
    fwd_x, fwd_z = 2 * (x * z + y * w), 1 - 2 * (x * x + y * y)
    facing_deg = np.degrees(np.arctan2(fwd_x.mean(), fwd_z.mean()))
    if motion.root_speed_mps < 0:  # sliding backwards (the fixture's unsteady simulation)
        travel_deg = np.degrees(np.arctan2(-travel[0], -travel[2]))
    print(key, "travel", round(float(travel_deg), 3), "deg, trunk faces", round(float(facing_deg), 3), "deg")
    assert abs(facing_deg - travel_deg) < 2.0
    assert abs(motion.metadata["trunk_heading_error_deg"]) < 2.0
    if key == "crab":
        assert doc.asset.extras["travel_heading_deg"] == pytest.approx(20.0, abs=0.5)


def test_re_export_is_byte_identical(exported, tmp_path):
    model, motion, path = exported["adult_sim"]
    again = export_glb(model, motion, tmp_path / "again.glb")
    assert again.read_bytes() == path.read_bytes()
