"""File utilities every layer may use (it sits at the bottom, beside `errors`): atomic writes,
NaN-safe JSON written one way, JSON read with one-line errors, the shipped data files found one way.

JSON has no NaN or infinity: `jsonable` writes them as null (a fallen horse's cost of transport is
inf), so every JSON file the project writes parses in any reader (`allow_nan=False` checks it).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path, PurePath
from typing import Any

import numpy as np

from equigait.errors import InputError


def atomic_write_text(path: Path, text: str) -> None:
    """Write `text` to `path` so that a reader (or a killed writer) sees the old file or the new
    one, never half of it: temp file beside it, fsync, os.replace."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with tmp.open("w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def jsonable(value: Any, *, other: Callable[[Any], Any] | None = None) -> Any:
    """Plain JSON values (dict/list/str/int/float/bool/None) from numpy scalars and arrays, tuples
    and paths; NaN and infinities become None. Anything else goes through `other` (e.g. `str` for
    free-form export metadata); without it, it is a bug and raises TypeError."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, other=other) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist(), other=other)
    if isinstance(value, list | tuple):
        return [jsonable(v, other=other) for v in value]
    if isinstance(value, np.generic):
        return jsonable(value.item(), other=other)
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, PurePath):
        return value.as_posix()
    if value is None or isinstance(value, str | int | bool):
        return value
    if other is not None:
        return other(value)
    raise TypeError(f"not JSON data: {type(value).__name__}")


def dumps_json(payload: object, *, indent: int | None = 2) -> str:
    return json.dumps(jsonable(payload), indent=indent, allow_nan=False) + "\n"


def write_json(path: Path, payload: object, *, indent: int | None = 2) -> None:
    """The one way the project writes a JSON file: NaN-safe, atomic, newline-terminated."""
    atomic_write_text(path, dumps_json(payload, indent=indent))


def read_json(path: Path) -> Any:
    """A JSON file the project wrote (or a user edited or damaged); InputError naming the file (and
    line, or byte) when it cannot be read as JSON."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror or exc})", source=str(path)) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start}): damaged?", source=str(path)) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"line {exc.lineno}: not valid JSON ({exc.msg}): damaged?", source=str(path)
        ) from None


def read_json_object(path: Path) -> dict[str, Any]:
    """`read_json` of a file that must hold a JSON object (a run folder's state, a manifest)."""
    data = read_json(path)
    if not isinstance(data, dict):
        raise InputError(f"expected a JSON object, got a {type(data).__name__}: damaged?", source=str(path))
    return data


def data_path(name: str) -> Path:
    """A file shipped in the package's data folder (`equigait/data/<name>`)."""
    return Path(str(resources.files("equigait") / "data" / name))
