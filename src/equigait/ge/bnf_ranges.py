"""The numeric-range shorthand of grammar files: ``GE_RANGE:...`` -> terminal strings.

The forms (see `equigait.ge.bnf`): ``GE_RANGE:n``, ``GE_RANGE:lo..hi``, ``GE_RANGE:lo..hi:step``,
``GE_RANGE:lo..hi/n``; at most `MAX_RANGE_VALUES` values.
"""

from __future__ import annotations

import math
import re

from equigait.errors import InputError

MAX_RANGE_VALUES = 1_000_000

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE_N = re.compile(r"GE_RANGE:(\d+)")
_RANGE_LOHI = re.compile(rf"GE_RANGE:({_NUM})\.\.({_NUM})(?::({_NUM})|/(\d+))?")


def _err(source: str, line: int, col: int, msg: str) -> InputError:
    return InputError(msg, source=f"{source}:{line}:{col}")


def _decimals(text: str) -> int:
    mant = text.lower().split("e")[0]
    exp = int(text.lower().split("e")[1]) if "e" in text.lower() else 0
    frac = len(mant.split(".")[1]) if "." in mant else 0
    return max(0, frac - exp)


def expand_range(tok_text: str, source: str, line: int, col: int) -> list[str]:
    """The values of one GE_RANGE token as terminal strings."""
    m = _RANGE_N.fullmatch(tok_text)
    if m:
        count = int(m.group(1))
        if not 1 <= count <= MAX_RANGE_VALUES:
            raise _err(source, line, col, f"GE_RANGE:n needs 1 <= n <= {MAX_RANGE_VALUES}, got {count}")
        return [str(v) for v in range(count)]
    m = _RANGE_LOHI.fullmatch(tok_text)
    if m is None:
        raise _err(
            source,
            line,
            col,
            f"bad range {tok_text!r}; expected GE_RANGE:n, GE_RANGE:lo..hi, GE_RANGE:lo..hi:step or GE_RANGE:lo..hi/n",
        )
    lo_s, hi_s, step_s, n_s = m.groups()
    lo, hi = float(lo_s), float(hi_s)
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo:
        raise _err(source, line, col, f"range {tok_text!r} needs finite lo <= hi")
    if n_s is not None:
        count = int(n_s)
        if not 1 <= count <= MAX_RANGE_VALUES or (count == 1 and hi != lo):
            raise _err(
                source,
                line,
                col,
                f"range {tok_text!r}: /n needs 2 <= n <= {MAX_RANGE_VALUES} (or n = 1 with lo = hi)",
            )
        if count == 1:
            return [format(lo, ".12g")]
        return [format(lo + (hi - lo) * k / (count - 1), ".12g") for k in range(count)]
    if step_s is None:
        if not (_is_int(lo_s) and _is_int(hi_s)):
            raise _err(source, line, col, f"range {tok_text!r}: lo..hi without a step needs integers")
        ilo, ihi = int(lo_s), int(hi_s)
        if ihi - ilo + 1 > MAX_RANGE_VALUES:
            raise _err(source, line, col, f"range {tok_text!r} has more than {MAX_RANGE_VALUES} values")
        return [str(v) for v in range(ilo, ihi + 1)]
    step = float(step_s)
    if not math.isfinite(step) or step <= 0:
        raise _err(source, line, col, f"range {tok_text!r} needs a step > 0")
    span = (hi - lo) / step
    if span + 1 > MAX_RANGE_VALUES:
        raise _err(source, line, col, f"range {tok_text!r} has more than {MAX_RANGE_VALUES} values")
    count = int(math.floor(span + 1e-9)) + 1
    dec = max(_decimals(lo_s), _decimals(hi_s), _decimals(step_s))
    if dec > 15:
        raise _err(source, line, col, f"range {tok_text!r} asks for more than 15 decimals")
    vals = [round(lo + k * step, dec) for k in range(count)]
    if dec == 0 and all(_is_int(t) for t in (lo_s, hi_s, step_s)):
        return [str(int(v)) for v in vals]
    return [f"{v:.{dec}f}" for v in vals]


def _is_int(text: str) -> bool:
    return re.fullmatch(r"[-+]?\d+", text) is not None
