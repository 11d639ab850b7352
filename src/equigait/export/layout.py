"""Where the horses of a herd stand in a shared scene: side by side in rows, seen from the side.

Rows run along the walking direction (Y-up +Z, MuJoCo +X), so a camera on the horses' left sees
every horse of a row beside the next instead of behind it; further rows stand behind the first,
each shifted half a place so a raised camera sees between them. The viewer (`viewer/static/
viewer.js`, `herdLayout`) uses the same rule, so USD herd stages and the browser agree.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

ROW_GAP = 0.35  # fraction of the longest horse left free between neighbours in a row
ROW_SPACING = 2.2  # rows apart, in widths of the widest horse (room to look between them)


def row_sizes(count: int) -> list[int]:
    """Horses in each row: at most 6, as few rows as that allows, lengths differing by at most one."""
    rows = max(1, math.ceil(count / 6))
    base, extra = divmod(count, rows)
    return [base + (1 if r < extra else 0) for r in range(rows)] if count > 0 else []


def per_row(count: int) -> int:
    """Horses in the longest row (see `row_sizes`)."""
    return max(row_sizes(count), default=1)


def herd_layout(count: int, length_m: float, width_m: float) -> list[tuple[float, float, float]]:
    """Y-up (x lateral, y up, z forward) positions of `count` horses, centred on the origin.

    Horses fill the rows in order (`row_sizes`), each row centred, the odd rows shifted half a place.
    """
    sizes = row_sizes(count)
    rows = len(sizes)
    step = length_m * (1.0 + ROW_GAP)
    spacing = max(width_m * ROW_SPACING, 1.0)
    xz = []
    for row, in_row in enumerate(sizes):
        shift = 0.5 * step if row % 2 else 0.0
        for place in range(in_row):
            xz.append(((row - (rows - 1) / 2) * spacing, (place - (in_row - 1) / 2) * step + shift))
    # The odd rows' half-place shift moves the herd forward; centre its extent on the origin again.
    mid = 0.5 * (min(z for _, z in xz) + max(z for _, z in xz)) if xz else 0.0
    return [(round(x, 6), 0.0, round(mid - z, 6)) for x, z in xz]


def footprint(model: mujoco.MjModel) -> tuple[float, float]:
    """(length, width) in metres of the horse standing (model.qpos0), from its geoms' bounding spheres."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    horse = np.flatnonzero(model.geom_bodyid > 0)
    r = model.geom_rbound[horse][:, None]
    lo, hi = (data.geom_xpos[horse] - r).min(axis=0), (data.geom_xpos[horse] + r).max(axis=0)
    return float(hi[0] - lo[0]), float(hi[1] - lo[1])
