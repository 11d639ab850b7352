"""bench/lever_search.py and the levers it added to bench/gait_levers.py (`b:`, `off:`), on cases with
known answers: the search's origin is the walk itself, each lever changes what it names by what it
says, and the miss of a walk is its distance outside each check's band (a real MuJoCo run supplies
the metrics; the fields the checks read are then set to chosen values)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import gait_levers as levers  # bench/, on the tests' path (pyproject.toml)
import lever_search as search
from equigait.anatomy import build_spec
from equigait.anatomy.names import joint_names
from equigait.optimise.calibration_data import load_base_gait
from equigait.optimise.default_walk import default_walk
from equigait.physics.rollout import simulate
from equigait.physics.sim_config import SimConfig


def test_the_search_origin_is_the_walk_itself() -> None:
    gait = load_base_gait()
    kp, kv = np.linspace(100.0, 300.0, 22), np.linspace(1.0, 3.0, 22)
    spelled = search.lever_string(np.zeros(search.N_LEVERS))
    assert levers.lever_error(spelled) is None
    g, k, b = levers.apply(spelled, gait, kp, kv, (kp, kv))
    u = np.linspace(0.0, 1.0, 300, endpoint=False)
    for ch in gait.curves:
        np.testing.assert_allclose(g.curve(ch).evaluate_deg(u), gait.curve(ch).evaluate_deg(u), atol=1e-9)
    assert g.period_s == gait.period_s
    np.testing.assert_array_equal(k, kp)
    np.testing.assert_array_equal(b, kv)


def test_offset_and_damping_levers_change_what_they_name() -> None:
    gait = load_base_gait()
    kp, kv = np.full(22, 100.0), np.full(22, 2.0)
    g, k, b = levers.apply("off:hind_hock+hind_fetlock:-2.5/b:hind:0.5", gait, kp, kv, (kp, kv))
    u = np.linspace(0.0, 1.0, 100, endpoint=False)
    for ch in ("hind_hock", "hind_fetlock"):
        np.testing.assert_allclose(
            g.curve(ch).evaluate_deg(u) - gait.curve(ch).evaluate_deg(u), -2.5, atol=1e-12
        )
    assert g.curve("hind_stifle") == gait.curve("hind_stifle")
    hind = np.array(["hind" in j for j in joint_names()])
    np.testing.assert_array_equal(b, np.where(hind, 1.0, 2.0))
    np.testing.assert_array_equal(k, kp)  # springs untouched
    # gains on every joint: the spelling the search uses, as a calibration's uniform s-d double
    _, k_all, _ = levers.apply(f"k:{search.ALL_JOINTS}:1.5", gait, kp, kv, (kp, kv))
    np.testing.assert_array_equal(k_all, np.full(22, 150.0))
    assert "not a number" in str(levers.lever_error("off:prox:x"))
    assert "unknown gait channel" in str(levers.lever_error("off:hoof:1"))


@pytest.fixture(scope="module")
def walked():  # type: ignore[no-untyped-def]
    spec = build_spec(10000.0)
    w = default_walk(spec)
    return simulate(spec, [w.gait], w.kp[None], w.kv[None], SimConfig(cycles=3.0, timestep=0.002)).metrics


def _set(m, **fields):  # type: ignore[no-untyped-def]
    """The real metrics with the checks' fields set to chosen values (one candidate)."""
    base = {
        "speed_mps": np.array([1.0]),
        "duty_factors": np.full((1, 4), 0.60),
        "planted_duty_factors": np.full((1, 4), 0.55),
        "slip_per_stance_m": np.full((1, 4), 0.02),
        "touchdowns_per_cycle": np.ones((1, 4)),
        "fallen": np.array([False]),
        "diverged": np.array([False]),
        "upright_fraction": np.array([1.0]),
        "lateral_drift_m": np.array([0.05]),
        "crab_angle_deg": np.array([0.5]),
        "peak_hoof_load_n_per_kg": np.array([[7.0, 5.0]]),
        "cost_of_transport": np.array([0.4]),
    }
    base.update(fields)
    return replace(m, **base)


def test_a_walk_inside_every_band_misses_nothing_and_each_miss_is_its_distance_outside(walked) -> None:  # type: ignore[no-untyped-def]
    target = 1.0
    assert search.misses(_set(walked), target)[0] == 0.0
    # 20 % short: 0.1 of the Froude speed below the 90 % bound, in units of 0.1
    assert search.misses(_set(walked, speed_mps=np.array([0.8])), target)[0] == pytest.approx(1.0)
    duty = np.array([[0.54, 0.55, 0.56, 0.53]])  # 0.01 + 0.02 below 0.55, in units of 0.05
    assert search.misses(_set(walked, duty_factors=duty), target)[0] == pytest.approx(0.6)
    slip = np.array([[0.035, 0.02, 0.02, 0.02]])  # 5 mm over 3 cm, in units of 1 cm
    assert search.misses(_set(walked, slip_per_stance_m=slip), target)[0] == pytest.approx(0.5)
    td = np.array([[1.0, 1.0, 1.25, 1.0]])  # 0.2 beyond the 0.05 tolerance, in units of 0.05
    assert search.misses(_set(walked, touchdowns_per_cycle=td), target)[0] == pytest.approx(4.0)
    # drift 0.2 m per 10 cycles is 0.4 per 20: 0.1 m over, in units of 0.1 m; crab 3.5 deg: 1.5 over
    assert search.misses(_set(walked, lateral_drift_m=np.array([-0.2])), target)[0] == pytest.approx(1.0)
    assert search.misses(_set(walked, crab_angle_deg=np.array([3.5])), target)[0] == pytest.approx(1.5)
    loads = np.array([[10.5, 7.1]])  # 0.5 N/kg over each bound (fore 10, hind 6.6)
    assert search.misses(_set(walked, peak_hoof_load_n_per_kg=loads), target)[0] == pytest.approx(1.0)
    assert search.misses(_set(walked, cost_of_transport=np.array([0.65])), target)[0] == pytest.approx(0.5)
    fell = _set(walked, fallen=np.array([True]), upright_fraction=np.array([0.25]))
    assert search.misses(fell, target)[0] == pytest.approx(17.5)  # a fall outweighs any walk's miss
    # the margin moves each bound inside: a walk exactly on the bounds misses at margin 1
    edge = _set(walked, speed_mps=np.array([0.9]), duty_factors=np.full((1, 4), 0.55))
    assert search.misses(edge, target)[0] == pytest.approx(0.0, abs=1e-12)
    assert search.misses(edge, target, margin=1.0)[0] == pytest.approx(0.2 + 4 * 0.1)


def test_write_calibration_writes_the_point_it_is_given(tmp_path: Path) -> None:
    """The search's origin written as a calibration is the shipped calibration again (gait, double and
    range); a point with gain levers scales the double by them and changes nothing else."""
    import tomllib

    from equigait.gait.io import load_gait
    from equigait.optimise.calibration_data import load_sd_multipliers

    origin = search.lever_string(np.zeros(search.N_LEVERS))
    search.write_calibration(origin, tmp_path / "same", None, "test")
    assert load_gait(tmp_path / "same" / "base_gait.toml") == load_base_gait()
    km, bm = load_sd_multipliers()
    assert load_sd_multipliers(tmp_path / "same" / "sd_base_range.toml") == pytest.approx((km, bm), rel=1e-12)
    made = tomllib.loads((tmp_path / "same" / "sd_base_range.toml").read_text(encoding="utf-8"))
    shipped = tomllib.loads(search.SHIPPED_RANGE.read_text(encoding="utf-8"))
    assert made["base_range"] == shipped["base_range"]
    assert np.isfinite(made["calibration"]["base_gait_fitness"])
    x = np.zeros(search.N_LEVERS)
    x[4], x[9], x[10] = -2.0, 1.0, -1.0  # period x exp(-0.1), k x exp(0.2), b x exp(-0.3)
    search.write_calibration(search.lever_string(x), tmp_path / "moved", None, "test")
    moved = load_gait(tmp_path / "moved" / "base_gait.toml")
    assert moved.period_s == pytest.approx(load_base_gait().period_s * 0.9048, rel=1e-9)
    assert moved.curves == load_base_gait().curves
    k2, b2 = load_sd_multipliers(tmp_path / "moved" / "sd_base_range.toml")
    assert (k2 / km, b2 / bm) == pytest.approx((1.2214, 0.7408), rel=1e-12)


SHIPPED_X = (
    "0.5772,0.3757,-1.1404,-0.5579,-2.1956,0.1754,-2.3273,-0.5004,-0.5663,0.3409,-2.2560,0.1296,-1.5091"
)


def test_the_shipped_calibration_is_the_lever_search_point(tmp_path: Path) -> None:
    """data/base_gait.toml and the s-d double are what data/base_gait.toml's header says: the
    lever search's point played on the calibration shipped until 2026-12-24 (tests/data)."""
    import tomllib

    from equigait.gait.io import load_gait
    from equigait.optimise.calibration_data import load_sd_multipliers

    pinned = Path(__file__).resolve().parents[1] / "data" / "calibration_aefa186"
    x = np.array([float(v) for v in SHIPPED_X.split(",")])
    search.write_calibration(search.lever_string(x), tmp_path, pinned, "test")
    assert load_gait(tmp_path / "base_gait.toml") == load_base_gait()
    assert load_sd_multipliers(tmp_path / "sd_base_range.toml") == load_sd_multipliers()
    made = tomllib.loads((tmp_path / "sd_base_range.toml").read_text(encoding="utf-8"))
    shipped = tomllib.loads((search.SHIPPED_RANGE).read_text(encoding="utf-8"))
    assert made["base_range"] == shipped["base_range"]
    assert made["calibration"]["base_gait_fitness"] == shipped["calibration"]["base_gait_fitness"]
    assert SHIPPED_X in (search.SHIPPED_RANGE.parent / "base_gait.toml").read_text(encoding="utf-8")


def test_a_harder_condition_misses_nothing_when_it_walks_the_same_walk(walked) -> None:  # type: ignore[no-untyped-def]
    nominal = _set(walked)
    order = nominal.footfall_order
    assert search.same_walk_misses(nominal, nominal)[0] == 0.0
    slower = _set(walked, speed_mps=np.array([0.9]))  # 10 % slower: 0.05 beyond the 5 %, in units of 0.05
    assert search.same_walk_misses(nominal, slower)[0] == pytest.approx(1.0)
    assert search.same_walk_misses(nominal, _set(walked, speed_mps=np.array([0.96])))[0] == 0.0
    other = replace(nominal, footfall_order=tuple("LH,RF,LF,RH" for _ in order))
    assert search.same_walk_misses(nominal, other)[0] == pytest.approx(1.0)
    fell = _set(walked, fallen=np.array([True]), upright_fraction=np.array([0.5]))
    assert search.same_walk_misses(nominal, fell)[0] == pytest.approx(15.0)


def test_a_floor_switched_to_misses_nothing_when_the_walk_walks_on() -> None:
    from floor_switch import Switched

    walks = [
        Switched(False, 1.0, 1.0),  # the same walk
        Switched(False, 0.97, 1.0),  # 3 % slower: inside the 5 %
        Switched(False, 0.9, 1.0),  # 10 % slower: 0.05 beyond, in units of 0.05
        Switched(True, 0.2, 1.0),  # fell after the switch
        Switched(False, 1.0, 1.0, nominal_fell=True),  # no walk to keep
    ]
    np.testing.assert_allclose(search.switch_misses(walks), [0.0, 0.0, 1.0, 15.0, 15.0])
