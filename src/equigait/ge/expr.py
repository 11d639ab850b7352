"""A safe arithmetic evaluator for symbolic-regression phenotypes (no eval/exec).

Grammar of accepted text: numbers, variable names, ``+ - * /``, unary minus, parentheses and the
functions ``sin cos exp log sqrt``. ``/`` is Koza's protected division (x / 0 = 1); ``log`` and
``sqrt`` take the absolute value (``log 0`` = 0). Text is compiled once to a postfix program run
on numpy arrays; overflow gives inf/nan, which the caller treats as an invalid fitness.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from functools import lru_cache

import numpy as np

from equigait.errors import InputError

_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|([A-Za-z_]\w*)|(.))")
_BINARY = {"+": 1, "-": 1, "*": 2, "/": 2}
_FUNCS = ("sin", "cos", "exp", "log", "sqrt")

Program = tuple[tuple[str, object], ...]


def _tokens(text: str) -> list[tuple[str, str]]:
    out = []
    pos = 0
    for m in _TOKEN.finditer(text):
        if m.end() == pos and m.start() == pos and not m.group(0):
            break
        pos = m.end()
        num, name, other = m.groups()
        if num is not None:
            out.append(("num", num))
        elif name is not None:
            out.append(("name", name))
        elif other is not None:
            if other not in "+-*/()":
                raise InputError(f"unexpected character {other!r} in expression {text!r}")
            out.append(("op", other))
    return out


@lru_cache(maxsize=65536)
def compile_expression(text: str) -> Program:
    """Parse `text` into a postfix program (cached); raise InputError on bad syntax."""
    toks = _tokens(text)
    prog: list[tuple[str, object]] = []
    pos = 0

    def peek() -> tuple[str, str] | None:
        return toks[pos] if pos < len(toks) else None

    def expect_close() -> None:
        nonlocal pos
        t = peek()
        if t != ("op", ")"):
            raise InputError(f"expected ')' in expression {text!r}")
        pos += 1

    # Precedence climbing with an explicit stack would be longer; phenotypes are short enough
    # that Python's recursion (bounded by the nesting depth of the text) is fine, and a guard
    # keeps hostile input from overflowing it.
    def primary(depth: int) -> None:
        nonlocal pos
        if depth > 500:
            raise InputError("expression nested too deeply")
        t = peek()
        if t is None:
            raise InputError(f"unexpected end of expression {text!r}")
        pos += 1
        kind, val = t
        if kind == "num":
            prog.append(("const", float(val)))
        elif kind == "name":
            if val in _FUNCS:
                if peek() != ("op", "("):
                    raise InputError(f"expected '(' after {val} in expression {text!r}")
                pos += 1
                binary(0, depth + 1)
                expect_close()
                prog.append(("func", val))
            else:
                prog.append(("var", val))
        elif t == ("op", "("):
            binary(0, depth + 1)
            expect_close()
        elif t == ("op", "-"):
            primary(depth + 1)
            prog.append(("neg", None))
        else:
            raise InputError(f"unexpected {val!r} in expression {text!r}")

    def binary(min_prec: int, depth: int) -> None:
        nonlocal pos
        primary(depth)
        while True:
            t = peek()
            if t is None or t[0] != "op" or t[1] not in _BINARY or _BINARY[t[1]] < min_prec:
                return
            pos += 1
            binary(_BINARY[t[1]] + 1, depth + 1)
            prog.append(("bin", t[1]))

    binary(0, 0)
    if pos != len(toks):
        raise InputError(f"unexpected {toks[pos][1]!r} in expression {text!r}")
    return tuple(prog)


def evaluate_expression(text: str, variables: Mapping[str, np.ndarray | float]) -> np.ndarray:
    """Value of `text` with the given variables (broadcast numpy arithmetic)."""
    prog = compile_expression(text)
    stack: list[np.ndarray] = []
    with np.errstate(all="ignore"):
        for op, arg in prog:
            if op == "const":
                stack.append(np.asarray(arg, dtype=float))
            elif op == "var":
                if arg not in variables:
                    raise InputError(f"unknown variable {arg!r} in expression {text!r}")
                stack.append(np.asarray(variables[str(arg)], dtype=float))
            elif op == "neg":
                stack.append(-stack.pop())
            elif op == "func":
                a = stack.pop()
                if arg == "sin":
                    stack.append(np.sin(a))
                elif arg == "cos":
                    stack.append(np.cos(a))
                elif arg == "exp":
                    stack.append(np.exp(a))
                elif arg == "log":
                    aa = np.abs(a)
                    stack.append(np.where(aa > 0, np.log(np.where(aa > 0, aa, 1.0)), 0.0))
                else:
                    stack.append(np.sqrt(np.abs(a)))
            else:
                b, a = stack.pop(), stack.pop()
                if arg == "+":
                    stack.append(a + b)
                elif arg == "-":
                    stack.append(a - b)
                elif arg == "*":
                    stack.append(a * b)
                else:
                    safe = np.where(b == 0, 1.0, b)
                    stack.append(np.where(b == 0, 1.0, a / safe))
    return stack[0]
