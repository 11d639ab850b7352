"""Gait TOML files: exact round trip and one clear error per kind of mistake."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.anatomy import names
from equigait.errors import InputError
from equigait.gait import Curve, Gait, Term, gait_from_toml, gait_to_toml, load_gait, save_gait

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
terms = st.builds(
    Term,
    amplitude_deg=finite,
    harmonic=st.floats(min_value=1e-6, max_value=64, allow_nan=False),
    phase_rad=finite,
    kind=st.sampled_from(["sin", "cos"]),
)
curves = st.builds(Curve, offset_deg=finite, terms=st.lists(terms, max_size=4).map(tuple))
gaits = st.builds(
    Gait,
    period_s=st.floats(min_value=1e-3, max_value=100, allow_nan=False),
    curves=st.dictionaries(st.sampled_from(names.gait_channels()), curves, max_size=5),
    limb_phases=st.fixed_dictionaries(
        {h: st.floats(min_value=0.0, max_value=1.0, exclude_max=True) for h in names.HOOVES}
    ),
    name=st.text(max_size=20),
)


@settings(max_examples=60, deadline=None)
@given(gaits)
def test_round_trip_is_exact(gait: Gait) -> None:
    back = gait_from_toml(gait_to_toml(gait, header="a header\nsecond line"), "mem.toml")
    assert back == gait


def test_save_and_load_file(tmp_path: Path) -> None:
    gait = Gait(
        period_s=1.15,
        curves={
            "fore_elbow": Curve(4.2, (Term(21.0, 1.0, 0.1 + 0.2, "sin"), Term(1e-300, 3.0, -math.pi, "cos")))
        },
        name="t",
    )
    path = tmp_path / "g.toml"
    save_gait(gait, path)
    assert load_gait(path) == gait
    text = path.read_text()
    assert "[curves.fore_elbow]" in text and "[limb_phases]" in text


GOOD = """
name = "x"
period_s = 1.0
[limb_phases]
LF = 0.25
RF = 0.75
LH = 0.0
RH = 0.5
[curves.fore_elbow]
offset_deg = 1.0
terms = [ { amplitude_deg = 2.0, harmonic = 1.0, phase_rad = 0.5, kind = "sin" } ]
"""


def _bad(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new)


@pytest.mark.parametrize(
    ("text", "field"),
    [
        (_bad("[curves.fore_elbow]", "[curves.fore_knee]"), "curves.fore_knee"),
        (_bad("amplitude_deg = 2.0, ", ""), "curves.fore_elbow.terms[0].amplitude_deg"),
        (_bad("amplitude_deg = 2.0", 'amplitude_deg = "2"'), "curves.fore_elbow.terms[0].amplitude_deg"),
        (_bad("harmonic = 1.0", "harmonic = 0.0"), "curves.fore_elbow.terms[0].harmonic"),
        (_bad('kind = "sin"', 'kind = "tan"'), "curves.fore_elbow.terms[0].kind"),
        (_bad("period_s = 1.0", "period_s = -1.0"), "period_s"),
        (_bad("period_s = 1.0", "period_s = true"), "period_s"),
        (_bad("period_s = 1.0\n", ""), "period_s"),
        (_bad("RF = 0.75", "RF = 1.0"), "limb_phases.RF"),
        (_bad("LH = 0.0", "LH = -0.1"), "limb_phases.LH"),
        (_bad("RH = 0.5\n", ""), "limb_phases.RH"),
        (_bad("offset_deg = 1.0\n", ""), "curves.fore_elbow.offset_deg"),
        (_bad("offset_deg = 1.0", "offset_deg = nan"), "curves.fore_elbow.offset_deg"),
        (_bad("terms = [", "trems = 1\nterms = ["), "curves.fore_elbow.trems"),
        (_bad('name = "x"', "name = 3"), "name"),
        (_bad("terms = [ {", "terms = [ 3, {"), "curves.fore_elbow.terms[0]"),
    ],
)
def test_bad_field_is_named(text: str, field: str) -> None:
    with pytest.raises(InputError) as err:
        gait_from_toml(text, "walk.toml")
    message = str(err.value)
    assert message.startswith("walk.toml: ")
    assert field in message


def test_good_text_parses_and_defaults_apply() -> None:
    gait = gait_from_toml(GOOD.replace(', phase_rad = 0.5, kind = "sin"', ""), "walk.toml")
    assert gait.curves["fore_elbow"].terms == (Term(2.0, 1.0, 0.0, "sin"),)
    assert gait.curves["fore_elbow"].offset_deg == 1.0


def test_toml_syntax_error_names_file() -> None:
    with pytest.raises(InputError, match=r"^walk\.toml: invalid TOML"):
        gait_from_toml("period_s = = 1", "walk.toml")


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="cannot read"):
        load_gait(tmp_path / "none.toml")
