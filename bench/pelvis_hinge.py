"""A mobile pelvis, measured on the default walk: does a lumbosacral hinge keep the hind hoof planted?

The trunk is one rigid body and the hips hang from it. A real horse's pelvis pitches on the
lumbosacral joint, so the hind limb's angle to the world need not follow the trunk's exactly;
whether that compliance lets a stance hind hoof stay put (the walks slide 3-4.6 cm per hind stance
on the longer strides, bench/results/speed_levers_2026-12-24.md §10) is what this measures.

The model variant: the horse's own MJCF with both thighs moved into a `pelvis` body hinged on the
trunk at the lumbosacral point, `--dx` m ahead of and `--dz` m above the hip joints ([ESTIMATE]:
the lumbosacral joint lies over the tuber sacrale, dorsal to the hip joint; equine-data.md gives
no pelvis dimension but "~0.30 m" tuber coxae -> hip, item 2.2). The hinge is passive, a MuJoCo
joint spring towards standing: stiffness K x (mass / 538 kg)^(4/3) N m/rad (mass x length
scaling from the adult) and damping `--zeta` x that stiffness (N m s/rad). `--pelvis-mass` kg
(adult, scaled with mass) move from the trunk into the pelvis body (at the hip joints): 0.5 kg
isolates the compliance; 30 kg also moves mass back. K `rigid` is the shipped model itself. The
gait and gains are the default walk's (the shipped base gait moved to the horse, on its calibrated
gains), optionally changed by one of `bench/gait_levers.py`'s levers; 20 cycles at 1 ms.

    python bench/pelvis_hinge.py [--ages 10000,700,365] [--K rigid,20000,50000,100000,1e7]
        [--zeta 0.3] [--dx 0.15] [--dz 0.30] [--pelvis-mass 0.5] [--levers base,...]

One row per age, lever and K: falls, speed (Froude target), duty, planted duty, slip per stance,
touchdowns per cycle. Last line: `rows_walking=<rows that stand 20 cycles>/<rows>`.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import HorseSpec  # noqa: E402
from equigait.anatomy.names import joint_names  # noqa: E402
from equigait.physics.model import build_mjcf  # noqa: E402
from gait_levers import check_levers  # noqa: E402
from variant_walks import TIMESTEP_S, parse_stiffnesses, print_variant_table  # noqa: E402

ADULT_KG = 538.0


def pelvis_model(
    spec: HorseSpec, stiffness: float, damping: float, dx: float, dz: float, mass_kg: float
) -> mujoco.MjModel:
    """The horse's model with its thighs on a passive lumbosacral hinge (see the module docstring)."""
    root = ET.fromstring(build_mjcf(spec, timestep=TIMESTEP_S))
    trunk = root.find(".//body[@name='trunk']")
    key = root.find(".//key")
    assert trunk is not None and key is not None
    thighs = [b for b in trunk.findall("body") if str(b.get("name")).endswith("hind_thigh")]
    pelvis = ET.SubElement(trunk, "body", name="pelvis", pos=f"{dx} 0 {dz}")
    ET.SubElement(
        pelvis, "joint", name="lumbosacral", type="hinge", axis="0 1 0", range="-0.35 0.35",
        stiffness=repr(stiffness), damping=repr(damping), armature="0.05",
    )  # fmt: skip
    ET.SubElement(pelvis, "inertial", pos=f"{-dx} 0 {-dz}", mass=repr(mass_kg), diaginertia="0.5 0.5 0.5")
    for thigh in thighs:
        trunk.remove(thigh)
        x, y, z = (float(v) for v in str(thigh.get("pos")).split())
        thigh.set("pos", f"{x - dx!r} {y!r} {z - dz!r}")
        pelvis.append(thigh)
    inertial = trunk.find("inertial")
    assert inertial is not None
    inertial.set("mass", repr(float(str(inertial.get("mass"))) - mass_kg))
    # the hinge's coordinate sits after the fore limbs' (bodies are numbered depth first)
    qpos = str(key.get("qpos")).split()
    fore = sum(1 for j in joint_names() if "fore" in j or j in ("neck", "head"))
    qpos.insert(7 + fore, "0")
    key.set("qpos", " ".join(qpos))
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000,700,365")
    ap.add_argument("--K", default="rigid,20000,50000,100000,1e7", help="adult hinge stiffness, N m/rad")
    ap.add_argument("--zeta", type=float, default=0.3, help="damping over stiffness, s")
    ap.add_argument("--dx", type=float, default=0.15)
    ap.add_argument("--dz", type=float, default=0.30)
    ap.add_argument("--pelvis-mass", type=float, default=0.5, help="adult kg moved from the trunk")
    ap.add_argument("--levers", default="base")
    ap.add_argument("--cycles", type=float, default=20.0)
    a = ap.parse_args()
    levers = a.levers.split(",")
    check_levers(levers, "pelvis_hinge.py")
    stiffnesses = parse_stiffnesses(a.K, "N m/rad", "pelvis_hinge.py")

    def model_for(spec: HorseSpec, k: float) -> mujoco.MjModel:
        scale = spec.mass_kg / ADULT_KG
        kh = k * scale ** (4.0 / 3.0)
        return pelvis_model(spec, kh, a.zeta * kh, a.dx, a.dz, a.pelvis_mass * scale)

    print_variant_table(
        [float(x) for x in a.ages.split(",")],
        levers,
        stiffnesses,
        unit="N m/rad",
        model_for=model_for,
        cycles=a.cycles,
    )


if __name__ == "__main__":
    main()
