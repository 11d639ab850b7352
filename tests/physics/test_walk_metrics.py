"""Credible-walk measures on cases with known answers (synthetic arrays), and on the real simulation."""

from __future__ import annotations

import numpy as np
import pytest

from equigait.physics.walk_metrics import contact_point_speed, trunk_yaw, walk_measures

DT = 0.01
MASS = 100.0
G = 9.81


def _base(nt: int = 400, period: float = 1.0):
    nb = 1
    contact = np.zeros((nb, nt, 4), dtype=bool)
    normal = np.zeros((nb, nt, 4))
    slip = np.zeros((nb, nt, 4))
    xy = np.zeros((nb, nt, 2))
    xy[0, :, 0] = np.arange(nt) * DT * 1.5  # 1.5 m/s along +x
    quat = np.zeros((nb, nt, 4))
    quat[..., 0] = 1.0
    power = np.zeros((nb, nt, 2))
    mask = np.zeros((nb, nt))
    start, end = np.array([100]), np.array([300])  # two cycles of 1 s
    mask[0, 100:300] = 1.0
    return dict(
        contact=contact,
        normal_force=normal,
        slip_speed=slip,
        trunk_xy=xy,
        trunk_quat=quat,
        joint_power=power,
        mask=mask,
        start=start,
        end=end,
        period_s=np.array([period]),
        distance_m=np.array([3.0]),
        dt=DT,
        mass_kg=MASS,
        measured_cycles=2,
        gravity=G,
    )


def _stance(a: dict, hoof: int, t0: int, t1: int) -> None:
    a["contact"][0, t0:t1, hoof] = True
    a["normal_force"][0, t0:t1, hoof] = 300.0


def test_planted_slip_and_touchdowns_known_answer() -> None:
    a = _base()
    # LF: stance 0.6 of each cycle, sliding at 0.5 m/s in the first 0.2 s of it -> planted 0.4,
    # slid 0.1 m per stance, 1 touchdown per cycle
    for c in (0, 1, 2):
        t0 = 100 * c + 20
        _stance(a, 0, t0, t0 + 60)
        a["slip_speed"][0, t0 : t0 + 20, 0] = 0.5
    # RF: two touchdowns per cycle
    for c in (0, 1, 2):
        _stance(a, 1, 100 * c + 10, 100 * c + 40)
        _stance(a, 1, 100 * c + 60, 100 * c + 90)
    w = walk_measures(**a)
    assert w.planted_duty_factors[0, 0] == pytest.approx(0.4)
    assert w.slip_per_stance_m[0, 0] == pytest.approx(0.1)
    assert w.touchdowns_per_cycle[0, 0] == pytest.approx(1.0)
    assert w.touchdowns_per_cycle[0, 1] == pytest.approx(2.0)
    assert w.planted_duty_factors[0, 1] == pytest.approx(0.6)
    assert np.isnan(w.slip_per_stance_m[0, 2])  # LH never stands


def test_peak_load_is_the_smoothed_per_cycle_peak() -> None:
    a = _base()
    # a one-sample spike of 10 kN is smoothed over 20 ms (2 samples at 10 ms): 5 kN -> 50 N/kg
    a["normal_force"][0, 150, 0] = 10_000.0
    a["normal_force"][0, 250, 1] = 2_000.0
    w = walk_measures(**a)
    # per cycle: LF peaks 5000 in cycle 0, 0 in cycle 1; RF 0 in cycle 0, 1000 in cycle 1; the
    # mean of the four per-cycle per-hoof peaks
    assert w.peak_hoof_load_n_per_kg[0, 0] == pytest.approx((5000 + 0 + 0 + 1000) / 4 / MASS)
    assert w.peak_hoof_load_n_per_kg[0, 1] == 0.0


def test_cost_of_transport_counts_each_joint() -> None:
    a = _base()
    # joint 0 does +100 W, joint 1 absorbs -100 W: the summed power cancels, the work does not
    a["joint_power"][0, :, 0] = 100.0
    a["joint_power"][0, :, 1] = -100.0
    w = walk_measures(**a)
    energy = 200.0 * 2.0  # 200 W of |power| over the 2 s window
    assert w.energy_j[0] == pytest.approx(energy)
    assert w.cost_of_transport[0] == pytest.approx(energy / (MASS * G * 3.0))
    assert w.positive_work_cot[0] == pytest.approx(100.0 * 2.0 / (MASS * G * 3.0))
    assert w.mechanical_power_w_per_kg[0] == pytest.approx(200.0 / MASS)


def test_drift_heading_and_crab_known_answer() -> None:
    a = _base()
    nt = a["trunk_xy"].shape[1]
    # travel at 10 deg to +x with the trunk facing +x: crab -10 deg, no heading change
    ang = np.deg2rad(10.0)
    s = np.arange(nt) * DT * 1.5
    a["trunk_xy"][0, :, 0] = s * np.cos(ang)
    a["trunk_xy"][0, :, 1] = s * np.sin(ang)
    w = walk_measures(**a)
    assert w.crab_angle_deg[0] == pytest.approx(-10.0)
    assert w.heading_change_deg[0] == pytest.approx(0.0)
    # 2 cycles cover 3 m of path: sideways 3 sin(10 deg), scaled to 10 cycles
    assert w.lateral_drift_m[0] == pytest.approx(3.0 * np.sin(ang) * 5.0)
    # now turn the trunk with the travel: no crab, heading change = yaw over the window
    yaw = np.full(nt, ang)
    yaw[200:] = ang + np.deg2rad(5.0)
    a["trunk_quat"][0, :, 0] = np.cos(yaw / 2)
    a["trunk_quat"][0, :, 3] = np.sin(yaw / 2)
    w = walk_measures(**a)
    assert w.heading_change_deg[0] == pytest.approx(5.0)
    np.testing.assert_allclose(np.rad2deg(trunk_yaw(a["trunk_quat"][0, [0, 300]])), [10.0, 15.0])


def test_contact_point_speed_is_the_material_velocity() -> None:
    hoof = np.zeros((1, 4, 3))
    contact = np.zeros((1, 4, 3))
    contact[0, :, 0] = 0.1  # contact point 10 cm ahead of the hoof frame
    lin = np.zeros((1, 4, 3))
    ang = np.zeros((1, 4, 3))
    # pivoting about the contact point: the frame moves, the material at the contact does not
    ang[0, 0, 1] = 2.0  # rad/s about y
    lin[0, 0] = -np.cross(ang[0, 0], contact[0, 0] - hoof[0, 0])
    # sliding straight: 0.3 m/s sideways
    lin[0, 1, 1] = 0.3
    v = contact_point_speed(hoof, lin, ang, contact)
    assert v[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert v[0, 1] == pytest.approx(0.3)
