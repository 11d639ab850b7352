"""Cross-sections of a closed triangle mesh: the loops where a plane cuts it, and their areas.

The proportion tests measure the skin's girth where it matters (mid-cannon, below the elbow, along
the neck and head) as the area of the mesh's cross-section there, which depends on the surface
itself and not on how many vertices the simplifier happened to leave nearby. Written here rather
than taken from trimesh (not a dependency of the project) so that every environment measures the
same numbers with the same code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Section:
    """The loop of a cross-section around a point, in the plane's own 2-D frame (u, v) at that point."""

    points: np.ndarray  # (K, 2) the loop, in order
    area: float

    @property
    def radius(self) -> float:
        """The radius of the circle with the section's area."""
        return float(np.sqrt(self.area / np.pi))

    @property
    def extent(self) -> np.ndarray:
        """(2,) the loop's extent along u (horizontal where the plane allows) and v."""
        return np.ptp(self.points, axis=0)


def plane_loops(
    positions: np.ndarray, indices: np.ndarray, point: np.ndarray, normal: np.ndarray
) -> list[np.ndarray]:
    """Every closed loop (K, 3) where the plane through `point` normal to `normal` cuts the closed mesh."""
    n = normal / np.linalg.norm(normal)
    d = (positions - point) @ n
    # A vertex exactly on the plane would make the crossing edges ambiguous; count it as above.
    d = np.where(d == 0.0, 1e-15, d)
    above = d[indices] > 0
    crossing = above.any(axis=1) & ~above.all(axis=1)
    # Each crossing triangle gives one segment between two crossing edges; an edge of a closed
    # manifold mesh is shared by exactly two triangles, so the segments chain into closed loops.
    point_of: dict[tuple[int, int], np.ndarray] = {}
    links: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for tri in indices[crossing]:
        ends = []
        for i, j in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            if (d[i] > 0) != (d[j] > 0):
                key = (int(min(i, j)), int(max(i, j)))
                if key not in point_of:
                    t = d[key[0]] / (d[key[0]] - d[key[1]])
                    point_of[key] = positions[key[0]] + t * (positions[key[1]] - positions[key[0]])
                ends.append(key)
        a, b = ends
        links.setdefault(a, []).append(b)
        links.setdefault(b, []).append(a)
    assert all(len(v) == 2 for v in links.values()), "the mesh is not closed where the plane cuts it"
    loops = []
    seen: set[tuple[int, int]] = set()
    for start in links:
        if start in seen:
            continue
        loop, prev, cur = [start], start, links[start][0]
        seen.add(start)
        while cur != start:
            seen.add(cur)
            loop.append(cur)
            nxt = links[cur][0] if links[cur][0] != prev else links[cur][1]
            prev, cur = cur, nxt
        loops.append(np.array([point_of[k] for k in loop]))
    return loops


def _plane_frame(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = normal / np.linalg.norm(normal)
    # u horizontal (perpendicular to Z) unless the plane is itself nearly horizontal.
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def _contains_origin(p: np.ndarray) -> bool:
    """Even-odd rule: does the closed polygon (K, 2) contain (0, 0)?"""
    x, y = p[:, 0], p[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    straddles = (y > 0) != (y2 > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at_zero = x - y * (x2 - x) / (y2 - y)
    return int(np.count_nonzero(straddles & (x_at_zero > 0))) % 2 == 1


def section_around(
    positions: np.ndarray, indices: np.ndarray, point: np.ndarray, normal: np.ndarray
) -> Section:
    """The cross-section loop that encloses `point` (the plane also cuts the other legs, which it ignores)."""
    u, v = _plane_frame(normal)
    around = []
    for loop in plane_loops(positions, indices, point, normal):
        p = np.column_stack(((loop - point) @ u, (loop - point) @ v))
        if _contains_origin(p):
            x, y = p[:, 0], p[:, 1]
            area = 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
            around.append(Section(p, area))
    assert len(around) == 1, f"{len(around)} cross-section loops enclose {point}, expected 1"
    return around[0]
