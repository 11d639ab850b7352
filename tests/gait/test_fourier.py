"""Fourier fit of sampled curves, the curves CSV loader and `equigait gait fit`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from equigait.cli.main import main
from equigait.errors import InputError
from equigait.gait import Curve, Term, fit_curves, load_curves_csv, load_gait

TRUE = {
    "fore_elbow": Curve(
        3.0,
        (
            Term(10.0, 1.0, 0.3),
            Term(4.0, 3.0, -1.2),
            Term(0.2, 5.0, 0.7),  # below a 1 deg threshold
            Term(2.5, 2.0, 0.4, "cos"),
        ),
    ),
    "neck": Curve(-1.5, (Term(3.0, 2.0, 2.9),)),
}


def _sample(n: int, phase: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    x = np.arange(n) / n if phase is None else phase
    return x, {ch: c.evaluate_deg(x) for ch, c in TRUE.items()}


def test_sum_of_sinusoids_is_recovered_and_small_term_dropped() -> None:
    x, y = _sample(64)
    fit = fit_curves(x, y, threshold_deg=1.0, period_s=1.15)
    elbow = fit.gait.curves["fore_elbow"]
    assert [t.harmonic for t in elbow.terms] == [1.0, 2.0, 3.0]
    assert elbow.offset_deg == pytest.approx(3.0, abs=1e-9)
    assert all(t.kind == "sin" for t in elbow.terms)
    # the fitted sines reproduce the true curve without the dropped 0.2 deg term
    kept = Curve(3.0, tuple(t for t in TRUE["fore_elbow"].terms if t.amplitude_deg >= 1.0))
    fine = np.linspace(0, 2, 777)
    np.testing.assert_allclose(elbow.evaluate_deg(fine), kept.evaluate_deg(fine), atol=1e-9)
    assert [t.amplitude_deg for t in elbow.terms] == pytest.approx([10.0, 2.5, 4.0], abs=1e-9)
    assert fit.dropped_terms["fore_elbow"] == fit.max_harmonic - 3
    # the error left at the samples is exactly the dropped term
    dropped = Curve(0.0, (Term(0.2, 5.0, 0.7),)).evaluate_deg(x)
    assert fit.max_error_deg["fore_elbow"] == pytest.approx(np.max(np.abs(dropped)), abs=1e-9)
    assert fit.rms_error_deg["fore_elbow"] == pytest.approx(np.sqrt(np.mean(dropped**2)), abs=1e-9)
    assert fit.gait.period_s == 1.15 and not fit.resampled
    neck = fit.gait.curves["neck"]
    assert len(neck.terms) == 1 and neck.terms[0].harmonic == 2.0
    assert neck.terms[0].phase_rad == pytest.approx(2.9, abs=1e-9)


def test_zero_threshold_reproduces_samples_exactly() -> None:
    x, y = _sample(33)
    fit = fit_curves(x, y, threshold_deg=0.0, period_s=1.0)
    assert max(fit.max_error_deg.values()) < 1e-9


def test_max_harmonic_limits_terms() -> None:
    x, y = _sample(64)
    fit = fit_curves(x, y, threshold_deg=0.0, max_harmonic=2, period_s=1.0)
    assert max(t.harmonic for t in fit.gait.curves["fore_elbow"].terms) <= 2.0
    assert fit.max_error_deg["fore_elbow"] > 3.0  # the missing 4 deg third harmonic shows


def test_non_uniform_phases_are_resampled() -> None:
    rng = np.random.default_rng(7)
    n = 200
    x = np.sort((np.arange(n) + rng.uniform(-0.4, 0.4, n)) / n) % 1.0
    x = np.sort(x)
    _, y = _sample(n, x)
    fit = fit_curves(x, y, threshold_deg=1.0, period_s=1.0)
    assert fit.resampled
    terms = fit.gait.curves["fore_elbow"].terms
    assert [t.harmonic for t in terms] == [1.0, 2.0, 3.0]
    assert [t.amplitude_deg for t in terms] == pytest.approx([10.0, 2.5, 4.0], abs=1e-3)
    assert fit.max_error_deg["fore_elbow"] == pytest.approx(0.2, abs=1e-2)


@pytest.mark.parametrize(
    ("phase", "match"),
    [
        (np.array([0.0, 0.5, 0.4, 0.7]), "strictly increasing"),
        (np.array([0.0, 0.5, 1.0]), r"\[0, 1\)"),
        (np.array([0.0, 0.5]), "at least 3"),
    ],
)
def test_bad_phase(phase: np.ndarray, match: str) -> None:
    with pytest.raises(InputError, match=match):
        fit_curves(phase, {"neck": np.zeros_like(phase)}, threshold_deg=1.0, period_s=1.0)


def test_unknown_channel_and_bad_threshold() -> None:
    x = np.arange(8) / 8
    with pytest.raises(InputError, match="fore_knee"):
        fit_curves(x, {"fore_knee": x}, threshold_deg=1.0, period_s=1.0)
    with pytest.raises(InputError, match="threshold"):
        fit_curves(x, {"neck": x}, threshold_deg=-1.0, period_s=1.0)
    with pytest.raises(InputError, match="max harmonic"):
        fit_curves(x, {"neck": x}, threshold_deg=1.0, max_harmonic=4, period_s=1.0)


def _csv(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "curves.csv"
    p.write_text(text)
    return p


GOOD_CSV = "# comment\nphase,neck,fore_elbow\n0.0,1,2\n0.25,2,3\n\n0.5,3,4\n0.75,2,3\n"


def test_csv_loads_skipping_comments_and_blank_lines(tmp_path: Path) -> None:
    s = load_curves_csv(_csv(tmp_path, GOOD_CSV))
    np.testing.assert_array_equal(s.phase, [0.0, 0.25, 0.5, 0.75])
    np.testing.assert_array_equal(s.angles_deg["fore_elbow"], [2, 3, 4, 3])
    assert list(s.angles_deg) == ["neck", "fore_elbow"]


@pytest.mark.parametrize(
    ("old", "new", "line", "what"),
    [
        ("0.25,2,3", "0.25,2", 4, "expected 3 columns"),
        ("0.5,3,4", "0.5,x,4", 6, "column neck: expected a number, got 'x'"),
        ("0.75,2,3", "0.45,2,3", 7, "increase strictly"),
        ("0.75,2,3", "1.0,2,3", 7, "[0, 1)"),
        ("phase,neck,fore_elbow", "phase,neck,fore_knee", 2, "unknown channel column 'fore_knee'"),
        ("phase,neck,fore_elbow", "time,neck,fore_elbow", 2, "first column must be `phase`"),
        ("phase,neck,fore_elbow", "phase,neck,neck", 2, "duplicate column"),
        ("0.5,3,4\n0.75,2,3\n", "", 4, "too few rows"),
        ("0.5,3,4", "0.5,3,inf", 6, "finite"),
    ],
)
def test_csv_errors_name_the_line(tmp_path: Path, old: str, new: str, line: int, what: str) -> None:
    assert old in GOOD_CSV
    path = _csv(tmp_path, GOOD_CSV.replace(old, new))
    with pytest.raises(InputError) as err:
        load_curves_csv(path)
    message = str(err.value)
    assert message.startswith(f"{path}: line {line}: ")
    assert what in message


def test_cli_fit_writes_gait_and_reports_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    x, y = _sample(40)
    rows = ["phase," + ",".join(y)] + [
        f"{float(x[i])!r}," + ",".join(repr(float(y[c][i])) for c in y) for i in range(40)
    ]
    csv_path = _csv(tmp_path, "\n".join(rows) + "\n")
    out = tmp_path / "walk.toml"
    code = main(
        ["gait", "fit", str(csv_path), "--threshold", "1", "--out", str(out), "--period", "0.9", "--json"]
    )
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    assert report["channels"]["fore_elbow"]["terms"] == 3
    assert 0.15 < report["channels"]["fore_elbow"]["max_error_deg"] <= 0.2 + 1e-9
    gait = load_gait(out)
    assert gait.period_s == 0.9 and set(gait.curves) == {"fore_elbow", "neck"}

    code = main(["gait", "fit", str(csv_path), "--threshold", "1", "--out", str(out)])
    assert code == 0
    table = capsys.readouterr().out
    assert "fore_elbow" in table and "RMS" in table

    assert main(["gait", "show", str(out)]) == 0
    assert "fore_elbow" in capsys.readouterr().out


def test_cli_bad_csv_exits_2_with_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _csv(tmp_path, GOOD_CSV.replace("0.5,3,4", "0.5,3,four"))
    code = main(["gait", "fit", str(path), "--threshold", "1", "--out", str(tmp_path / "o.toml")])
    assert code == 2
    err = capsys.readouterr().err
    assert "line 6" in err and err.count("\n") == 1
    assert not (tmp_path / "o.toml").exists()
