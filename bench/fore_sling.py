"""A compliant thoracic sling, measured on the default walk: does it lengthen the fore's stance?

The walks' fore duty factor stops at 0.53-0.55 (the band starts at 0.55): each fore hoof lifts
about 0.045 cycle after the other fore lands (bench/results/stance_sweep_2026-12-20.md §1), as if
the trunk, carried on stiff limbs, could stand on only one fore hoof at a time. A horse has no bony
joint between the forelimb and the trunk: the trunk hangs between the scapulae in a muscular sling,
so under load it sinks between the forelimbs, and two fore hooves can share it. This measures
whether that compliance lengthens the fore's double support, and what it does to the landing load.

The model variant: the horse's own MJCF with each fore arm body on a passive slide along the
trunk's vertical axis (a `<arm>_sling` body, 0.5 kg, armature 1 kg), a MuJoCo joint spring of
stiffness K x (mass / 538 kg)^(2/3) N/m (weight over length scaling from the adult: the same
sink under the same share of body weight) and damping `--zeta` x that stiffness (N s/m), its rest
length preloaded so that `--preload` of body weight per fore limb (0.29: the fore pair carries 58 %
standing, [ESTIMATE] from the fore-hind mass split) leaves it at the standing pose. K `rigid` is
the shipped model itself. The walk is the default walk of a calibration folder (the shipped one
by default), optionally changed by one of `bench/gait_levers.py`'s levers; 20 cycles at 1 ms.

    python bench/fore_sling.py [--ages 10000,365] [--K rigid,200000,100000,50000] [--zeta 0.3]
        [--preload 0.29] [--levers base,...] [--calibration DIR] [--cone pyramidal|elliptic]

One row per age, lever and K: falls, speed (Froude target), duty, planted duty, slip per stance,
touchdowns per cycle, peak fore / hind load. Last line: `rows_walking=<rows that stand 20 cycles>/<rows>`.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from equigait.anatomy import HorseSpec  # noqa: E402
from equigait.anatomy.names import joint_names  # noqa: E402
from equigait.physics.metrics_types import Metrics  # noqa: E402
from equigait.physics.model import build_mjcf  # noqa: E402
from gait_levers import check_levers  # noqa: E402
from run_walk import calibration_cone  # noqa: E402
from variant_walks import TIMESTEP_S, parse_stiffnesses, print_variant_table  # noqa: E402

ADULT_KG = 538.0
FORE_ARMS = ("left_fore_arm", "right_fore_arm")


def sling_model(spec: HorseSpec, stiffness: float, damping: float, preload: float) -> mujoco.MjModel:
    """The horse's model with each fore arm on a passive vertical slide (see the module docstring)."""
    root = ET.fromstring(build_mjcf(spec, timestep=TIMESTEP_S))
    trunk = root.find(".//body[@name='trunk']")
    key = root.find(".//key")
    assert trunk is not None and key is not None
    # spring force -K (q - ref) = -(preload x body weight) at q = 0: the standing pose is its rest
    ref = -preload * spec.mass_kg * 9.81 / stiffness
    for name in FORE_ARMS:
        arm = trunk.find(f"body[@name='{name}']")
        assert arm is not None
        at = list(trunk).index(arm)
        trunk.remove(arm)
        sling = ET.Element("body", name=f"{name}_sling", pos=str(arm.get("pos")))
        ET.SubElement(
            sling, "joint", name=f"{name}_slide", type="slide", axis="0 0 1", range="-0.15 0.15",
            stiffness=repr(stiffness), damping=repr(damping), springref=repr(ref), armature="1",
        )  # fmt: skip
        ET.SubElement(sling, "inertial", pos="0 0 0", mass="0.5", diaginertia="0.01 0.01 0.01")
        arm.set("pos", "0 0 0")
        sling.append(arm)
        trunk.insert(at, sling)
    # each slide's coordinate comes just before its limb's joints (bodies are numbered depth first):
    # trunk free joint (7), the neck's joints, then a fore limb's own, then the other's
    qpos = str(key.get("qpos")).split()
    head = sum(1 for j in joint_names() if j in ("neck", "head"))
    per_limb = sum(1 for j in joint_names() if j.startswith("left_fore_"))
    for i in range(len(FORE_ARMS)):
        qpos.insert(7 + head + i * (per_limb + 1), "0")
    key.set("qpos", " ".join(qpos))
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ages", default="10000,365")
    ap.add_argument("--K", default="rigid,200000,100000,50000", help="adult sling stiffness, N/m")
    ap.add_argument("--zeta", type=float, default=0.3, help="damping over stiffness, s")
    ap.add_argument("--preload", type=float, default=0.29, help="body-weight share per fore limb at rest")
    ap.add_argument("--levers", default="base")
    ap.add_argument("--cycles", type=float, default=20.0)
    ap.add_argument("--calibration", type=Path, default=None)
    ap.add_argument("--cone", default=None, help="friction cone (default: the calibration's own)")
    a = ap.parse_args()
    levers = a.levers.split(",")
    check_levers(levers, "fore_sling.py")
    stiffnesses = parse_stiffnesses(a.K, "N/m", "fore_sling.py")
    cone = a.cone or calibration_cone(a.calibration)
    print(f"cone={cone}")

    def model_for(spec: HorseSpec, k: float) -> mujoco.MjModel:
        ks = k * (spec.mass_kg / ADULT_KG) ** (2.0 / 3.0)
        return sling_model(spec, ks, a.zeta * ks, a.preload)

    def loads(m: Metrics) -> str:
        load = np.asarray(m.peak_hoof_load_n_per_kg[0])
        return f"{load[0]:.2f} / {load[1]:.2f} |"

    print_variant_table(
        [float(x) for x in a.ages.split(",")],
        levers,
        stiffnesses,
        unit="N/m",
        model_for=model_for,
        cycles=a.cycles,
        calibration=a.calibration,
        cone=cone,
        extra_header=("peak load fore / hind N/kg",),
        extra_cells=loads,
    )


if __name__ == "__main__":
    main()
