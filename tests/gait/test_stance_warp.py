"""bench/gait_levers.py's stance time warp, on cases with known answers (the bench replays it on the
default walks; here only the mapping and the refit are checked, no simulation)."""

from __future__ import annotations

import numpy as np

import gait_levers as levers  # bench/, on the tests' path (pyproject.toml)
from equigait.optimise.calibration_data import load_base_gait


def test_warp_maps_the_new_stance_onto_the_old_one() -> None:
    a, b, s = 0.04, 0.03, levers.SEED_STANCE
    u = np.array([-a, 0.0, s + b, 1.0 - a, 0.5 * (s + b - a)])
    old = levers.warp_phase(u, a, b)
    # the new stance's ends land on the old stance's ends, its middle on the old middle
    np.testing.assert_allclose(old[[0, 2, 3]], [0.0, s, 0.0], atol=1e-12)
    np.testing.assert_allclose(old[4], 0.5 * s, atol=1e-12)
    assert 0.0 < old[1] < s  # phase 0 is now inside the stance, a / (s + a + b) of the way in
    np.testing.assert_allclose(old[1], a / (s + a + b) * s, atol=1e-12)
    x = np.linspace(0.0, 1.0, 1001, endpoint=False)
    np.testing.assert_allclose(levers.warp_phase(x, 0.0, 0.0), x, atol=1e-12)  # no warp: identity
    assert np.all(np.diff(levers.warp_phase(x, a, b)[np.argsort(np.mod(x + a, 1.0))]) >= 0)  # monotone


def test_zero_warp_refits_the_base_gait() -> None:
    gait = load_base_gait()
    same = levers.warped(gait, 0.0, 0.0)
    x = np.linspace(0.0, 1.0, 400, endpoint=False)
    for ch in levers.limb_channels():
        # harmonics below the refit's 0.3 deg threshold are dropped: within that of the original
        err = np.max(np.abs(same.curves[ch].evaluate_deg(x) - gait.curves[ch].evaluate_deg(x)))
        assert err < 0.6, (ch, err)
    assert same.curves["neck"] == gait.curves["neck"] and same.period_s == gait.period_s
    shifted = levers.warped(gait, 0.05, 0.0)
    # the warped hoof curve reaches at new phase -0.05 what the base curve had at phase 0
    for ch in ("fore_shoulder", "hind_hip"):
        assert (
            abs(
                shifted.curves[ch].evaluate_deg(np.array([-0.05]))[0]
                - gait.curves[ch].evaluate_deg(np.array([0.0]))[0]
            )
            < 0.6
        )


def test_lever_spelling_is_checked_and_joined_levers_apply_in_turn() -> None:
    for good in (
        "base",
        "warp:0:0.05",
        "amp:prox:1.2",
        "amp:fore_shoulder+hind_hip:1.1",
        "k:coffin:0.5",
        "sd:1.6:0.5",
        "amp:prox:1.2/sd:1.6:0.5",
    ):
        assert levers.lever_error(good) is None, good
    for bad, why in (
        ("amp:prox", "expected"),
        ("sd:1:x", "not a number"),
        ("amp:foo:1.2", "unknown gait channel"),
        ("period:0", "> 0"),
        ("k::1.2", "joint-name"),
        ("base/spin:2", "expected"),
    ):
        err = levers.lever_error(bad)
        assert err is not None and why in err, (bad, err)
    gait = load_base_gait()
    kp, kv = np.full(22, 100.0), np.full(22, 1.0)
    defaults = (np.full(22, 50.0), np.full(22, 0.5))
    g1, k1, b1 = levers.apply("amp:prox:1.2/sd:1.6:0.5", gait, kp, kv, defaults)
    g0, _, _ = levers.apply("amp:prox:1.2", gait, kp, kv, defaults)
    assert g1 == g0 and g1 != gait
    np.testing.assert_array_equal(k1, defaults[0] * 1.6)
    np.testing.assert_array_equal(b1, defaults[1] * 0.5)
    # shift:CH:D plays those curves D of a cycle earlier: new(u) = old(u + D), other curves untouched
    moved, _, _ = levers.apply("shift:fore_shoulder+hind_hip:0.1", gait, kp, kv, defaults)
    u = np.linspace(0.0, 1.0, 200, endpoint=False)
    for ch in ("fore_shoulder", "hind_hip"):
        np.testing.assert_allclose(
            moved.curve(ch).evaluate_deg(u), gait.curve(ch).evaluate_deg(u + 0.1), atol=1e-9
        )
    assert moved.curve("fore_elbow") == gait.curve("fore_elbow")
    assert levers.lever_error("shift:prox:-0.03") is None and "not a number" in str(
        levers.lever_error("shift:prox:x")
    )
