"""Reading grammars: BNF text or a BNF file -> a checked `Grammar`.

The syntax (and its two dialects, GEVA's and PonyGE2's) is in `equigait.ge.bnf`; the checks and
GEVA's rule fields are in `equigait.ge.grammar_analysis`.
"""

from __future__ import annotations

from pathlib import Path

from equigait.errors import InputError
from equigait.ge.bnf import Dialect, parse_rules
from equigait.ge.grammar import Grammar
from equigait.ge.grammar_analysis import analyse


def parse_grammar(text: str, source: str = "<grammar>", *, dialect: Dialect = "geva") -> Grammar:
    """Parse BNF text in `dialect` ("geva", the default, or "ponyge2"; see `equigait.ge.bnf`);
    raise InputError naming `source`. `bnf.dialect_for(params.codon_consumption)` gives the
    dialect that goes with a run's codon consumption."""
    return analyse(parse_rules(text, source, dialect), source)


def load_grammar(path: str | Path, *, dialect: Dialect = "geva") -> Grammar:
    """Read and parse a BNF file (UTF-8) in `dialect`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read grammar file: {exc.strerror or exc}", source=str(p)) from exc
    except UnicodeDecodeError as exc:
        raise InputError(f"grammar file is not UTF-8 text ({exc.reason})", source=str(p)) from exc
    return parse_grammar(text, str(p), dialect=dialect)
