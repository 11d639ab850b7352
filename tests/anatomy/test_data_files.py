"""The shipped data files load, carry sources, and bad user files give InputErrors naming file and field."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import pytest

from equigait.anatomy import build_spec, load_base_model, load_growth
from equigait.errors import InputError


def _shipped(name: str) -> str:
    return resources.files("equigait.data").joinpath(name).read_text(encoding="utf-8")


BASE_TEXT = _shipped("base_warmblood.toml")
GROWTH_TEXT = _shipped("growth_thoroughbred.toml")


@pytest.mark.parametrize("text", [BASE_TEXT, GROWTH_TEXT], ids=["base", "growth"])
def test_every_numeric_value_carries_a_source_comment(text: str) -> None:
    value_lines = [ln for ln in text.splitlines() if re.match(r"^\s*\w+\s*=\s*[-+0-9.]", ln)]
    assert len(value_lines) > 10
    for line in value_lines:
        assert "#" in line and len(line.split("#", 1)[1].strip()) > 5, line


def test_shipped_files_load() -> None:
    base = load_base_model()
    growth = load_growth()
    assert base.mass_kg == 538.0
    # Buchner's segments sum to 525.5 kg; the model renormalises them to 538 kg.
    assert base.segment_mass_sum_kg == pytest.approx(525.5, abs=0.05)
    assert base.mass_scale == pytest.approx(538.0 / 525.5, rel=1e-4)
    assert growth.youngest_age_days == 14.0
    assert 1000 < growth.mature_age_days < 2000


def _write(tmp_path: Path, text: str, name: str = "breed.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _replace_line(text: str, key_prefix: str, new_line: str | None, *, section: str) -> str:
    """Replace (or drop, if new_line is None) the first `key_prefix` line inside [section]."""
    out, in_section, done = [], False, False
    for line in text.splitlines():
        if line.startswith("["):
            in_section = line.split("]")[0] == f"[{section}"
        if in_section and not done and line.startswith(key_prefix):
            done = True
            if new_line is not None:
                out.append(new_line)
            continue
        out.append(line)
    assert done, (section, key_prefix)
    return "\n".join(out) + "\n"


@pytest.mark.parametrize(
    ("section", "key", "new_line", "message"),
    [
        ("trunk", "mass_kg", None, "missing field 'trunk.mass_kg'"),
        ("fore.cannon", "length_m", 'length_m = "long"', "field 'fore.cannon.length_m' must be a number"),
        ("hind.thigh", "mass_kg", "mass_kg = -3.0", "field 'hind.thigh.mass_kg' = -3.0 is out of range"),
        (
            "joints.hind.hock",
            "max_deg",
            "max_deg = 50.0\ncolour = 3",
            "unknown field 'joints.hind.hock.colour'",
        ),
        ("trunk", "radius_m", "radius_m = nan", "field 'trunk.radius_m' = nan is out of range"),
    ],
)
def test_bad_base_file(tmp_path: Path, section: str, key: str, new_line: str | None, message: str) -> None:
    path = _write(tmp_path, _replace_line(BASE_TEXT, key, new_line, section=section))
    with pytest.raises(InputError) as err:
        load_base_model(path)
    assert message in str(err.value)
    assert str(path) in str(err.value)


@pytest.mark.parametrize(
    ("section", "key", "new_line", "message"),
    [
        ("body_mass", "a", None, "missing field 'body_mass.a'"),
        ("chest_girth", "b", "b = true", "field 'chest_girth.b' must be a number"),
        (
            "distal_limb",
            "plateau_age_days",
            "plateau_age_days = -140",
            "'distal_limb.plateau_age_days' = -140",
        ),
        ("hip_height", "a", "a = 0.506\nc = 1", "unknown field 'hip_height.c'"),
    ],
)
def test_bad_growth_file(tmp_path: Path, section: str, key: str, new_line: str | None, message: str) -> None:
    path = _write(tmp_path, _replace_line(GROWTH_TEXT, key, new_line, section=section), "growth.toml")
    with pytest.raises(InputError) as err:
        load_growth(path)
    assert message in str(err.value)
    assert str(path) in str(err.value)


def test_top_level_growth_fields_are_checked(tmp_path: Path) -> None:
    path = _write(tmp_path, GROWTH_TEXT.replace("youngest_age_days = 14.0", "youngest = 14.0"))
    with pytest.raises(InputError, match="unknown field 'youngest'"):
        load_growth(path)
    path = _write(tmp_path, GROWTH_TEXT.replace("format_version = 1", "format_version = 7"))
    with pytest.raises(InputError, match="format_version"):
        load_growth(path)


def test_invalid_toml_and_missing_file(tmp_path: Path) -> None:
    path = _write(tmp_path, BASE_TEXT + "\n[trunk\n")
    with pytest.raises(InputError, match="not valid TOML") as err:
        load_base_model(path)
    assert str(path) in str(err.value)
    with pytest.raises(InputError, match="file not found"):
        load_growth(tmp_path / "nope.toml")


def test_user_breed_files_drive_the_model(tmp_path: Path) -> None:
    pony = _write(
        tmp_path,
        BASE_TEXT.replace("mass_kg = 538.0 ", "mass_kg = 300.0 ").replace('"Dutch Warmblood"', '"Pony"'),
    )
    late = _write(
        tmp_path, GROWTH_TEXT.replace("youngest_age_days = 14.0", "youngest_age_days = 30.0"), "g.toml"
    )
    base, growth = load_base_model(pony), load_growth(late)
    spec = build_spec(5000, base=base, growth=growth)
    assert spec.mass_kg == pytest.approx(300.0, rel=1e-9)
    assert "Pony" in spec.breed
    with pytest.raises(InputError) as err:
        build_spec(20, base=base, growth=growth)
    assert "youngest_age_days" in str(err.value) and str(late) in str(err.value)
