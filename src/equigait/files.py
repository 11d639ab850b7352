"""Reading files a user may have damaged or edited: one-line InputErrors naming the file.

Shared by every layer (it sits beside `errors`): a run folder's JSON state, a manifest.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from equigait.errors import InputError


def read_json_object(path: Path) -> dict[str, Any]:
    """A JSON file holding an object; InputError naming the file (and line) when it is not one."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror})", source=str(path)) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start}): damaged?", source=str(path)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"line {exc.lineno}: not valid JSON ({exc.msg}): damaged?", source=str(path)
        ) from None
    if not isinstance(data, dict):
        raise InputError(f"expected a JSON object, got a {type(data).__name__}: damaged?", source=str(path))
    return data
