"""build_spec: age (+ base data, growth curves, conformation) -> HorseSpec.

Scaling rules (fractions f of mature from the growth file, times the conformation factors):
- every segment mass x f_body_mass (total mass follows the body-mass curve exactly);
- hip-joint height, withers height and all vertical trunk offsets x f_hip_height;
- cannons x f_distal_limb (mature from the plateau age); pasterns and hooves x f_hip_height;
  the proximal limb segments (arm incl. scapula and forearm; thigh and gaskin) take up the rest of
  the limb height, so each limb reaches exactly base height x f_hip_height;
- trunk, neck and head lengths and horizontal trunk offsets x f_body_length;
- trunk radius x f_chest_girth; stance width and hoof sole x f_chest_width;
- limb, neck and head radii x sqrt(f_mass / f_length) (constant density);
- inertia from mass and geometry: I_transverse = m (k L)^2, I_long = m r^2 / 2; the trunk is a
  solid cylinder of its length and radius.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from types import MappingProxyType

from equigait.anatomy import names
from equigait.anatomy.base_model import BaseModel, SegmentData, load_base_model
from equigait.anatomy.growth import GrowthCurves, load_growth
from equigait.anatomy.spec import Box, Capsule, HorseSpec, JointSpec, SegmentSpec, Vec3
from equigait.anatomy.standing import FLEX_SIGN, axial_alphas, direction, fore_alphas, hind_alphas
from equigait.errors import InputError

CONFORMATION_KEYS = ("mass", "height", "length", "girth", "width")
CONFORMATION_RANGE = (0.5, 2.0)

_PROXIMAL = {"fore": ("arm", "forearm"), "hind": ("thigh", "gaskin")}


def build_spec(
    age_days: float,
    *,
    growth: GrowthCurves | None = None,
    base: BaseModel | None = None,
    conformation: Mapping[str, float] | None = None,
) -> HorseSpec:
    """The horse at `age_days` (ages past maturity give the base model)."""
    growth = growth if growth is not None else load_growth()
    base = base if base is not None else load_base_model()
    age = _check_age(age_days, growth)
    conf = check_conformation(conformation)
    fr = growth.fractions(age)
    mass_r = fr["body_mass"] * conf["mass"]
    h_r = fr["hip_height"] * conf["height"]
    len_r = fr["body_length"] * conf["length"]
    girth_r = fr["chest_girth"] * conf["girth"]
    width_r = fr["chest_width"] * conf["width"]
    cannon_r = fr["distal_limb"] * conf["height"]
    mass_scale = base.mass_scale * mass_r

    limbs = {limb: _limb_pieces(base, limb, h_r, cannon_r) for limb in names.LIMBS}
    hip_h = limbs["hind"][1]
    fore_h = limbs["fore"][1]
    t = base.trunk
    half_w = t["stance_half_width_m"] * width_r

    segments: list[SegmentSpec] = [_trunk(base, mass_scale, hip_h, len_r, girth_r, h_r)]
    ax = axial_alphas(base)
    neck_vec = _scaled(direction(ax["neck"]), base.segments["neck"].length_m * len_r)
    head_vec = _scaled(direction(ax["head"]), base.segments["head"].length_m * len_r)
    neck_pos = (t["neck_base_forward_of_hip_m"] * len_r, 0.0, t["neck_base_above_hip_m"] * h_r)
    segments.append(
        _segment("neck", "trunk", neck_pos, [neck_vec], base.segments["neck"], mass_scale, mass_r, len_r)
    )
    segments.append(
        _segment(
            "head", "neck", _sum([neck_vec]), [head_vec], base.segments["head"], mass_scale, mass_r, len_r
        )
    )

    attach = {"fore": (t["hip_to_scapula_m"] * len_r, fore_h - hip_h), "hind": (0.0, 0.0)}
    for limb in names.LIMBS:
        pieces, _, scales = limbs[limb]
        for side in names.SIDES:
            y = half_w if side == "left" else -half_w
            prefix = names.limb_prefix(side, limb)
            parent, pos = "trunk", (attach[limb][0], y, attach[limb][1])
            for seg in names.limb_segments(limb):
                data = base.segments[f"{limb}_{seg}"]
                spec = _segment(
                    f"{prefix}_{seg}", parent, pos, pieces[seg], data, mass_scale, mass_r, scales[seg]
                )
                if seg == "hoof":
                    spec = _with_sole(spec, data, width_r, h_r)
                segments.append(spec)
                parent, pos = spec.name, _sum(pieces[seg])

    joints = _joints(base)
    withers = (fore_h / h_r + t["withers_above_scapula_m"]) * h_r
    return HorseSpec(
        age_days=age,
        breed=f"{base.breed} (growth: {growth.breed})",
        mass_kg=sum(s.mass_kg for s in segments),
        hip_height_m=hip_h,
        withers_height_m=withers,
        body_length_m=t["length_m"] * len_r,
        stance_half_width_m=half_w,
        trunk_height_m=hip_h,
        segments=tuple(segments),
        joints=joints,
        conformation=MappingProxyType(dict(conf)),
        fractions=MappingProxyType(dict(fr)),
        sources=MappingProxyType({"base": base.source, "growth": growth.source}),
    )


def check_conformation(conformation: Mapping[str, float] | None) -> dict[str, float]:
    out = dict.fromkeys(CONFORMATION_KEYS, 1.0)
    if conformation is None:
        return out
    lo, hi = CONFORMATION_RANGE
    for key, value in conformation.items():
        if key not in out:
            raise InputError(
                f"unknown dimension '{key}' (expected one of: {', '.join(CONFORMATION_KEYS)})",
                source="conformation",
            )
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
            raise InputError(f"'{key}' must be a finite number, got {value!r}", source="conformation")
        if not lo <= float(value) <= hi:
            raise InputError(f"'{key}' = {value} is out of range [{lo}, {hi}]", source="conformation")
        out[key] = float(value)
    return out


def _check_age(age_days: object, growth: GrowthCurves) -> float:
    if isinstance(age_days, bool) or not isinstance(age_days, numbers.Real):
        raise InputError(f"age must be a number of days, got {age_days!r}", source="age_days")
    age = float(age_days)
    if not math.isfinite(age):
        raise InputError(f"age must be a finite number of days, got {age_days!r}", source="age_days")
    if age < growth.youngest_age_days:
        raise InputError(
            f"age {age:g} d is below the youngest supported age {growth.youngest_age_days:g} d "
            f"(field 'youngest_age_days' of {growth.source})",
            source="age_days",
        )
    return age


def _limb_pieces(
    base: BaseModel, limb: str, h_r: float, cannon_r: float
) -> tuple[dict[str, list[tuple[float, float]]], float, dict[str, float]]:
    """Per segment the (x, z) vectors of its drawn pieces at this age, the limb's attachment height
    above ground, and each segment's length scale."""
    alphas = fore_alphas(base) if limb == "fore" else hind_alphas(base)
    seg = base.segments
    raw: dict[str, list[tuple[float, float]]] = {}
    for name in names.limb_segments(limb):
        length = seg[f"{limb}_{name}"].length_m
        raw[name] = [_scaled(direction(alphas[name]), length)]
    if limb == "fore":
        scap = _scaled(direction(alphas["scapula"]), seg["fore_arm"].extra["scapula_length_m"])
        raw["arm"] = [scap, *raw["arm"]]
    drop = {name: -sum(z for _, z in vecs) for name, vecs in raw.items()}
    base_height = sum(drop.values())
    scales = {name: h_r for name in raw}
    scales["cannon"] = cannon_r
    distal = sum(drop[n] * scales[n] for n in raw if n not in _PROXIMAL[limb])
    prox = sum(drop[n] for n in _PROXIMAL[limb])
    s = (base_height * h_r - distal) / prox
    if not s > 0.1:
        raise InputError(
            f"the {limb} limb's upper segments would shrink to {s:.2f} of mature length: "
            "height scale too small for the mature cannon length",
            source="conformation",
        )
    for n in _PROXIMAL[limb]:
        scales[n] = s
    pieces = {n: [_scaled(v, scales[n]) for v in vecs] for n, vecs in raw.items()}
    return pieces, base_height * h_r, scales


def _trunk(
    base: BaseModel, mass_scale: float, hip_h: float, len_r: float, girth_r: float, h_r: float
) -> SegmentSpec:
    t = base.trunk
    m = t["mass_kg"] * mass_scale
    length, r = t["length_m"] * len_r, t["radius_m"] * girth_r
    com = (t["com_forward_of_hip_m"] * len_r, 0.0, -t["com_below_hip_m"] * h_r)
    half = max(length / 2.0 - r, 1e-3)
    cap = Capsule((com[0] - half, 0.0, com[2]), (com[0] + half, 0.0, com[2]), r)
    transverse = m * (3.0 * r * r + length * length) / 12.0
    return SegmentSpec(
        name="trunk",
        parent="world",
        pos_m=(0.0, 0.0, hip_h),
        length_m=length,
        radius_m=r,
        mass_kg=m,
        com_m=com,
        inertia_kgm2=(m * r * r / 2.0, transverse, transverse),
        inertia_quat=(1.0, 0.0, 0.0, 0.0),
        capsules=(cap,),
    )


def _segment(
    name: str,
    parent: str,
    pos: Sequence[float],
    pieces: Sequence[tuple[float, float]],
    data: SegmentData,
    mass_scale: float,
    mass_r: float,
    length_scale: float,
) -> SegmentSpec:
    """mass_scale: file mass -> model mass (renormalisation x growth); mass_r: growth x conformation
    only, so the mature model keeps the file's radii."""
    m = data.mass_kg * mass_scale
    r = data.radius_m * math.sqrt(mass_r / length_scale)
    chord = _sum(pieces)
    chord_len = math.hypot(chord[0], chord[2])
    ux, uz = chord[0] / chord_len, chord[2] / chord_len
    beta = math.atan2(ux, uz)  # rotation about +Y taking the principal z axis onto the chord
    transverse = m * (data.k_over_length * chord_len) ** 2
    caps: list[Capsule] = []
    start: Vec3 = (0.0, 0.0, 0.0)
    for dx, dz in pieces:
        end: Vec3 = (start[0] + dx, 0.0, start[2] + dz)
        caps.append(Capsule(start, end, r))
        start = end
    own_length = data.length_m * length_scale
    return SegmentSpec(
        name=name,
        parent=parent,
        pos_m=(float(pos[0]), float(pos[1]), float(pos[2])),
        length_m=own_length,
        radius_m=r,
        mass_kg=m,
        com_m=(data.com_fraction * chord[0], 0.0, data.com_fraction * chord[2]),
        inertia_kgm2=(transverse, transverse, m * r * r / 2.0),
        inertia_quat=(math.cos(beta / 2.0), 0.0, math.sin(beta / 2.0), 0.0),
        capsules=tuple(caps),
    )


def _with_sole(spec: SegmentSpec, data: SegmentData, width_r: float, h_r: float) -> SegmentSpec:
    end = spec.capsules[-1].end_m
    thick = data.extra["sole_thickness_m"] * h_r
    half = (
        data.extra["sole_length_m"] * width_r / 2.0,
        data.extra["sole_width_m"] * width_r / 2.0,
        thick / 2.0,
    )
    center = (end[0] + data.extra["sole_forward_m"] * width_r, 0.0, end[2] + thick / 2.0)
    # The drawn hoof stops above the sole so it never pokes through the ground.
    r = min(spec.radius_m, spec.length_m / 2.0)
    cap = Capsule((0.0, 0.0, 0.0), (end[0], 0.0, end[2] + r), r)
    return SegmentSpec(**{**spec.__dict__, "capsules": (cap,), "sole": Box(center, half)})


def _joints(base: BaseModel) -> tuple[JointSpec, ...]:
    out: list[JointSpec] = []
    for axial, parent in (("neck", "trunk"), ("head", "neck")):
        out.append(_joint(base, axial, axial, parent, axial))
    for limb in names.LIMBS:
        for side in names.SIDES:
            prefix = names.limb_prefix(side, limb)
            parent = "trunk"
            for seg, joint in zip(names.limb_segments(limb), names.limb_joints(limb), strict=True):
                child = f"{prefix}_{seg}"
                out.append(_joint(base, f"{limb}_{joint}", f"{prefix}_{joint}", parent, child))
                parent = child
    return tuple(out)


def _joint(base: BaseModel, channel: str, name: str, parent: str, child: str) -> JointSpec:
    d = base.joints[channel]
    return JointSpec(
        name=name,
        parent=parent,
        child=child,
        axis=(0.0, float(FLEX_SIGN[channel]), 0.0),
        standing_angle_deg=d.standing_angle_deg,
        range_deg=(d.min_deg, d.max_deg),
    )


def _scaled(v: tuple[float, float], s: float) -> tuple[float, float]:
    return v[0] * s, v[1] * s


def _sum(pieces: Sequence[tuple[float, float]]) -> Vec3:
    return (sum(p[0] for p in pieces), 0.0, sum(p[1] for p in pieces))
