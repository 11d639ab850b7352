"""The horse as MuJoCo MJX simulates it, and what MJX cannot compute itself (see mjx_backend.py).

`mjx_model` is the C model's MJCF with corner spheres for the soles' collisions and the netforce
contact sensors reduced with "none"; `hoof_wrench` rebuilds those sensors in JAX from MJX's
contact data. Both are described, with their measured effect, in `mjx_backend`'s docstring.
"""

from __future__ import annotations

import contextlib
import io
import os
from typing import Any

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.physics.model import sole_geom
from equigait.physics.sim_config import SimConfig

MJX_INTEGRATORS = ("implicitfast", "euler", "rk4")
INSTALL_HINT = "the mjx backend needs JAX and MuJoCo MJX: pip install '.[mjx]'"


def import_mjx() -> tuple[Any, Any]:
    """(jax, mujoco.mjx); mjx prints warp's absence on stdout at import, which would corrupt --json.

    JAX's GPU client takes 75 % of the device's memory when it starts unless told not to; the
    `local` and `ray` executors of `experiment`, `herd` and GE start one process per job, several
    on one GPU, so the mjx backend allocates on demand (XLA_PYTHON_CLIENT_PREALLOCATE=false) unless
    the environment already says otherwise."""
    os.environ.setdefault("XLA_PYTHON_CLIENT_PREALLOCATE", "false")
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            import jax
            from mujoco import mjx
    except ImportError as exc:
        raise ImportError(f"{INSTALL_HINT} ({exc})", name=exc.name) from None
    return jax, mjx


def check_config(config: SimConfig) -> None:
    """Raise ValueError naming the SimConfig field MJX cannot simulate."""
    if config.integrator not in MJX_INTEGRATORS:
        raise ValueError(
            f"SimConfig.integrator {config.integrator!r} is not available in MJX; "
            f"use one of {', '.join(MJX_INTEGRATORS)} with the mjx backend"
        )


CORNER_RADIUS_M = 1e-6  # corner spheres: a tilted sole's corner depth is kept to 1e-6 m (1 - cos tilt)


def mjx_model(spec: Any, config: SimConfig) -> mujoco.MjModel:
    """The horse as MJX simulates it: the C model's MJCF (same bodies, joints, inertias, actuators,
    sensors, keyframe, options) with two changes MJX needs, neither of which moves a state or sensor
    column:
    - each sole box stops colliding and four spheres of radius CORNER_RADIUS_M, centred over its
      bottom corners and touching its bottom face, collide instead (same contype, friction,
      condim, mass 0). MJX's plane-box collision keeps only the corners within 1 mm of the deepest
      one ("manifold points within a 1mm skin depth"), so a hoof rolling onto its toe loses its
      shallower corners, where C MuJoCo keeps every corner below the plane; the spheres give
      C MuJoCo's corner contacts (the same points, to CORNER_RADIUS_M (1 - cos tilt) in depth).
    - the netforce-reduced contact sensors are reduced with "none" (same dimension and address);
      `hoof_wrench` overwrites their columns with the netforce values."""
    import xml.etree.ElementTree as ET

    from equigait.physics.model import build_mjcf, set_ground_friction

    root = ET.fromstring(
        build_mjcf(spec, timestep=config.timestep, friction=config.friction, cone=config.cone)
    )
    r = CORNER_RADIUS_M
    for hoof in names.HOOVES:
        body = root.find(f".//body[@name='{names.hoof_body(hoof)}']")
        sole = None if body is None else body.find(f"geom[@name='{sole_geom(hoof)}']")
        if body is None or sole is None:
            raise ValueError(f"model has no sole geom {sole_geom(hoof)!r}")
        cx, cy, cz = (float(v) for v in sole.get("pos", "0 0 0").split())
        hx, hy, hz = (float(v) for v in sole.get("size", "0 0 0").split())
        for i, (sx, sy) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
            ET.SubElement(
                body, "geom", name=f"{sole_geom(hoof)}_corner{i}", type="sphere", size=repr(r),
                pos=f"{cx + sx * hx!r} {cy + sy * hy!r} {cz - hz + r!r}",
                contype=sole.get("contype", "1"), conaffinity=sole.get("conaffinity", "1"),
                condim=sole.get("condim", "3"), friction=sole.get("friction", "1 0.005 0.0001"), mass="0",
                group="3",
            )  # fmt: skip
        sole.set("contype", "0")
        sole.set("conaffinity", "0")
    m = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    m.opt.timestep = config.timestep
    m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{config.integrator.upper()}")
    set_ground_friction(m, config.friction)
    for hoof in names.HOOVES:
        for i in range(4):
            g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{sole_geom(hoof)}_corner{i}")
            m.geom_friction[g, 0] = config.friction
    contact = m.sensor_type == mujoco.mjtSensor.mjSENS_CONTACT
    m.sensor_intprm[contact & (m.sensor_intprm[:, 1] == 3), 1] = 0
    return m


def hoof_wrench(jnp: Any, mjx: Any, m: Any, d: Any, hooves: tuple[int, ...]) -> Any:
    """(4, 6) per hoof: world-frame force of the floor on the hoof summed over its contacts, and the
    contact centroid weighted by each contact's force magnitude (zeros where there is no force)."""
    from mujoco.mjx._src import support

    con = d._impl.contact
    ncon = int(con.dim.shape[0])
    if ncon == 0:
        return jnp.zeros((len(hooves), 6), dtype=d.qpos.dtype)
    force = jnp.zeros((ncon, 6), dtype=d.qpos.dtype)
    for dim in sorted(set(int(x) for x in np.asarray(con.dim))):
        f, ids = support.contact_force_dim(m, d, dim)
        force = force.at[ids].set(f)
    world = jnp.einsum("ci,cij->cj", force[:, :3], con.frame)  # frame rows: normal, tangents
    geom_body = jnp.asarray(m.geom_bodyid)
    b1, b2 = geom_body[con.geom[:, 0]], geom_body[con.geom[:, 1]]
    rows = []
    for hoof in hooves:
        sign = jnp.where(b2 == hoof, 1.0, jnp.where(b1 == hoof, -1.0, 0.0)).astype(world.dtype)
        fw = world * sign[:, None]
        w = jnp.linalg.norm(fw, axis=1) * (sign != 0)
        total = w.sum()
        pos = jnp.where(total > 0, (w[:, None] * con.pos).sum(axis=0) / jnp.where(total > 0, total, 1.0), 0.0)
        rows.append(jnp.concatenate([fw.sum(axis=0), pos]))
    return jnp.stack(rows)
