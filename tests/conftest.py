"""Shared test setup."""

from __future__ import annotations

import os

# Keep MuJoCo's divergence warnings out of the working tree.
os.environ.setdefault("MUJOCO_LOG_DIR", "")
