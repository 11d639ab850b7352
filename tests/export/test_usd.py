"""USD export: the stage opens with pxr.Usd, passes USD's own validators, and agrees with the glTF.

USD's checker: usd-core 26 replaced `UsdUtils.ComplianceChecker` (what `usdchecker` ran) with the
UsdValidation framework, which `usdchecker` now runs; these tests run every validator it registers
(UsdSkel binding rules, UsdGeom stage metadata and encapsulation, composition errors, ...).
"""

from __future__ import annotations

import numpy as np
import pygltflib
import pytest
from pxr import Usd, UsdGeom, UsdSkel, UsdValidation

from equigait.anatomy import names
from equigait.export import export_glb
from equigait.export.axes import Z_UP_TO_Y_UP
from equigait.export.motion import retime
from equigait.export.skeleton import world_poses
from equigait.export.usd import write_herd_stage, write_horse_stage

from .horse_fixture import scripted_motion
from .test_gltf import _accessor


def validation_errors(path) -> list[str]:
    stage = Usd.Stage.Open(str(path))
    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    assert len(validators) > 10
    errors = UsdValidation.ValidationContext(validators).Validate(stage)
    return [f"{e.GetName()}: {e.GetMessage()}" for e in errors]


@pytest.fixture(scope="module")
def exported(tmp_path_factory, adult_model, odd_model, adult_motion):
    d = tmp_path_factory.mktemp("usd")
    cases = {
        "adult_sim": (adult_model, retime(adult_model, adult_motion, 24)),
        "odd": (odd_model, scripted_motion(odd_model, "odd")),
    }
    out = {}
    for key, (model, motion) in cases.items():
        out[key] = (
            model,
            motion,
            write_horse_stage(model, motion, d / f"{key}.usd"),
            export_glb(model, motion, d / f"{key}.glb"),
        )
    return out


@pytest.mark.parametrize("key", ["adult_sim", "odd"])
def test_stage_opens_and_passes_the_usd_validators(exported, key):
    model, motion, usd, _ = exported[key]
    assert validation_errors(usd) == []
    stage = Usd.Stage.Open(str(usd))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == motion.fps == stage.GetFramesPerSecond()
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, motion.n_frames - 1)
    root = stage.GetDefaultPrim()
    assert root.IsA(UsdSkel.Root) and root.GetName() == motion.horse_id
    kinds = {p.GetName(): p.GetTypeName() for p in root.GetAllChildren()}
    assert kinds == {"Skeleton": "Skeleton", "Body": "Mesh"}
    skel = UsdSkel.Skeleton(root.GetChild("Skeleton"))
    joints = list(skel.GetJointsAttr().Get())
    assert [j.split("/")[-1] for j in joints] == list(UsdSkel.Skeleton(skel).GetJointNamesAttr().Get())
    if key == "adult_sim":
        assert sorted(j.split("/")[-1] for j in joints) == sorted(names.body_names())
        assert "trunk/left_fore_arm/left_fore_forearm/left_fore_cannon" in joints
    anims = [c for c in skel.GetPrim().GetAllChildren() if c.IsA(UsdSkel.Animation)]
    assert sorted(a.GetName() for a in anims) == ["walk", "walk_root_motion"]
    variants = skel.GetPrim().GetVariantSets().GetVariantSet("clip")
    assert variants.GetVariantNames() == ["walk", "walk_root_motion"]
    assert variants.GetVariantSelection() == "walk"
    body = root.GetChild("Body")
    binding = UsdSkel.BindingAPI(body)
    assert binding.GetSkeletonRel().GetTargets() == [skel.GetPath()]
    indices = np.array(binding.GetJointIndicesPrimvar().Get()).reshape(-1, 4)
    weights = np.array(binding.GetJointWeightsPrimvar().Get()).reshape(-1, 4)
    assert binding.GetJointWeightsPrimvar().GetElementSize() == 4
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-6)
    assert indices.max() < len(joints)
    assert len(UsdGeom.Mesh(body).GetPointsAttr().Get()) == len(indices)


def _gltf_rotations(glb, clip="walk") -> dict[str, np.ndarray]:
    doc = pygltflib.GLTF2().load(str(glb))
    anim = next(a for a in doc.animations if a.name == clip)
    return {
        doc.nodes[c.target.node].name: _accessor(doc, anim.samplers[c.sampler].output)
        for c in anim.channels
        if c.target.path == "rotation"
    }


@pytest.mark.parametrize("key", ["adult_sim", "odd"])
def test_joint_rotations_match_the_gltf_at_three_frames(exported, key):
    model, motion, usd, glb = exported[key]
    stage = Usd.Stage.Open(str(usd))
    anim = UsdSkel.Animation(stage.GetDefaultPrim().GetChild("Skeleton").GetChild("walk"))
    joints = [j.split("/")[-1] for j in anim.GetJointsAttr().Get()]
    gltf = _gltf_rotations(glb)
    assert set(joints) == set(gltf)
    for frame in (0, motion.n_frames // 3, (2 * motion.n_frames) // 3):
        rots = anim.GetRotationsAttr().Get(Usd.TimeCode(frame))
        for name, q in zip(joints, rots, strict=True):
            usd_xyzw = np.array([*q.GetImaginary(), q.GetReal()])
            dot = abs(float(usd_xyzw @ gltf[name][frame]))
            assert dot == pytest.approx(1.0, abs=1e-6), f"{name} frame {frame}"


def test_usd_skeleton_poses_match_mujoco(exported):
    model, motion, usd, _ = exported["adult_sim"]
    stage = Usd.Stage.Open(str(usd))
    root = UsdSkel.Root(stage.GetDefaultPrim())
    cache = UsdSkel.Cache()
    cache.Populate(root, Usd.PrimDefaultPredicate)
    query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetDefaultPrim().GetChild("Skeleton")))
    joints = [j.split("/")[-1] for j in query.GetJointOrder()]
    xpos, _ = world_poses(model, motion.qpos)
    for frame in (0, motion.n_frames // 2):
        mats = query.ComputeJointSkelTransforms(Usd.TimeCode(frame))
        for name, m in zip(joints, mats, strict=True):
            got = np.array(m.ExtractTranslation())
            expected = Z_UP_TO_Y_UP @ xpos[frame, model.body(name).id]
            np.testing.assert_allclose(got, expected, atol=2e-5, err_msg=f"{name} frame {frame}")


def test_herd_stage_references_each_horse(exported, tmp_path):
    horses = [
        ("adult_sim", exported["adult_sim"][2], (0.0, 0.0, 1.5)),
        ("odd", exported["odd"][2], (0.0, 0.0, -1.5)),
    ]
    herd = write_herd_stage(horses, exported["adult_sim"][2].parent / "herd.usda", 24)
    assert validation_errors(herd) == []
    stage = Usd.Stage.Open(str(herd))
    placed = {p.GetName(): p for p in stage.GetDefaultPrim().GetAllChildren()}
    assert set(placed) == {"adult_sim", "odd"}
    for name, prim in placed.items():
        assert prim.IsA(UsdSkel.Root) and prim.HasAuthoredReferences()
        assert prim.GetChild("Skeleton").IsA(UsdSkel.Skeleton)
        xf = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(0))
        assert tuple(xf.ExtractTranslation()) == dict((h[0], h[2]) for h in horses)[name]
    assert "./adult_sim.usd" in herd.read_text()  # relative: the herd folder can move
