"""The shipped walk curves and seed gait: reproducible from their sources and physiologically shaped."""

from __future__ import annotations

import numpy as np
import pytest

from equigait.anatomy import names
from equigait.gait import WALK_LIMB_PHASES, curves_path, load_curves_csv, seed_gait, targets
from equigait.gait.fourier import parse_curves_csv
from equigait.gait.seed import SEED_PERIOD_S, fit_seed
from equigait.gait.walk_reconstruction import DECIMALS, curves_csv_text

# published (TWH, Nicodemus & Holt 2006) or assumed ("Gaps" item 5) ranges of motion, degrees
ROM = {
    "fore_carpus": 54,
    "fore_fetlock": 45,
    "hind_fetlock": 60,
    "hind_hock": 40,
    "fore_elbow": 45,
    "hind_hip": 23,
    "fore_shoulder": 25,
    "hind_stifle": 35,
}
PHASE = np.arange(1000) / 1000


def test_shipped_csv_is_the_reconstruction() -> None:
    shipped = load_curves_csv(curves_path())
    rebuilt = parse_curves_csv(curves_csv_text(), "rebuilt")
    np.testing.assert_array_equal(shipped.phase, rebuilt.phase)
    assert list(shipped.angles_deg) == list(rebuilt.angles_deg) == list(names.gait_channels())
    for ch in names.gait_channels():
        np.testing.assert_allclose(shipped.angles_deg[ch], rebuilt.angles_deg[ch], atol=0.6 * 10.0**-DECIMALS)
    assert shipped.phase.shape == (100,)
    assert "RECONSTRUCTION" in curves_path().read_text().splitlines()[0]


def test_regenerating_the_seed_gives_the_shipped_toml() -> None:
    shipped = seed_gait()
    fitted = fit_seed().gait
    assert fitted.name == shipped.name and fitted.period_s == shipped.period_s
    assert dict(fitted.limb_phases) == dict(shipped.limb_phases)
    assert list(fitted.curves) == list(shipped.curves)
    for ch, curve in shipped.curves.items():
        new = fitted.curves[ch]
        assert [t.harmonic for t in new.terms] == [t.harmonic for t in curve.terms], ch
        assert new.offset_deg == pytest.approx(curve.offset_deg, abs=1e-9)
        for a, b in zip(new.terms, curve.terms, strict=True):
            assert (a.amplitude_deg, a.phase_rad, a.kind) == pytest.approx(
                (b.amplitude_deg, b.phase_rad, b.kind), abs=1e-9
            )


def test_seed_settings() -> None:
    gait = seed_gait()
    assert gait.period_s == SEED_PERIOD_S == 1.15
    assert dict(gait.limb_phases) == dict(WALK_LIMB_PHASES)
    assert set(gait.curves) == set(names.gait_channels())
    fit = fit_seed()
    assert max(fit.rms_error_deg.values()) < 1.0
    assert all(1 <= n <= 6 for n in fit.kept_terms.values())


def _seed(ch: str) -> np.ndarray:
    return seed_gait().curve(ch).evaluate_deg(PHASE)


def _csv(ch: str) -> np.ndarray:
    s = load_curves_csv(curves_path())
    return np.interp(PHASE, s.phase, s.angles_deg[ch], period=1.0)


@pytest.mark.parametrize("ch", sorted(ROM))
def test_ranges_of_motion(ch: str) -> None:
    q = _csv(ch)
    assert q.max() - q.min() == pytest.approx(ROM[ch], abs=0.05)
    # the 1 deg threshold smooths the peaks a little
    q = _seed(ch)
    assert q.max() - q.min() == pytest.approx(ROM[ch], abs=3.0)


@pytest.mark.parametrize(
    ("ch", "peak"),
    [
        ("fore_carpus", 0.81),
        ("fore_fetlock", 0.81),
        ("hind_fetlock", 0.81),
        ("hind_stifle", 0.81),
        ("hind_hock", 0.81),
        ("fore_elbow", 0.87),
        ("hind_hip", 0.90),
    ],
)
def test_peak_flexion_in_swing(ch: str, peak: float) -> None:
    assert PHASE[np.argmax(_csv(ch))] == pytest.approx(peak, abs=0.011)
    # two harmonics of the hip's slow-retraction / quick-protraction curve put its peak ~0.045 later
    assert PHASE[np.argmax(_seed(ch))] == pytest.approx(peak, abs=0.05)


@pytest.mark.parametrize("curve", [_csv, _seed])
def test_stance_signs(curve) -> None:  # type: ignore[no-untyped-def]
    stance = PHASE < 0.62
    for ch in ("fore_fetlock", "hind_fetlock"):
        q = curve(ch)
        assert q[(PHASE > 0.1) & (PHASE < 0.5)].max() < 0.0, f"{ch} extends (q < 0) through mid-stance"
        assert PHASE[np.argmin(q)] < 0.62
    assert PHASE[np.argmin(curve("hind_fetlock"))] == pytest.approx(0.31, abs=0.04)
    for ch in ("fore_shoulder", "hind_hip"):
        q = curve(ch)
        assert q[0] > 5.0, f"{ch} protracted at contact"
        assert q[stance].min() < -5.0 and 0.5 < PHASE[np.argmin(q)] < 0.65, f"{ch} retracts through stance"
    for ch in ("hind_stifle", "hind_hock"):
        q = curve(ch)
        assert q[(PHASE > 0.08) & (PHASE < 0.16)].max() > q[0] + 2.0, f"{ch} flexes in early stance"


def test_neck_nods_twice_per_stride() -> None:
    terms = seed_gait().curve("neck").terms
    assert [t.harmonic for t in terms] == [2.0]


def test_seed_drives_every_joint() -> None:
    gait = seed_gait()
    t = np.linspace(0.0, 2 * gait.period_s, 50)
    q = targets(gait, names.joint_names(), t)
    assert q.shape == (50, len(names.joint_names())) and np.all(np.isfinite(q))
    # the left fore plays the fore curve a quarter cycle after the left hind's contact
    j = names.joint_names().index("left_fore_elbow")
    expected = np.deg2rad(gait.curve("fore_elbow").evaluate_deg(t / gait.period_s - 0.25))
    np.testing.assert_allclose(q[:, j], expected)
