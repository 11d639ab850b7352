r"""BNF text -> raw rules (names, alternatives, positions); no semantic checks here.

Two dialects, which differ in quotes, backslashes and comments (`DIALECTS`; `dialect_for` gives
the one that goes with a codon-consumption mode: GEVA consumption -> "geva", eager -> "ponyge2",
and `parse_grammar` defaults to "geva", like the default consumption):

* ``"geva"``, as GEVA 1.2's `ContextFreeGrammar.readBNFString` reads a grammar:
  - ``"..."`` is one literal (spaces, ``|``, ``<``, ``#`` kept); ``'`` is an ordinary character,
    so ``'a'`` stays ``'a'``;
  - a backslash escapes the next character everywhere, in bare text and inside quotes:
    ``\n \t \r \0 \a \b \f \v`` are control characters, ``\\`` a backslash, and any other
    character stands for itself (``\w`` is ``w``, ``\"`` a quote, ``\|`` a bar, ``\ `` a space);
    a backslash that ends a line joins the next line on;
  - ``#`` starts a comment only as the first character of a line (after blanks); elsewhere it
    is an ordinary character (``x # y`` is the terminals ``x``, ``#``, ``y``).
* ``"ponyge2"``, as PonyGE2's `representation/grammar.py` reads one:
  - ``"..."`` and ``'...'`` are literals; a quote cannot be escaped (a literal ends at its first
    closing quote);
  - bare and quoted text are decoded as Python's ``unicode-escape`` (``\n \t \\ \xhh \uXXXX``
    ...); an unknown escape stays as written (``\w`` is ``\w``, ``\ `` a backslash, the space
    dropped like any; PonyGE2 crashes on one that ends an alternative); a bad escape, or a backslash before a quote, ``<``, ``|``, ``#`` or the end
    of a line, is an error (PonyGE2 crashes on them);
  - ``#`` outside quotes starts a comment, anywhere on a line.

PonyGE2 decodes the UTF-8 bytes of the text, so it garbles non-ASCII characters; here they are
kept. (Earlier versions of this reader took both quote kinds and trailing comments, as PonyGE2
does, but kept backslashes outside quotes as written: such a grammar reads as before with
``dialect="ponyge2"`` unless it has backslashes.) Common to both:

* ``<name> ::= alt1 | alt2 | ...``; a rule starts on a line whose first symbols are a non-terminal
  and ``::=``; any other line continues the current rule (alternatives may start with ``|`` on the
  next line, and a line may end with ``|``). The first rule is the start rule.
* Symbols are separated by whitespace, which is dropped (GEVA's `getStringNoSpace` form; PonyGE2
  would keep the spaces written between symbols): the mapper writes terminals with nothing between
  them. ``x + 1`` yields ``x+1``; quote (or, in GEVA's dialect, escape) a space to keep it:
  ``" + "`` yields `` + ``. ``""`` is the empty terminal.
* Non-terminal names are ``<`` + characters other than whitespace, quotes, ``<``, ``>``, ``|`` + ``>``.
  A bare ``<`` that does not start such a name is an error (quote it for a literal).
* Numeric-range shorthand, alone in its alternative and not quoted, expands in place into one
  alternative per value (PonyGE2's GE_RANGE plus readable forms):
  - ``GE_RANGE:n``: the integers 0 .. n-1.
  - ``GE_RANGE:lo..hi``: the integers lo .. hi inclusive.
  - ``GE_RANGE:lo..hi:step``: lo, lo+step, ... up to hi inclusive (within 1e-9 of a step),
    written with as many decimals as the most precise of lo, hi, step.
  - ``GE_RANGE:lo..hi/n``: n evenly spaced values from lo to hi inclusive (``%.12g``).
  At most 1,000,000 values per range (`bnf_ranges`).
* Stricter than both readers: duplicate rule definitions (GEVA merges them), an empty
  alternative (GEVA reads the empty string, PonyGE2 drops it, which shifts every codon choice),
  an unterminated quote and a ``::=`` inside a production are errors.

The grammars equigait ships and writes (`optimise.grammar_writer`) use only double quotes and
line-start comments, so they read the same in both dialects (a test checks it).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from typing import Literal

from equigait.errors import InputError
from equigait.ge.bnf_ranges import expand_range

Dialect = Literal["geva", "ponyge2"]
DIALECTS: tuple[Dialect, ...] = ("geva", "ponyge2")

_NT_RE = re.compile(r"<[^\s<>|\"']+>")
_WS = " \t\r\f\v"
# Characters that end a bare (unquoted) terminal, per dialect.
_BARE_STOP = {"geva": frozenset(_WS + '<|"\\'), "ponyge2": frozenset(_WS + "<|\"'#")}
_QUOTES = {"geva": '"', "ponyge2": "\"'"}
# GEVA ContextFreeGrammar.readBNFString: escapes it translates; any other escaped char is itself.
_GEVA_ESCAPES = {"'": "'", "\\": "\\", "0": "\0", "a": "\a", "b": "\b", "f": "\f", "n": "\n", "r": "\r"}
_GEVA_ESCAPES |= {"t": "\t", "v": "\v"}


def dialect_for(consumption: str) -> Dialect:
    """The grammar dialect that goes with a codon-consumption mode ("geva" or "eager")."""
    return "ponyge2" if consumption == "eager" else "geva"


def check_dialect(dialect: str) -> Dialect:
    if dialect == "geva":
        return "geva"
    if dialect == "ponyge2":
        return "ponyge2"
    raise InputError(f"grammar dialect: expected 'geva' or 'ponyge2', got {dialect!r}", source="dialect")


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


@dataclass(frozen=True)
class _Line:
    """One logical line: its text and the (line, column) in the file of each of its characters."""

    text: str
    pos: tuple[tuple[int, int], ...]


def _logical_lines(text: str, dialect: Dialect, source: str) -> list[_Line]:
    """Physical lines, with GEVA's escaped newlines joined (the backslash and newline dropped)."""
    out: list[_Line] = []
    buf: list[str] = []
    pos: list[tuple[int, int]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        continued = False
        if dialect == "geva" and not (not buf and line.lstrip(_WS).startswith("#")):
            i = 0
            while i < len(line):  # escapes pair up left to right, quotes or not (GEVA's order)
                if line[i] == "\\":
                    if i + 1 == len(line):
                        continued = True
                        break
                    i += 2
                else:
                    i += 1
        body = line[:-1] if continued else line
        buf.append(body)
        pos.extend((lineno, c) for c in range(1, len(body) + 1))
        if not continued:
            out.append(_Line("".join(buf), tuple(pos)))
            buf, pos = [], []
    if buf:
        raise _err(
            source, *(pos[-1] if pos else (1, 1)), "a backslash at the end of the grammar escapes nothing"
        )
    return out


def _ponyge2_unescape(raw: str, source: str, where: tuple[int, int]) -> str:
    """PonyGE2's `part.encode().decode('unicode-escape')`, without garbling non-ASCII text."""
    if "\\" not in raw:
        return raw
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # "\w": kept as written, as in PonyGE2
            text = raw.encode("latin-1", "backslashreplace").decode("unicode-escape")
    except UnicodeDecodeError as exc:
        raise _err(
            source, *where, f"bad backslash escape in {raw!r} ({exc.reason}); write \\\\ for a backslash"
        ) from exc
    if any("\ud800" <= ch <= "\udfff" for ch in text):  # "\ud800": not a character, cannot be written
        raise _err(source, *where, f"escape in {raw!r} gives a lone surrogate, not a character")
    return text


def _tokenise_line(ln: _Line, source: str, dialect: Dialect) -> list[_Tok]:
    s, pos = ln.text, ln.pos
    geva = dialect == "geva"
    stop, quotes = _BARE_STOP[dialect], _QUOTES[dialect]
    toks: list[_Tok] = []
    i, n = 0, len(s)
    if geva and s.lstrip(_WS).startswith("#"):
        return toks  # GEVA: a comment is a line that starts with '#'
    while i < n:
        c = s[i]
        at = pos[i]
        if c in _WS:
            i += 1
        elif c == "#" and not geva:
            break
        elif c == "|":
            toks.append(_Tok("bar", "|", *at))
            i += 1
        elif c == "<":
            m = _NT_RE.match(s, i)
            if m is None:
                raise _err(
                    source, *at, "'<' does not start a non-terminal like <name>; quote it for a literal '<'"
                )
            toks.append(_Tok("nt", m.group(0), *at))
            i = m.end()
        elif c in quotes:
            j, buf = i + 1, []
            while True:
                if j >= n:
                    raise _err(source, *at, f"unterminated quoted literal (missing closing {c})")
                d = s[j]
                if d == "\\" and geva and j + 1 < n:
                    buf.append(_GEVA_ESCAPES.get(s[j + 1], s[j + 1]))
                    j += 2
                elif d == c:
                    break
                else:
                    buf.append(d)
                    j += 1
            text = "".join(buf)
            toks.append(_Tok("lit", text if geva else _ponyge2_unescape(text, source, at), *at))
            i = j + 1
        elif s.startswith("::=", i):
            toks.append(_Tok("def", "::=", *at))
            i += 3
        else:
            j, buf = i, []
            while j < n and not s.startswith("::=", j):
                d = s[j]
                if geva and d == "\\":  # j + 1 < n: a line-final backslash joined the next line
                    buf.append(_GEVA_ESCAPES.get(s[j + 1], s[j + 1]))
                    j += 2
                    continue
                if d in stop:
                    break
                buf.append(d)
                j += 1
            text = "".join(buf)
            if not geva:
                trailing = len(text) - len(text.rstrip("\\"))
                if trailing % 2 and j < n and s[j] in _WS:
                    # PonyGE2 keeps "\ " (an unknown escape) as written; the space goes like any
                    text = _ponyge2_unescape(text[:-1], source, at) + "\\"
                else:
                    text = _ponyge2_unescape(text, source, at)
            toks.append(_Tok("bare", text, *at))
            i = j
    return toks


def parse_rules(text: str, source: str, dialect: Dialect = "geva") -> list[RawRule]:
    """Tokenise (in `dialect`) and group into rules; raise InputError with file:line:column."""
    dialect = check_dialect(dialect)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:  # a lone surrogate (from an API caller; files are UTF-8)
        line = text.count("\n", 0, exc.start) + 1
        col = exc.start - (text.rfind("\n", 0, exc.start) + 1) + 1
        raise _err(source, line, col, "not text: a lone surrogate code point") from None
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

    for ln in _logical_lines(text, dialect, source):
        toks = _tokenise_line(ln, source, dialect)
        if not toks:
            continue
        lineno = toks[0].line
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
