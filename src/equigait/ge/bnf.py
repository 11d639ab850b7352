"""BNF text -> raw rules (names, alternatives, positions); no semantic checks here.

Syntax, as GEVA and PonyGE2 read it:

* ``<name> ::= alt1 | alt2 | ...``; a rule starts on a line whose first symbols are a non-terminal
  and ``::=``; any other line continues the current rule (alternatives may start with ``|`` on the
  next line, and a line may end with ``|``). The first rule is the start rule.
* ``# ...`` outside quotes is a comment to the end of the line.
* Symbols are separated by whitespace, which is dropped (GEVA's `getStringNoSpace` form): the
  mapper writes terminals with nothing between them. ``x + 1`` yields ``x+1``.
* ``"..."`` or ``'...'`` is one literal terminal, spaces and special characters kept
  (``" + "`` yields `` + ``; ``"|"``, ``"<"``, ``"#"`` are literals). Escapes inside quotes:
  ``\\\\ \\" \\' \\n \\t``. ``""`` is the empty terminal.
* Non-terminal names are ``<`` + characters other than whitespace, quotes, ``<``, ``>``, ``|`` + ``>``.
  A bare ``<`` that does not start such a name is an error (quote it for a literal).
* Numeric-range shorthand, alone in its alternative, expands in place into one alternative per
  value (PonyGE2's GE_RANGE plus readable forms):
  - ``GE_RANGE:n``: the integers 0 .. n-1.
  - ``GE_RANGE:lo..hi``: the integers lo .. hi inclusive.
  - ``GE_RANGE:lo..hi:step``: lo, lo+step, ... up to hi inclusive (within 1e-9 of a step),
    written with as many decimals as the most precise of lo, hi, step.
  - ``GE_RANGE:lo..hi/n``: n evenly spaced values from lo to hi inclusive (``%.12g``).
  At most 1,000,000 values per range.
* Duplicate rule definitions are an error (GEVA would merge them silently).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from equigait.errors import InputError

MAX_RANGE_VALUES = 1_000_000

_NT_RE = re.compile(r"<[^\s<>|\"']+>")
_BARE_STOP = frozenset(" \t\r\n\f\v<|\"'#")
_ESCAPES = {"\\": "\\", '"': '"', "'": "'", "n": "\n", "t": "\t"}
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE_N = re.compile(r"GE_RANGE:(\d+)")
_RANGE_LOHI = re.compile(rf"GE_RANGE:({_NUM})\.\.({_NUM})(?::({_NUM})|/(\d+))?")


@dataclass(frozen=True)
class RawSymbol:
    text: str
    is_nt: bool
    line: int
    column: int


@dataclass(frozen=True)
class RawRule:
    name: str
    alternatives: tuple[tuple[RawSymbol, ...], ...]
    line: int
    column: int


@dataclass(frozen=True)
class _Tok:
    kind: str  # "nt", "lit" (quoted), "bare", "def" (::=), "bar" (|)
    text: str
    line: int
    column: int


def _err(source: str, line: int, col: int, msg: str) -> InputError:
    return InputError(msg, source=f"{source}:{line}:{col}")


def _tokenise_line(s: str, lineno: int, source: str) -> list[_Tok]:
    toks: list[_Tok] = []
    i, n = 0, len(s)
    while i < n:
        c = s[i]
        col = i + 1
        if c in " \t\r\f\v":
            i += 1
        elif c == "#":
            break
        elif c == "|":
            toks.append(_Tok("bar", "|", lineno, col))
            i += 1
        elif c == "<":
            m = _NT_RE.match(s, i)
            if m is None:
                raise _err(
                    source,
                    lineno,
                    col,
                    "'<' does not start a non-terminal like <name>; quote it for a literal '<'",
                )
            toks.append(_Tok("nt", m.group(0), lineno, col))
            i = m.end()
        elif c in "\"'":
            quote, j, buf = c, i + 1, []
            while True:
                if j >= n:
                    raise _err(source, lineno, col, f"unterminated quoted literal (missing closing {quote})")
                d = s[j]
                if d == "\\":
                    if j + 1 >= n or s[j + 1] not in _ESCAPES:
                        raise _err(
                            source,
                            lineno,
                            j + 1,
                            "unknown escape in quoted literal; use \\\\ \\\" \\' \\n or \\t",
                        )
                    buf.append(_ESCAPES[s[j + 1]])
                    j += 2
                elif d == quote:
                    break
                else:
                    buf.append(d)
                    j += 1
            toks.append(_Tok("lit", "".join(buf), lineno, col))
            i = j + 1
        elif s.startswith("::=", i):
            toks.append(_Tok("def", "::=", lineno, col))
            i += 3
        else:
            j = i
            while j < n and s[j] not in _BARE_STOP and not s.startswith("::=", j):
                j += 1
            toks.append(_Tok("bare", s[i:j], lineno, col))
            i = j
    return toks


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


def parse_rules(text: str, source: str) -> list[RawRule]:
    """Tokenise and group into rules; raise InputError with file:line:column on syntax errors."""
    rules: list[RawRule] = []
    seen: dict[str, RawRule] = {}
    cur_name: str | None = None
    cur_pos = (0, 0)
    alts: list[list[RawSymbol]] = []
    alt_start: list[tuple[int, int]] = []
    bar_pending: _Tok | None = None  # the last "|" seen, to report an empty alternative after it

    def close_rule() -> None:
        nonlocal cur_name, bar_pending
        if cur_name is None:
            return
        if bar_pending is not None or not alts[-1]:
            pos = (bar_pending.line, bar_pending.column) if bar_pending else alt_start[-1]
            raise _err(source, *pos, f'empty alternative in rule {cur_name}; write "" for an empty string')
        final: list[tuple[RawSymbol, ...]] = []
        for alt in alts:
            if (
                len(alt) == 1
                and not alt[0].is_nt
                and alt[0].text.startswith("GE_RANGE:")
                and alt[0].column > 0
            ):
                s = alt[0]
                final.extend(
                    (RawSymbol(v, False, s.line, s.column),)
                    for v in expand_range(s.text, source, s.line, s.column)
                )
            else:
                for s in alt:
                    if not s.is_nt and s.column > 0 and s.text.startswith("GE_RANGE:"):
                        raise _err(source, s.line, s.column, "GE_RANGE must be alone in its alternative")
                final.append(tuple(RawSymbol(s.text, s.is_nt, s.line, abs(s.column)) for s in alt))
        rule = RawRule(cur_name, tuple(final), *cur_pos)
        rules.append(rule)
        seen[cur_name] = rule
        cur_name = None

    for lineno, line in enumerate(text.splitlines(), start=1):
        toks = _tokenise_line(line, lineno, source)
        if not toks:
            continue
        if len(toks) >= 2 and toks[0].kind == "nt" and toks[1].kind == "def":
            close_rule()
            name = toks[0].text
            if name in seen:
                first = seen[name]
                raise _err(
                    source, lineno, toks[0].column, f"rule {name} defined twice (first at line {first.line})"
                )
            cur_name, cur_pos = name, (lineno, toks[0].column)
            alts, alt_start, bar_pending = [[]], [(lineno, toks[1].column + 3)], None
            body = toks[2:]
        elif cur_name is None:
            t = toks[0]
            raise _err(source, t.line, t.column, "expected a rule definition '<name> ::= ...'")
        else:
            body = toks
        for t in body:
            if t.kind == "def":
                raise _err(
                    source, t.line, t.column, "unexpected '::=' (a rule definition must start its own line)"
                )
            if t.kind == "bar":
                if not alts[-1]:
                    raise _err(
                        source,
                        t.line,
                        t.column,
                        f'empty alternative in rule {cur_name}; write "" for an empty string',
                    )
                alts.append([])
                alt_start.append((t.line, t.column + 1))
                bar_pending = t
                continue
            bar_pending = None
            # quoted literals get a negative column so a quoted "GE_RANGE:5" stays a literal
            col = -t.column if t.kind == "lit" else t.column
            alts[-1].append(RawSymbol(t.text, t.kind == "nt", t.line, col))
    close_rule()
    if not rules:
        raise _err(source, 1, 1, "empty grammar: no rule '<name> ::= ...' found")
    return rules
