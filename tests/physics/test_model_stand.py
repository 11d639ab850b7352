"""Every age stands for 5 s on its default gains: trunk height held, four hooves down, ~57:43 fore:hind."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from equigait.anatomy import (
    build_spec,
    load_base_model,
    load_growth,
    mature_age_days,
    names,
    youngest_age_days,
)
from equigait.physics.model import STAND_KEY, build_model

GROWTH = load_growth()
BASE = load_base_model()
AGES = [youngest_age_days(GROWTH), 140.0, 300.0, 588.0, mature_age_days(GROWTH)]


def stand(age: float, seconds: float = 5.0, conformation: dict[str, float] | None = None) -> dict[str, float]:
    spec = build_spec(age, growth=GROWTH, base=BASE, conformation=conformation)
    m = build_model(spec)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(STAND_KEY).id)
    mujoco.mj_forward(m, d)
    pos = m.sensor(names.TRUNK_POS_SENSOR).adr[0]
    touch = np.array([m.sensor(names.touch_sensor(h)).adr[0] for h in names.HOOVES])
    z0 = float(d.sensordata[pos + 2])
    steps, last = int(round(seconds / m.opt.timestep)), int(round(1.0 / m.opt.timestep))
    loads = np.zeros((last, 4))
    for i in range(steps):
        mujoco.mj_step(m, d)
        if i >= steps - last:
            loads[i - (steps - last)] = d.sensordata[touch]
    mean = loads.mean(axis=0)
    return {
        "finite": bool(np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.sensordata))),
        "drop": (z0 - float(d.sensordata[pos + 2])) / z0,
        "fore": float(mean[:2].sum() / mean.sum()),
        "min_touch_end": float(d.sensordata[touch].min()),
        "load_over_weight": float(mean.sum() / (spec.mass_kg * 9.81)),
        "max_joint_dev_deg": float(np.degrees(np.abs(d.qpos[7:]).max())),
        "drift_m": float(np.hypot(d.qpos[0], d.qpos[1])),
    }


@pytest.mark.parametrize("age", AGES, ids=[f"{a:g}d" for a in AGES])
def test_horse_stands_on_default_gains(age: float) -> None:
    r = stand(age)
    assert r["finite"]
    assert abs(r["drop"]) < 0.05
    assert r["min_touch_end"] > 0.0  # all four hooves loaded at the end
    assert 0.55 <= r["fore"] <= 0.60
    assert r["load_over_weight"] == pytest.approx(1.0, abs=0.02)  # at rest: hooves carry the whole weight
    assert r["max_joint_dev_deg"] < 8.0  # holds its standing angles
    assert r["drift_m"] < 0.1  # no creeping over the ground


def test_varied_herd_member_stands() -> None:
    r = stand(300.0, conformation={"height": 0.9, "mass": 1.15, "width": 0.9, "length": 1.1, "girth": 1.1})
    assert r["finite"] and abs(r["drop"]) < 0.05 and r["min_touch_end"] > 0.0
    assert 0.55 <= r["fore"] <= 0.60
