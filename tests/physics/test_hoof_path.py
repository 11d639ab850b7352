"""Trunk-fixed hoof paths: known answers from the model's own geometry."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from equigait.anatomy import build_spec, names
from equigait.gait.model import Curve, Gait, Term
from equigait.physics.hoof_path import gait_limb_path, limb_joint_names, stance_summary, stand_data
from equigait.physics.model import build_model


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return build_model(build_spec(700))


def test_standing_gait_keeps_every_sole_where_it_stands(model):
    still = Gait(period_s=1.0, curves={})
    for hoof in names.HOOVES:
        path = gait_limb_path(model, still, hoof, samples=20)
        s = stance_summary(path, 0.62)
        assert s.sweep_m == pytest.approx(0.0, abs=1e-12)
        assert s.height_range_m == pytest.approx(0.0, abs=1e-12)
        assert np.allclose(path.z_m, path.standing_z_m)
        assert s.max_pitch_deg < 1e-6  # square standing: soles flat


@pytest.mark.parametrize("hoof", ["LF", "LH"])
def test_proximal_swing_moves_the_sole_on_a_circle_about_the_joint(model, hoof):
    """Only the proximal hinge moves (amplitude 15 deg): the sole centre turns about that hinge's
    axis, so its path is the standing position rotated by the hinge angle, computed here by hand."""
    proximal = limb_joint_names(hoof)[0]
    gait = Gait(period_s=1.0, curves={names.channel_of_joint(proximal): Curve(0.0, (Term(15.0, 1.0),))})
    path = gait_limb_path(model, gait, hoof, samples=40)

    data = stand_data(model)
    mujoco.mj_kinematics(model, data)
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, proximal)
    anchor, axis = data.xanchor[jid].copy(), data.xaxis[jid].copy()
    sole = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{names.hoof_body(hoof)}_sole")
    p0 = data.geom_xpos[sole] - anchor
    for u, x, z in zip(path.phase, path.x_m, path.z_m, strict=True):
        theta = np.deg2rad(15.0 * np.sin(2 * np.pi * u))
        # Rodrigues' rotation of p0 about `axis` by theta
        k = axis / np.linalg.norm(axis)
        p = p0 * np.cos(theta) + np.cross(k, p0) * np.sin(theta) + k * (k @ p0) * (1 - np.cos(theta))
        assert x == pytest.approx(anchor[0] + p[0], abs=1e-9)
        assert z == pytest.approx(anchor[2] + p[2], abs=1e-9)
    # and the sole tilts with the whole limb: pitch follows the hinge angle in size
    assert np.max(np.abs(path.pitch_deg)) == pytest.approx(15.0, abs=0.5)
