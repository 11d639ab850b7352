"""Spring-damper TOML files: exact round trip, and bad input named precisely."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from equigait.anatomy.names import joint_names
from equigait.errors import InputError
from equigait.physics.sd_io import load_sd, save_sd, sd_from_toml, sd_to_toml


def test_round_trip_is_exact(tmp_path: Path):
    rng = np.random.default_rng(3)
    k = rng.uniform(100, 9000, len(joint_names()))
    b = rng.uniform(0, 400, len(joint_names()))
    path = tmp_path / "best_sd.toml"
    save_sd(path, k, b, name="best", age_days=300, header="found by a test")
    k2, b2 = load_sd(path)
    np.testing.assert_array_equal(k, k2)
    np.testing.assert_array_equal(b, b2)
    assert path.read_text().startswith("# found by a test")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda t: t.replace("[joints.neck]\nk = 1.0", "[joints.neck]\nk = -1.0"),
            r"joints\.neck\.k: expected a finite number > 0",
        ),
        (
            lambda t: t.replace("[joints.head]\nk = 1.0\nb = 2.0", "[joints.head]\nk = 1.0"),
            r"joints\.head\.b: expected a number",
        ),
        (lambda t: t + "\n[joints.tail]\nk = 1.0\nb = 1.0\n", r"joints\.tail: unknown joint"),
        (
            lambda t: t.replace("[joints.head]", "[joints.head]\nspring = 3"),
            r"joints\.head\.spring: unknown key",
        ),
        (
            lambda t: t.replace(
                "k = 1.0\nb = 2.0\n\n[joints.left_fore_shoulder]",
                'k = "stiff"\nb = 2.0\n\n[joints.left_fore_shoulder]',
            ),
            r"joints\.head\.k: expected a number",
        ),
        (lambda t: "speed = 1\n" + t, r"unknown key 'speed'"),
        (lambda t: t.replace("[joints.", "[joints", 1), r"not valid TOML|missing|unknown"),
    ],
)
def test_bad_files_name_the_field(edit, message):
    n = len(joint_names())
    text = edit(sd_to_toml(np.ones(n), np.full(n, 2.0)))
    with pytest.raises(InputError, match=message) as info:
        sd_from_toml(text, "sd.toml")
    assert str(info.value).startswith("sd.toml: ")


def test_missing_joint_and_missing_file(tmp_path: Path):
    n = len(joint_names())
    text = sd_to_toml(np.ones(n), np.ones(n)).replace("[joints.right_hind_coffin]\nk = 1.0\nb = 1.0\n", "")
    with pytest.raises(InputError, match=r"joints\.right_hind_coffin: missing"):
        sd_from_toml(text, "sd.toml")
    with pytest.raises(InputError, match="cannot read"):
        load_sd(tmp_path / "nope.toml")
