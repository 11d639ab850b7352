"""bench/stance_reshape.py on cases with known answers: its phase window, and a correction that
lifts a standing horse's sole by a given height (checked by the commanded sole height of
bench/stance_timing.py)."""

from __future__ import annotations

import mujoco
import numpy as np

import stance_reshape as reshape  # bench/, on the tests' path (pyproject.toml)
import stance_timing as timing
from equigait.anatomy import build_spec, names
from equigait.optimise.default_walk import default_walk
from equigait.physics.model import STAND_KEY, build_model


def test_window_is_one_inside_ramps_outside_and_wraps() -> None:
    u = np.array([0.0, 0.05, 0.1, 0.12, 0.2, 0.98, 0.96, 0.5])
    w = reshape.window_weight(u, -0.03, 0.1, 0.04)
    np.testing.assert_allclose(w, [1.0, 1.0, 1.0, 0.5, 0.0, 1.0, 0.75, 0.0], atol=1e-12)


def test_correction_lifts_the_sole_by_the_asked_height(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # undamped, the least-squares step is the linearised exact one (damping shortens it where the
    # limb is nearly straight, as in square standing)
    monkeypatch.setattr(reshape, "DAMPING", 0.0)
    spec = build_spec(700.0)
    model = build_model(spec)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, STAND_KEY)
    gait = default_walk(spec).gait
    n = 400  # one cycle of samples, every curve-phase bin filled
    time = np.arange(n) / n * gait.period_s
    qpos = np.repeat(model.key_qpos[key][None], n, axis=0)
    ctrl = np.zeros((n, model.nu))
    dq = reshape.corrections(model, gait, time, qpos, ctrl, ["LF"], (0.4, 0.6, 0.01), 0.005, 0.2)
    # the fore channels change, the shoulder does not; apply the LF correction at phase 0.5
    assert set(dq) == {f"fore_{j}" for j in names.FORE_JOINTS}
    np.testing.assert_allclose(dq["fore_shoulder"], 0.0)
    moved = ctrl[:1].copy()
    for j in names.FORE_JOINTS:
        moved[0, names.joint_names().index(f"left_fore_{j}")] = np.deg2rad(dq[f"fore_{j}"][100])
    data = mujoco.MjData(model)
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "left_fore_hoof_sole")

    def sole_centre_height(c: np.ndarray) -> float:  # the point the correction moves
        data.qpos[:] = timing.with_targets(model, qpos[:1], c)[0]
        mujoco.mj_kinematics(model, data)
        bottom = np.array([0.0, 0.0, -model.geom_size[geom][2]])
        return float((data.geom_xpos[geom] + data.geom_xmat[geom].reshape(3, 3) @ bottom)[2])

    rise = sole_centre_height(moved) - sole_centre_height(ctrl[:1])
    assert abs(rise - 0.005) < 0.0005  # rose by the 5 mm asked (to first order)
    h0 = timing.commanded_sole_height(model, qpos[:1], ctrl[:1])[0]
    h1 = timing.commanded_sole_height(model, qpos[:1], moved)[0]
    np.testing.assert_allclose(h1[1:], h0[1:])  # the other soles did not move
