"""Turn metadata (numpy scalars and arrays, tuples, paths) into plain JSON values."""

from __future__ import annotations

from typing import Any

from equigait import io


def jsonable(value: Any) -> Any:
    """`equigait.io.jsonable` with anything else written as its `str`: export metadata is free-form.

    JSON has no NaN, and glTF readers reject a file whose JSON chunk holds one.
    """
    return io.jsonable(value, other=str)
