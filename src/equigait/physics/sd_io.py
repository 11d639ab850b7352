"""Spring-damper files: per-joint stiffness k and damping b of the joint "muscles", as TOML.

Layout (SI units: k in N m/rad, b in N m s/rad)::

    name = "best_sd"          # optional
    age_days = 300            # optional: the horse the gains were found for

    [joints.left_fore_shoulder]
    k = 3000.0
    b = 150.0

Every joint of `anatomy.names.joint_names()` must have a table with both k > 0 and b >= 0.
Floats are written with `repr`, so a save/load round trip is exact.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from equigait.anatomy import names
from equigait.errors import InputError

_TOP_KEYS = ("name", "age_days", "joints")


def sd_to_toml(
    kp: np.ndarray,
    kv: np.ndarray,
    *,
    name: str | None = None,
    age_days: float | None = None,
    header: str | None = None,
) -> str:
    joints = names.joint_names()
    k = np.asarray(kp, dtype=np.float64)
    b = np.asarray(kv, dtype=np.float64)
    if k.shape != (len(joints),) or b.shape != (len(joints),):
        raise ValueError(f"kp and kv must have shape ({len(joints)},), got {k.shape} and {b.shape}")
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(b))):
        raise ValueError("kp and kv must be finite")
    lines = [f"# {line}" for line in (header.splitlines() if header else [])]
    if name is not None:
        lines.append(f"name = {_quote(name)}")
    if age_days is not None:
        lines.append(f"age_days = {float(age_days)!r}")
    for j, kj, bj in zip(joints, k, b, strict=True):
        lines += ["", f"[joints.{j}]", f"k = {float(kj)!r}", f"b = {float(bj)!r}"]
    return "\n".join(lines) + "\n"


def save_sd(path: str | Path, kp: np.ndarray, kv: np.ndarray, **meta: Any) -> None:
    Path(path).write_text(sd_to_toml(kp, kv, **meta), encoding="utf-8")


def load_sd(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(k, b), each (n_joints,) in joint_names() order."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read spring-damper file: {exc.strerror}", source=str(p)) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"spring-damper file is not UTF-8 text (byte {exc.start})", source=str(p)) from None
    return sd_from_toml(text, str(p))


def sd_from_toml(text: str, source: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=source) from None
    for key in doc:
        if key not in _TOP_KEYS:
            raise InputError(f"unknown key {key!r}; expected one of {', '.join(_TOP_KEYS)}", source=source)
    table = doc.get("joints")
    if not isinstance(table, dict):
        raise InputError("missing [joints.<name>] tables with k and b per joint", source=source)
    joints = names.joint_names()
    for j in table:
        if j not in joints:
            raise InputError(f"joints.{j}: unknown joint; expected one of {', '.join(joints)}", source=source)
    k = np.empty(len(joints))
    b = np.empty(len(joints))
    for i, j in enumerate(joints):
        entry = table.get(j)
        if not isinstance(entry, dict):
            raise InputError(f"joints.{j}: missing table with k and b", source=source)
        for key in entry:
            if key not in ("k", "b"):
                raise InputError(f"joints.{j}.{key}: unknown key; expected k and b", source=source)
        k[i] = _number(entry, "k", f"joints.{j}", source, positive=True)
        b[i] = _number(entry, "b", f"joints.{j}", source, positive=False)
    return k, b


def _number(entry: dict[str, Any], key: str, where: str, source: str, *, positive: bool) -> float:
    value = entry.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}.{key}: expected a number, got {value!r}", source=source)
    v = float(value)
    if not math.isfinite(v) or (v <= 0 if positive else v < 0):
        raise InputError(
            f"{where}.{key}: expected a finite number {'> 0' if positive else '>= 0'}, got {v}", source=source
        )
    return v


def _quote(text: str) -> str:
    import json

    return json.dumps(text)  # a JSON string is a valid TOML basic string
