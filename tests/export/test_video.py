"""MP4 rendering with MuJoCo's offscreen renderer and imageio-ffmpeg."""

from __future__ import annotations

import imageio_ffmpeg
import numpy as np
import pytest

from equigait.errors import InputError
from equigait.export import render_video


def test_render_short_clip(tmp_path, adult_model, adult_motion):
    w, h = 160, 120
    path = render_video(
        adult_model, adult_motion, tmp_path / "walk.mp4", width=w, height=h, seconds=0.5, fps=30
    )
    n, secs = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert n == 15
    assert secs == pytest.approx(0.5, abs=0.05)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert tuple(meta["size"]) == (w, h)
    frames = np.array([np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader], dtype=float)
    assert frames.std() > 10  # an image, not a blank
    assert np.abs(frames[0] - frames[-1]).mean() > 1.0  # the horse moved
    assert adult_model.vis.global_.offwidth == 640  # the model's settings are restored


def test_odd_sizes_are_refused(tmp_path, adult_model, adult_motion):
    with pytest.raises(InputError, match="even"):
        render_video(adult_model, adult_motion, tmp_path / "x.mp4", width=161, height=120)
