"""Turn metadata (numpy scalars and arrays, tuples, paths) into plain JSON values."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import PurePath
from typing import Any

import numpy as np


def jsonable(value: Any) -> Any:
    """Recursively convert to dict/list/str/int/float/bool/None; NaN and infinities become None.

    JSON has no NaN, and glTF readers reject a file whose JSON chunk holds one.
    """
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, PurePath):
        return value.as_posix()
    if value is None or isinstance(value, str | int | bool):
        return value
    return str(value)
