"""MuJoCo world axes (Z up, +X forward, +Y left) to the Y-up axes of glTF and BVH.

glTF 2.0 is right-handed, +Y up, and an asset faces +Z, which puts its left on +X. So

    export (x, y, z) = MuJoCo (y, z, x):   left -> +X, up -> +Y, forward -> +Z.

This is a cyclic permutation of the axes, a proper rotation (determinant +1), so every node's local
translation, rotation and every mesh vertex is converted by the same rotation M and the exported
skeleton needs no extra correcting rotation on its root: bone frames and rest offsets read directly
in Y-up metres. A quaternion (w, v) becomes (w, M v).
"""

from __future__ import annotations

from typing import Final

import numpy as np

# Rows pick MuJoCo components: export = M @ mujoco.
Z_UP_TO_Y_UP: Final = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
_PERM: Final = np.array([1, 2, 0])


def vec_to_y_up(v: np.ndarray) -> np.ndarray:
    """(..., 3) MuJoCo vectors -> (..., 3) Y-up vectors."""
    return np.asarray(v)[..., _PERM]


def quat_to_y_up(q: np.ndarray) -> np.ndarray:
    """(..., 4) MuJoCo (w, x, y, z) -> (..., 4) Y-up (w, x, y, z)."""
    q = np.asarray(q)
    return np.concatenate((q[..., :1], q[..., 1:][..., _PERM]), axis=-1)


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """glTF stores quaternions scalar-last."""
    return np.concatenate((q[..., 1:], q[..., :1]), axis=-1)
