"""Short modules: none in src/equigait over 400 lines unless its docstring says why ("Long ... because")."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import equigait

SRC = Path(equigait.__file__).resolve().parent
LIMIT = 400


def test_long_modules_say_why() -> None:
    unexplained = []
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if text.count("\n") <= LIMIT:
            continue
        doc = ast.get_docstring(ast.parse(text)) or ""
        if not re.search(r"\bLong\b.*\bbecause\b", doc, re.S):
            unexplained.append(f"{path.relative_to(SRC)}: {text.count(chr(10))} lines")
    assert unexplained == []


def test_the_pipeline_reads_like_fig_2() -> None:
    assert (SRC / "optimise" / "pipeline.py").read_text(encoding="utf-8").count("\n") < 250
