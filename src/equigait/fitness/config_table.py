"""Build a frozen fitness config from a TOML table, naming the key at fault in every error."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any, TypeVar

from equigait.errors import InputError

C = TypeVar("C")


@dataclass(frozen=True)
class Rule:
    """A number field's bounds; `low_open` makes the lower bound exclusive."""

    low: float = 0.0
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    optional: bool = False  # the value may be absent / None (then the dataclass default applies)

    def describe(self) -> str:
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open or math.isinf(self.high) else "]"
        return f"a number in {lo}{self.low:g}, {self.high:g}{hi}"

    def accepts(self, v: float) -> bool:
        above = v > self.low if self.low_open else v >= self.low
        below = v < self.high if self.high_open else v <= self.high
        return math.isfinite(v) and above and below


def check_number(value: Any, rule: Rule, key: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not rule.accepts(float(value)):
        raise InputError(f"{key}: expected {rule.describe()}, got {value!r}", source=source)
    return float(value)


def from_table(
    cls: Callable[..., C],
    table: Mapping[str, Any],
    rules: Mapping[str, Rule],
    *,
    source: str,
    prefix: str = "",
    special: Mapping[str, Callable[[Any, str, str], Any]] | None = None,
) -> C:
    """cls(**table) with every key known and every number within its rule.

    `special` maps a key to its own parser (value, key, source) -> value, for non-number fields.
    """
    special = special or {}
    known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
    if not isinstance(table, Mapping):
        raise InputError(f"{prefix.rstrip('.') or 'config'}: expected a table, got {table!r}", source=source)
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        where = f"{prefix}{key}"
        if key not in known:
            raise InputError(
                f"{where}: unknown key (expected one of {', '.join(sorted(known))})", source=source
            )
        if key in special:
            kwargs[key] = special[key](value, where, source)
        else:
            kwargs[key] = check_number(value, rules[key], where, source)
    return cls(**kwargs)
