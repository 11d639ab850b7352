"""Reading and checking user-editable TOML data files: every problem is an InputError naming file and field."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.io import data_path


@dataclass(frozen=True)
class Num:
    """A required number in [lo, hi]."""

    lo: float
    hi: float


def read_toml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file ({exc.__class__.__name__})", source=str(path)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=str(path)) from None


def load_data_file(
    path: Path | None, default_name: str, schema: Mapping[str, Any]
) -> tuple[str, dict[str, Any]]:
    """(source, checked table) of a user's data file, or of the shipped `default_name`; every
    equigait data file carries `format_version = 1`."""
    if path is None:
        path = data_path(default_name)
    source = str(path)
    data = check_table(read_toml(Path(path)), schema, source=source)
    if data["format_version"] != 1:
        raise InputError(
            f"field 'format_version' = {data['format_version']} is not supported (expected 1)", source=source
        )
    return source, data


def check_table(table: Any, schema: Mapping[str, Any], *, source: str, prefix: str = "") -> dict[str, Any]:
    """Check `table` against `schema` (key -> Num | str | nested schema dict) and return a plain copy.

    Missing keys, unknown keys, wrong types and out-of-range values raise InputError naming the
    dotted field path.
    """
    where = prefix.rstrip(".") or "top level"
    if not isinstance(table, Mapping):
        raise InputError(f"field '{where}' must be a table", source=source)
    unknown = sorted(set(table) - set(schema))
    if unknown:
        raise InputError(
            f"unknown field '{prefix}{unknown[0]}' (expected one of: {', '.join(schema)})", source=source
        )
    out: dict[str, Any] = {}
    for key, rule in schema.items():
        name = f"{prefix}{key}"
        if key not in table:
            raise InputError(f"missing field '{name}'", source=source)
        value = table[key]
        if isinstance(rule, Num):
            out[key] = _number(value, rule, name=name, source=source)
        elif rule is str:
            if not isinstance(value, str) or not value.strip():
                raise InputError(f"field '{name}' must be a non-empty string", source=source)
            out[key] = value
        elif rule is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(f"field '{name}' must be an integer, got {value!r}", source=source)
            out[key] = value
        else:
            out[key] = check_table(value, rule, source=source, prefix=f"{name}.")
    return out


def _number(value: Any, rule: Num, *, name: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"field '{name}' must be a number, got {value!r}", source=source)
    x = float(value)
    if not math.isfinite(x) or not rule.lo <= x <= rule.hi:
        raise InputError(
            f"field '{name}' = {value!r} is out of range [{rule.lo:g}, {rule.hi:g}]", source=source
        )
    return x
