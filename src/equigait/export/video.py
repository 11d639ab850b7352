"""MP4 of a horse walking, rendered offscreen by MuJoCo with a camera tracking the trunk.

Headless rendering needs an OpenGL backend without a display: EGL (Debian `libegl1`,
`libegl-mesa0`, `libgl1-mesa-dri`) or OSMesa (`libosmesa6`). MuJoCo picks its backend from
MUJOCO_GL when `mujoco` is first imported; where that was left unset on a machine with no
display, `_ensure_headless_gl` switches MuJoCo's context class to EGL, else OSMesa, before the
renderer is made. Frames are piped raw to the ffmpeg binary bundled with imageio-ffmpeg (H.264).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path

import imageio_ffmpeg
import mujoco
import numpy as np

from equigait.errors import InputError
from equigait.export.motion import Motion, qpos_at
from equigait.export.skeleton import skeleton_from_model


def _ensure_headless_gl() -> None:
    if os.environ.get("MUJOCO_GL") or not sys.platform.startswith("linux") or os.environ.get("DISPLAY"):
        return
    from mujoco.rendering.classic import gl_context

    try:
        import mujoco.egl

        gl_context.GLContext = mujoco.egl.GLContext  # type: ignore[attr-defined]
    except Exception:  # no EGL library: fall back to the software renderer
        import mujoco.osmesa

        gl_context.GLContext = mujoco.osmesa.GLContext  # type: ignore[attr-defined]


def _horse_size(model: mujoco.MjModel, body_ids: np.ndarray) -> float:
    """Largest extent (m) of the horse's geoms standing at qpos0 (the floor would swamp model.stat)."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    geoms = np.flatnonzero(np.isin(model.geom_bodyid, body_ids))
    if not geoms.size:
        return 1.0
    r = model.geom_rbound[geoms][:, None]
    lo, hi = (data.geom_xpos[geoms] - r).min(axis=0), (data.geom_xpos[geoms] + r).max(axis=0)
    return float(np.max(hi - lo))


def _camera(model: mujoco.MjModel) -> mujoco.MjvCamera:
    """A side-on camera tracking the root body, far enough back to frame the whole horse."""
    skeleton = skeleton_from_model(model)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = int(skeleton.body_ids[0])
    cam.distance = 1.8 * _horse_size(model, skeleton.body_ids)
    cam.azimuth = 90.0  # looking along -Y: the horse's left side, walking left to right
    cam.elevation = -12.0
    return cam


MARK_SPACING_M = 0.5


def _add_ground_marks(scene: mujoco.MjvScene, x: float) -> None:
    """Lines across the ground every MARK_SPACING_M: with a tracking camera they show the walking speed."""
    first = np.floor(x / MARK_SPACING_M) * MARK_SPACING_M
    for mark_x in first + MARK_SPACING_M * np.arange(-8, 9):
        if scene.ngeom >= scene.maxgeom:
            return
        mujoco.mjv_initGeom(
            scene.geoms[scene.ngeom],
            mujoco.mjtGeom.mjGEOM_BOX,
            np.array([0.006, 0.8, 0.0005]),
            np.array([mark_x, 0.0, 0.0005]),
            np.eye(3).ravel(),
            np.array([0.9, 0.9, 0.85, 0.8], dtype=np.float32),
        )
        scene.ngeom += 1


def iter_frames(
    model: mujoco.MjModel, motion: Motion, *, width: int, height: int, seconds: float, fps: float
) -> Iterator[np.ndarray]:
    """RGB frames (height, width, 3) uint8 of `seconds` of walking with root motion, one at a time."""
    _ensure_headless_gl()
    n = max(1, round(seconds * fps))
    qpos = qpos_at(model, motion, np.arange(n) / fps, root_motion=True)
    vis, light = model.vis.global_, model.vis.headlight
    old = (vis.offwidth, vis.offheight, light.ambient.copy(), light.diffuse.copy())
    # The renderer refuses images larger than the model's offscreen buffer; grow it for this call.
    vis.offwidth, vis.offheight = max(old[0], width), max(old[1], height)
    # A brighter headlight: the horse walks out of any fixed light the model defines.
    light.ambient, light.diffuse = np.maximum(old[2], 0.35), np.maximum(old[3], 0.6)
    renderer = mujoco.Renderer(model, height=height, width=width)
    try:
        data = mujoco.MjData(model)
        cam = _camera(model)
        for row in qpos:
            data.qpos[:] = row
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=cam)
            _add_ground_marks(renderer.scene, float(data.xpos[cam.trackbodyid, 0]))
            yield renderer.render()
    finally:
        renderer.close()
        vis.offwidth, vis.offheight = old[0], old[1]
        light.ambient, light.diffuse = old[2], old[3]


def render_video(
    model: mujoco.MjModel,
    motion: Motion,
    out_path: str | Path,
    *,
    width: int = 640,
    height: int = 480,
    seconds: float | None = None,
    fps: float = 30,
) -> Path:
    """Render `seconds` (default: two cycles) of the horse walking to an H.264 MP4; returns the path."""
    if width < 16 or height < 16 or width % 2 or height % 2:
        raise InputError(f"video size: width and height must be even and >= 16 pixels, got {width}x{height}")
    if not fps > 0 or (seconds is not None and not seconds > 0):
        raise InputError(f"video: fps and seconds must be > 0, got fps={fps}, seconds={seconds}")
    seconds = 2.0 * motion.period_s if seconds is None else float(seconds)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    writer = imageio_ffmpeg.write_frames(
        str(out_path),
        (width, height),
        fps=fps,
        codec="libx264",
        pix_fmt_in="rgb24",
        pix_fmt_out="yuv420p",
        macro_block_size=2,
        ffmpeg_log_level="error",
    )
    writer.send(None)  # start the ffmpeg process
    try:
        for frame in iter_frames(model, motion, width=width, height=height, seconds=seconds, fps=fps):
            writer.send(np.ascontiguousarray(frame))
    finally:
        writer.close()
    return out_path
