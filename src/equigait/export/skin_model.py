"""The physics model with the exported horse skin added, for MuJoCo's own renderer (`equigait render`).

MuJoCo draws a `skin` (vertices bound to bodies with weights, linear blend skinning) on top of the
simulated bodies; this adds the same surface and weights as the glTF and USD files, bound to the
same bodies at their rest pose, so the video shows what an animator gets. `show` picks what is
drawn: "physics" (the bodies' capsules only), "skin" (the skin only: the horse's visible geoms made
transparent), or "both" (the skin half transparent over the capsules).
"""

from __future__ import annotations

from typing import Final

import mujoco
import numpy as np

from equigait.errors import InputError
from equigait.export.body_mesh import horse_skin_mesh
from equigait.export.skeleton import skeleton_from_model, world_poses

SHOW_CHOICES: Final = ("physics", "skin", "both")
_COAT_RGBA: Final = (0.45, 0.27, 0.14, 1.0)  # the bay coat of the glTF material


def model_with_skin(spec: mujoco.MjSpec, model: mujoco.MjModel, show: str = "skin") -> mujoco.MjModel:
    """`spec` (the MJCF of `model`) compiled with the horse skin added, drawn as `show` says."""
    if show not in SHOW_CHOICES:
        raise InputError(f"--show: expected one of {', '.join(SHOW_CHOICES)}, got {show!r}")
    if show == "physics":
        return model
    skeleton = skeleton_from_model(model)
    skin = horse_skin_mesh(model, skeleton)
    xpos, xquat = world_poses(model, model.qpos0)
    added = spec.add_skin()
    added.name = "horse_skin"
    added.vert = skin.positions.ravel().tolist()
    added.face = skin.indices.ravel().astype(int).tolist()
    added.rgba = [*_COAT_RGBA[:3], 0.5 if show == "both" else 1.0]
    bones, bindpos, bindquat, vertid, vertweight = [], [], [], [], []
    for bone, name in enumerate(skeleton.names):
        rows, slots = np.nonzero((skin.joints == bone) & (skin.weights > 0))
        if rows.size == 0:
            continue
        bones.append(name)
        bindpos += xpos[0, skeleton.body_ids[bone]].tolist()
        bindquat += xquat[0, skeleton.body_ids[bone]].tolist()
        vertid.append(rows.astype(int).tolist())
        vertweight.append(skin.weights[rows, slots].tolist())
    added.bodyname = bones
    added.bindpos = bindpos
    added.bindquat = bindquat
    added.vertid = vertid
    added.vertweight = vertweight
    if show == "skin":
        in_horse = set(int(b) for b in skeleton.body_ids)
        for geom in spec.geoms:
            body = model.body(geom.parent.name).id if geom.parent is not None else 0
            if body in in_horse:
                geom.rgba = [geom.rgba[0], geom.rgba[1], geom.rgba[2], 0.0]
    return spec.compile()
