"""Vectorised unit-quaternion helpers, MuJoCo order (w, x, y, z), last axis of size 4.

MuJoCo's own quaternion functions work on one quaternion at a time; exports handle every bone of
every frame at once, so these broadcast over leading axes.
"""

from __future__ import annotations

import numpy as np


def normalize(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b (apply b, then a)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v (..., 3) by unit quaternions q (..., 4)."""
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def log(q: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, radians) of unit quaternions, taking the short way round."""
    q = np.where(q[..., :1] < 0.0, -q, q)
    s = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., :1])
    # angle / s -> 2 as s -> 0; guard the division rather than special-casing identity.
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-12), 2.0)
    return q[..., 1:] * scale


def exp(rotvec: np.ndarray) -> np.ndarray:
    """Unit quaternion of a rotation vector (inverse of `log`)."""
    angle = np.linalg.norm(rotvec, axis=-1, keepdims=True)
    half = 0.5 * angle
    scale = np.where(angle > 1e-12, np.sin(half) / np.maximum(angle, 1e-12), 0.5)
    return np.concatenate((np.cos(half), rotvec * scale), axis=-1)


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angle (radians, in [0, pi]) taking a to b."""
    dot = np.abs(np.sum(a * b, axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def make_continuous(q: np.ndarray, axis: int = 0) -> np.ndarray:
    """Flip signs along `axis` so consecutive quaternions have a non-negative dot product.

    q and -q are the same rotation, but interpolating between samples of opposite sign takes the
    long way round; animation players interpolate the stored values as they are.
    """
    q = np.moveaxis(q, axis, 0)
    flips = np.sum(q[1:] * q[:-1], axis=-1) < 0.0
    sign = np.concatenate((np.ones((1, *flips.shape[1:])), np.where(flips, -1.0, 1.0)), axis=0)
    sign = np.cumprod(sign, axis=0)
    return np.moveaxis(q * sign[..., None], 0, axis)


def nlerp(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Normalised linear interpolation from a (w=0) to b (w=1) the short way round.

    Accurate to well under a milliradian for the closely spaced samples of a physics recording.
    """
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0.0, -b, b)
    return normalize(a + (b - a) * w[..., None])
